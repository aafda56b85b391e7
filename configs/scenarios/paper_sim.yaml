name: paper_sim
camera:
  h_fov: 1.13
  v_fov: 1.13
  width: 1024
  height: 1024
  mount_height: 0.4
markers:
  - center: [0.0, 2.0, 1.0]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 5
  - center: [0.0, -0.5, 1.0]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 5
start: [2.2, -1.8, 1.57]
goal: [0.2, 3.65]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
