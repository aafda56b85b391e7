# The v2 study (fovgym study --config study): the v2 recipe (configs/ppo.yaml: FovNavRandom-v2,
# the RNA channel, the range scan and the camera's parameters) and its two ablations, without
# the RNA channel and without the scan, seeds 0-4 as Ray Tune trials; every final model
# evaluated on the validation set (the shipped seed: median, not best), the test seeds,
# unseen layouts and the held-out scenes, with the planners beside them. Then
# fovgym report runs/study/fovnav_study_v2. Every key is checked.
name: fovnav_study_v2
recipe: ppo
overrides: []
variants:
  ppo_random_v2: []
  ppo_random_v2_no_rna: [env.config.observation.rna=none]
  ppo_random_v2_no_scan: [env.config.observation.scan=false]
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
      seeds: 10000-10099
      env_config: {layout: {pool_size: 1024}}
    unseen:                 # 64 v2 layouts no run trained or validated on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
    paper_sim:
      scenario: paper_sim
      seeds: 10000-10019
    occluded_corridor:
      scenario: occluded_corridor
      seeds: 10000-10019
  baselines: [rna_planner, straight]
report:
  comparisons: [[ppo_random_v2, ppo_random_v2_no_rna], [ppo_random_v2, ppo_random_v2_no_scan]]
  confidence: 0.95
  resamples: 2000
