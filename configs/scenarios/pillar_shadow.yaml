# A held-out v2 test scene (never trained on): a tall pillar between the markers and the
# straight start-goal line. Under the camera model the pillar's shadow (where it hides a
# feature point from the optical centre) crosses the straight line; the FOV-only RNA does
# not. The RNA planner bends around the shadow. A wide lens (h_fov 1.2 rad, 16:9) on a low
# mount.
name: pillar_shadow
description: "Held-out v2 scene: a pillar's shadow across the straight line"
camera: {h_fov: 1.2, v_fov: 0.7347, width: 1280, height: 720, mount_height: 0.35, tilt_limits: [-1.2, 1.2]}
markers:
  - {center: [-0.4, 3.25, 0.8], normal: [0.0, -1.0, 0.0], size: 0.4, points: 9}
  - {center: [0.6, 3.25, 0.9], normal: [0.0, -1.0, 0.0], size: 0.4, points: 5}
obstacles:
  - {center: [0.1, 1.0], size: [0.3, 0.3], yaw: 0.0, height: 2.2}
start: [-2.4, -1.8, 0.0]
goal: [2.4, -1.6]
goal_tolerance: 0.15
workspace: [-3.0, -3.0, 3.0, 3.0]

# the v2 family's detector limits (fovgym.geometry.detection.V2_DETECTION, calibrated against
# OpenCV's AprilTag 36h11 detector on PyBullet renders: docs/detection.md)
detection:
  max_view_angle: 1.5533   # rad, 89 deg
  min_marker_px: 18.0      # px, the apparent side of the tag
