# The camera model's scenario (FovNav-v1): two markers on the wall x = 0 facing +x, and
# three boxes in front of them. Seen from the straight start-goal line x = 4, the middle
# box (1.4 m high, 1 m wide) hides the markers over most of the way: its shadow, the
# central projection of the box from each feature point onto the plane of optical centres
# (z = 0.4 m), crosses the line for about 3.2 m, while the paper's FOV-only RNA does not
# touch it. The two low boxes cast shadows that leave start and goal in lit corridors
# 0.65 m from any shadow. A path that keeps every point detectable exists: it bends
# towards the markers, between the middle box and the RNA in front of the markers.
# `fovgym rna --scenario occluded_corridor` prints the FOV-only and camera-model areas and
# draws both regions with the straight line and the RNA planner's path;
# tests/geometry/test_scenarios_shipped.py checks these facts.
name: occluded_corridor
description: "Camera model: a box hides the markers from the straight line; lit corridors at start and goal"
camera: {h_fov: 1.13, v_fov: 0.8873, width: 640, height: 480, mount_height: 0.4, tilt_limits: [-1.2, 1.2]}
markers:
  - {center: [0.0, 0.6, 0.6], normal: [1.0, 0.0, 0.0], size: 0.4, points: 5}
  - {center: [0.0, 2.0, 0.9], normal: [1.0, 0.0, 0.0], size: 0.4, points: 5}
obstacles:
  - {center: [2.4, 1.3], size: [0.3, 1.0], yaw: 0.0, height: 1.4}
  - {center: [2.9, -1.5], size: [0.6, 0.3], yaw: 0.0, height: 0.8}
  - {center: [2.9, 4.1], size: [0.6, 0.3], yaw: 0.0, height: 0.8}
start: [4.0, -1.05, 1.57]
goal: [4.0, 3.65]
workspace: [-1.0, -3.0, 6.0, 5.0]
