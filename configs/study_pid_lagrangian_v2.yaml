# PID-Lagrangian PPO on FovNav-v2 (configs/ppo_pid_lagrangian_v2.yaml) over 5 training seeds
# (fovgym study --config study_pid_lagrangian_v2; then fovgym report
# runs/study/pid_lagrangian_v2): each final model evaluated in PyBullet on the v2 study's sets
# (configs/study.yaml), so its rows sit beside the reward-shaped v2 policies and the planners.
# Every key is checked (an unknown key is an error naming its path).
name: pid_lagrangian_v2
recipe: ppo_pid_lagrangian_v2
overrides: []
variants:
  ppo_pid_lagrangian_v2: []
seeds: [0, 1, 2, 3, 4]
cpus_per_trial: 1
max_failures: 2
max_concurrent: 0           # 0: as many trials as the CPUs allow
evaluation:
  validation:               # 100 episodes on the 64 layouts of pool_seed 2: no run trains on them
    scenario: random
    seeds: 20000-20099
    env_config: {layout: {pool_seed: 2}}
  sets:
    test:                   # new starts and goals on the recipe's 1,024 trained layouts
      scenario: random
      seeds: 10000-10049
      env_config: {layout: {pool_size: 1024}}
    unseen:                 # 64 v2 layouts no run trained or validated on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
    # every shipped scenario and the three held-out hand-made scenes (configs/scenarios/):
    # no run trains on them; 10 seeds each per trial (fovgym eval of the shipped policies
    # takes 20, docs/results.md)
    paper_sim: {scenario: paper_sim, seeds: 10000-10009}
    paper_experiment: {scenario: paper_experiment, seeds: 10000-10009}
    three_markers: {scenario: three_markers, seeds: 10000-10009}
    tilted_acute: {scenario: tilted_acute, seeds: 10000-10009}
    tilted_obtuse: {scenario: tilted_obtuse, seeds: 10000-10009}
    occluded_corridor: {scenario: occluded_corridor, seeds: 10000-10009}
    wall_gap: {scenario: wall_gap, seeds: 10000-10009}
    pillar_shadow: {scenario: pillar_shadow, seeds: 10000-10009}
    low_boxes: {scenario: low_boxes, seeds: 10000-10009}
  baselines: [rna_planner, straight]
report:
  comparisons: []
  confidence: 0.95
  resamples: 2000
