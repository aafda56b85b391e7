# A held-out v2 test scene (never trained on): a field of low boxes (0.15-0.3 m high, below
# the chassis top or just above it) between start and goal. They hide no marker point (the
# sightlines pass above them) but the robot must steer between them: the straight line
# meets three. A narrow lens (h_fov 0.7 rad) at 320x240 px.
name: low_boxes
description: "Held-out v2 scene: low boxes to weave through, markers seen over them"
camera: {h_fov: 0.7, v_fov: 0.5344, width: 320, height: 240, mount_height: 0.45, tilt_limits: [-1.1, 1.1]}
markers:
  - {center: [3.25, -0.6, 0.9], normal: [-1.0, 0.0, 0.0], size: 0.45, points: 5}
  - {center: [3.25, 0.5, 1.2], normal: [-1.0, 0.0, 0.0], size: 0.35, points: 4}
obstacles:
  - {center: [-1.2, -1.2], size: [0.5, 0.5], yaw: 0.3, height: 0.25}
  - {center: [-0.6, 0.0], size: [0.6, 0.4], yaw: 0.0, height: 0.2}
  - {center: [0.6, -0.7], size: [0.4, 0.6], yaw: 0.6, height: 0.3}
  - {center: [-1.8, 0.8], size: [0.4, 0.4], yaw: 0.0, height: 0.15}
  - {center: [0.4, 1.1], size: [0.5, 0.3], yaw: 0.2, height: 0.25}
  - {center: [-0.2, 1.9], size: [0.4, 0.5], yaw: 0.9, height: 0.2}
start: [-2.2, -2.3, 0.8]
goal: [0.2, 2.6]
goal_tolerance: 0.15
workspace: [-3.0, -3.0, 3.0, 3.0]

# the v2 family's detector limits (fovgym.geometry.detection.V2_DETECTION, calibrated against
# OpenCV's AprilTag 36h11 detector on PyBullet renders: docs/detection.md)
detection:
  max_view_angle: 1.5533   # rad, 89 deg
  min_marker_px: 18.0      # px, the apparent side of the tag
