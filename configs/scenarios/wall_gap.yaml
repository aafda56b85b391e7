# A held-out v2 test scene (never trained on): a wall across the workspace with a 1 m gap.
# The straight start-goal line runs into the wall; the RNA planner goes through the gap. The
# wall (0.35 m high) is below the camera (0.55 m), so it blocks the robot, not the view: the
# sightlines to the two markers on the far side pass over it. A narrower lens than
# paper_sim's (h_fov 0.9 rad) at a higher mount.
name: wall_gap
description: "Held-out v2 scene: a low wall with a 1 m gap between start and goal"
camera: {h_fov: 0.9, v_fov: 0.6952, width: 640, height: 480, mount_height: 0.55, tilt_limits: [-1.0, 1.0]}
markers:
  - {center: [3.25, 0.9, 0.9], normal: [-1.0, 0.0, 0.0], size: 0.4, points: 5}
  - {center: [3.25, 2.0, 1.1], normal: [-1.0, 0.0, 0.0], size: 0.3, points: 4}
obstacles:
  - {center: [-1.6, 0.0], size: [2.8, 0.1], yaw: 0.0, height: 0.35}
  - {center: [1.9, 0.0], size: [2.2, 0.1], yaw: 0.0, height: 0.35}
start: [-1.2, -2.2, 1.57]
goal: [-0.8, 2.3]
goal_tolerance: 0.15
workspace: [-3.0, -3.0, 3.0, 3.0]

# the v2 family's detector limits (fovgym.geometry.detection.V2_DETECTION, calibrated against
# OpenCV's AprilTag 36h11 detector on PyBullet renders: docs/detection.md)
detection:
  max_view_angle: 1.5533   # rad, 89 deg
  min_marker_px: 18.0      # px, the apparent side of the tag
