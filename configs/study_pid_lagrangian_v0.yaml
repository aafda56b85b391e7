# PID-Lagrangian PPO (configs/ppo_pid_lagrangian_v0.yaml) over 5 training seeds on random layouts
# (fovgym study --config study_pid_lagrangian_v0; then fovgym report runs/study/pid_lagrangian),
# each final model evaluated in PyBullet on the test seeds 10000-10099 of the trained layout
# family and on unseen layouts, beside the reward-shaped PPO (shipped:ppo_random), the same
# with the RNA shield (shielded:shipped:ppo_random) and the RNA planner.
# Cost and the measured numbers: docs/agents.md ("PID-Lagrangian").
name: pid_lagrangian
recipe: ppo_pid_lagrangian_v0  # shipped name (configs/ppo_pid_lagrangian_v0.yaml)
overrides: []
variants:
  ppo_pid_lagrangian: []
seeds: [0, 1, 2, 3, 4]
cpus_per_trial: 1
max_failures: 2
max_concurrent: 0
evaluation:
  validation:               # picks the median seed only (32 layouts no run trains on)
    scenario: random
    seeds: 20000-20019
    env_config: {layout: {pool_seed: 2}}
  sets:
    test:                   # new starts and goals on the recipe's 256 trained layouts
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_size: 256, boundary_offset: [-1.0, 0.3], plate_clearance: 0.45}}
    unseen:                 # the env's default layout family, 32 layouts never trained on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
  baselines: [shipped:ppo_random, shielded:shipped:ppo_random, rna_planner]
report:
  comparisons: []
  confidence: 0.95
  resamples: 2000
