# Three markers along one wall (x = 0, facing +x) at different heights and spacings.
name: three_markers
description: "Three markers along one wall at different heights"
camera:
  h_fov: 1.13
  v_fov: 0.9
  width: 800
  height: 600
  mount_height: 0.4
  tilt_limits: [-1.2, 1.2]
markers:
  - center: [0.0, -1.0, 0.5]
    normal: [1.0, 0.0, 0.0]
    size: 0.4
    points: 5
  - center: [0.0, 0.4, 0.9]
    normal: [1.0, 0.0, 0.0]
    size: 0.4
    points: 5
  - center: [0.0, 1.8, 0.6]
    normal: [1.0, 0.0, 0.0]
    size: 0.4
    points: 4
start: [3.5, -2.5, 1.57]
goal: [1.0, 3.8]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
# The camera model (FovNav-v1 ids; the v0 ids ignore this section): this layout's goal sees
# a marker 78.7 deg off its normal, beyond the default detector limit of 75 deg, so no
# episode could end with every point detected. The scenario declares a detector that works
# up to 89 deg instead; occlusion and plates seen from behind still count.
detection:
  max_view_angle: 1.5533   # rad, 89 deg
