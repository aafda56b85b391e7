display_name: PPO, RNA channel        # how tables and figures name it (fovgym eval, fovgym demo)
env:
  id: fovgym/FovNavRandom-v0
  scenario: random
  config:
    observation:
      rna: sdf
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 256
      boundary_offset:
      - -1.0
      - 0.3
      plate_clearance: 0.45
  max_episode_steps: null
trained:
  run_dir: runs/study/fovnav_study/trials/ppo_random/seed_3
  model: final
  num_timesteps: 1503232
  seed: 3
  n_envs: 32
  commands:
  - 'fovgym study: ppo_random seed 3'
  wall_time_total_s: 340.49
  steps_per_s: 4414.9
  notes: 'seed 3 of 0-4 of the study configs/study.yaml (fovgym study --config study):
    the median validation score (successes with every point in view on seeds 20000-20099,
    pool_seed 2: 93%, 98%, 99%, 96%, 93% for seeds 0-4), not the best; final model
    of the 1.5M-step run, trained on the native batched env with the other trials
    sharing the 2-core machine'
ppo:
  learning_rate: 0.0003
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch:
  - 64
  - 64
  log_std_init: -0.5
