# The paper's experiment (Sec. IV): real camera theta = 1.1 rad, phi = 0.85 rad. For
# planning the paper shrinks the apertures to 0.9 / 0.75 rad as a tolerance, so the
# planned RNA is larger than the true one: that is `camera.planning_fov`, used by
# analytic_rna / exact_rna and the RNA planner; the env's camera and reward use the
# real apertures. Start (2.097, 1.671), goal (-0.9381, 1.0082) as in the paper.
#
# The marker layout is lost with the figures; ours: two markers side by side on a wall
# at y = 3 facing -y, so the straight start-goal line runs along the near edge of RNH.
name: paper_experiment
description: "Paper Sec. IV experiment: real apertures 1.1/0.85 rad, planning with 0.9/0.75 rad"
camera:
  h_fov: 1.1
  v_fov: 0.85
  width: 640
  height: 480
  mount_height: 0.45
  tilt_limits: [-0.9, 0.9]
  planning_fov: [0.9, 0.75]   # rad, (theta, phi) used for planning: the paper's tolerance
markers:
  - center: [-0.3, 3.0, 0.6]
    normal: [0.0, -1.0, 0.0]
    size: 0.4
    points: 5
  - center: [0.9, 3.0, 0.6]
    normal: [0.0, -1.0, 0.0]
    size: 0.4
    points: 5
start: [2.097, 1.671, 3.14159]
goal: [-0.9381, 1.0082]
goal_tolerance: 0.15
workspace: [-2.5, -1.5, 3.5, 3.2]
