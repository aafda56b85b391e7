# The learned-vs-planned study of docs/results.md (fovgym study --config study_v0): the shipped recipe
# (configs/ppo_v0.yaml) and its ablation without the RNA channel, each trained with seeds 0-4
# as Ray Tune trials (one CPU each), every final model evaluated on the validation set (the
# shipped-seed pick: median, not best), the test seeds, unseen layouts and paper_sim; the
# planners beside them. Then fovgym report runs/study/fovnav_study.
# The shipped policies and docs/results.md come from the recipe of commit 3a624bc (1.5M steps,
# 32 envs; recipe_r2 in fovgym/bench/train.py), before configs/ppo_v0.yaml became the faster one.
# Cost then: 10 runs x 1.5M steps. Measured on the 2-core project machine (native env, two trials at
# a time): 5.6-6.6 min of training per run plus ~1 min of evaluation (4 x 20-100 PyBullet
# episodes), 40 min for the whole grid including a Ctrl-C stop and a SIGKILL, each resumed with
# --resume; on a cluster with 10 free cores it is one run's time. A tiny end-to-end check (minutes):
#   fovgym study --config study_v0 --study-dir runs/study/tiny --set seeds=[0,1] \
#     --set 'overrides=[total_timesteps=2048, checkpoint_freq=1024, eval.freq=0, n_envs=2,
#            ppo.n_steps=256, env.config.layout.pool_size=4]' \
#     --set evaluation.validation.seeds=20000-20001 --set evaluation.sets.test.seeds=10000-10001 ...
# Every key is checked (an unknown key is an error naming its path).
name: fovnav_study
recipe: ppo_v0              # base recipe: shipped name or YAML path
overrides: []               # key.path=value applied to every variant before its own
variants:                   # name -> overrides of the recipe
  ppo_random: []
  ppo_random_no_rna: [env.config.observation.rna=none]
seeds: [0, 1, 2, 3, 4]      # training seeds (the recipe's seed key)
cpus_per_trial: 1           # Ray CPUs per trial (the recipe's envs run in one process)
max_failures: 2             # retries of a failed trial (each continues from its checkpoint)
max_concurrent: 0           # 0: as many trials as the CPUs allow
evaluation:                 # each trial's final model; seeds like 10000-10099 or 1,2,3
  validation:               # picks the shipped seed only (32 layouts no run trains on)
    scenario: random
    seeds: 20000-20099
    env_config: {layout: {pool_seed: 2}}
  sets:                     # the reported sets
    test:                   # new starts and goals on the recipe's 256 trained layouts
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_size: 256, boundary_offset: [-1.0, 0.3], plate_clearance: 0.45}}
    unseen:                 # the env's default layout family (markers outside the workspace,
                            # never trained on): 32 layouts no run trained or validated on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
    paper_sim:              # the paper's layout, never trained on
      scenario: paper_sim
      seeds: 10000-10019
  baselines: [rna_planner, straight]   # evaluated once per set
report:
  comparisons: [[ppo_random, ppo_random_no_rna]]   # P(variant > other) per metric
  confidence: 0.95
  resamples: 2000
