# PID-Lagrangian PPO on FovNav-v1 (configs/ppo_pid_lagrangian_v1.yaml) over 5 training seeds
# (fovgym study --config study_pid_lagrangian_v1; then fovgym report
# runs/study/pid_lagrangian_v1): each final model evaluated in PyBullet on the v1 study's sets
# (configs/study_v1.yaml), so its rows sit beside the reward-shaped v1 policies and the
# planners there (docs/results.md "FovNav-v1").
# Every key is checked (an unknown key is an error naming its path).
name: pid_lagrangian_v1
recipe: ppo_pid_lagrangian_v1
overrides: []
variants:
  ppo_pid_lagrangian_v1: []
seeds: [0, 1, 2, 3, 4]
cpus_per_trial: 1
max_failures: 2
max_concurrent: 0
evaluation:
  validation:               # nothing is shipped from it: 20 episodes, for the report's median seed
    scenario: random
    seeds: 20000-20019
    env_config: {layout: {pool_seed: 2}}
  sets:
    test:                   # new starts and goals on the recipe's 256 trained layouts
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_size: 256}}
    unseen:                 # 32 v1 layouts no run trained or validated on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
    paper_sim:
      scenario: paper_sim
      seeds: 10000-10019
    occluded_corridor:
      scenario: occluded_corridor
      seeds: 10000-10019
  baselines: []             # the planners' rows are the v1 study's
report:
  comparisons: []
  confidence: 0.95
  resamples: 2000
