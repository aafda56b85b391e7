# One marker leaning back: normal 35 deg above the horizontal, so its inclination to
# the ground is alpha = acos(n_z) = 55 deg (the paper's acute case, Fig. 4(a)).
name: tilted_acute
description: "One marker leaning back, acute inclination alpha = 55 deg"
camera:
  h_fov: 1.0
  v_fov: 0.8
  width: 640
  height: 480
  mount_height: 0.4
  tilt_limits: [-1.2, 1.2]
markers:
  - center: [0.0, 1.0, 0.8]
    normal: [0.8192, 0.0, 0.5736]
    size: 0.8
    points: 9
start: [1.2, -2.0, 1.57]
goal: [0.8, 3.5]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
# The camera model (FovNav-v1 ids; the v0 ids ignore this section): this layout's goal sees
# a marker 82.3 deg off its normal, beyond the default detector limit of 75 deg, so no
# episode could end with every point detected. The scenario declares a detector that works
# up to 89 deg instead; occlusion and plates seen from behind still count.
detection:
  max_view_angle: 1.5533   # rad, 89 deg
