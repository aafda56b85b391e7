# One marker above the camera, leaning forward: normal 35 deg below the horizontal, so
# its inclination is alpha = acos(n_z) = 125 deg (the paper's obtuse case, Fig. 4(b)).
# Its centre is 0.6 m above the optical centre, so both RNH and RNV are non-empty.
name: tilted_obtuse
description: "One marker above the camera leaning forward, obtuse inclination alpha = 125 deg"
camera:
  h_fov: 1.0
  v_fov: 0.8
  width: 640
  height: 480
  mount_height: 0.4
  tilt_limits: [-1.2, 1.2]
markers:
  - center: [0.0, 1.0, 1.0]
    normal: [0.8192, 0.0, -0.5736]
    size: 0.8
    points: 9
start: [1.2, -2.0, 1.57]
goal: [0.8, 3.5]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
