# The v1 study (fovgym study --config study_v1): the v1 recipe (configs/ppo_v1.yaml, the camera
# model on FovNavRandom-v1's layouts with boxes and plates inside the workspace) and its
# ablation without the RNA channel, seeds 0-4 as Ray Tune trials; every final model evaluated
# on the validation set (the shipped seed: median, not best), the test seeds, unseen layouts,
# paper_sim and occluded_corridor, with the planners beside them. Then
# fovgym report runs/study/fovnav_study_v1. The shipped ppo_random_v1 and ppo_random_v1_no_rna
# are its median-validation seeds (fovgym/policies/README.md).
# Every key is checked (an unknown key is an error naming its path).
name: fovnav_study_v1
recipe: ppo_v1
overrides: []
variants:
  ppo_random_v1: []
  ppo_random_v1_no_rna: [env.config.observation.rna=none]
seeds: [0, 1, 2, 3, 4]
cpus_per_trial: 1
max_failures: 2
max_concurrent: 0           # 0: as many trials as the CPUs allow
evaluation:
  validation:               # 100 episodes on 32 layouts no run trains on (pool_seed 2)
    scenario: random
    seeds: 20000-20099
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
    occluded_corridor:      # boxes shadow the straight line (configs/scenarios/occluded_corridor.yaml)
      scenario: occluded_corridor
      seeds: 10000-10019
  baselines: [rna_planner, straight]
report:
  comparisons: [[ppo_random_v1, ppo_random_v1_no_rna]]
  confidence: 0.95
  resamples: 2000
