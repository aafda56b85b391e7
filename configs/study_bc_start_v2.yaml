# A BC start for PPO over seeds (fovgym study --config study_bc_start_v2): the v2 recipe
# (configs/ppo.yaml) with agent.bc_start, in which the RNA planner drives the batched
# training env for 51,200 env steps (200 steps of its 256 sub-envs, on the recipe's own
# training pool) and the new policy is fitted to its actions before PPO's first update
# (fovgym/rl/bc_start.py), with the action noise reset to log std -1.4 for PPO to explore
# from; then 1M PPO steps, a third of the recipe's budget. Seeds 0-4,
# evaluated on the same sets as the v2 study (configs/study.yaml), whose from-scratch runs
# are the comparison. Then fovgym report runs/study/fovnav_study_bc_start_v2. The ablation
# that keeps the fitted noise (log std about -2.4): --set "overrides=[total_timesteps=1000000,
# agent.bc_start.steps=51200, agent.bc_start.log_std=null]".
name: fovnav_study_bc_start_v2
recipe: ppo
overrides: [total_timesteps=1000000, agent.bc_start.steps=51200]
variants:
  ppo_bc_start_v2: []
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
  baselines: []            # the planners' rows on these sets are the v2 study's (runs/study_v2)
report:
  comparisons: []
  confidence: 0.95
  resamples: 2000
