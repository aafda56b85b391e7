# The paper's second simulation (Sec. IV): two markers of five feature points,
# theta = phi = 1.13 rad, a 1024x1024 image, start (2.2, -1.8), goal (0.2, 3.65).
#
# The paper's figures are lost, so the marker poses are our choice. Both markers face
# +x from the plane x = 0. Marker 1 sits low (its centre 5 cm below the optical centre)
# and marker 2 high (1.2 m above it) and 2 m further along y. The horizontal spread of
# the ten points then makes an RNH in front of the pair, and their vertical spread
# (from 0.3 m below to 1.45 m above the camera) makes an RNV that reaches further out
# near marker 2. As in the paper's Fig. 8(b), the straight path from start to goal
# enters RNH first (about 2.2 m along the line) and RNV later (about 3.0 m), and a
# path around RNA inside the workspace exists (`fovgym rna --scenario paper_sim`
# prints the numbers; tests/geometry/test_scenarios_shipped.py checks all three facts).
name: paper_sim
description: "Paper Sec. IV, second simulation: two markers, straight path crosses RNH then RNV"
camera:
  h_fov: 1.13              # rad, theta
  v_fov: 1.13              # rad, phi
  width: 1024              # px
  height: 1024             # px
  mount_height: 0.4        # m, h_c
  tilt_limits: [-1.2, 1.2] # rad
markers:
  - center: [0.0, 0.4, 0.35]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 5
  - center: [0.0, 2.4, 1.6]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 5
start: [2.2, -1.8, 1.57]   # x, y, yaw
goal: [0.2, 3.65]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
# The camera model (FovNav-v1 ids; the v0 ids ignore this section): this layout's goal sees
# a marker 86.7 deg off its normal, beyond the default detector limit of 75 deg, so no
# episode could end with every point detected. The scenario declares a detector that works
# up to 89 deg instead; occlusion and plates seen from behind still count.
detection:
  max_view_angle: 1.5533   # rad, 89 deg
