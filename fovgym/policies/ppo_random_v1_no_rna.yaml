display_name: PPO v1, no RNA channel
env:
  id: fovgym/FovNavRandom-v1
  scenario: random
  config:
    observation:
      rna: none
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 256
  max_episode_steps: null
trained:
  run_dir: runs/study/fovnav_study_v1/trials/ppo_random_v1_no_rna/seed_2
  model: final
  num_timesteps: 1003520
  seed: 2
  n_envs: 128
  commands:
  - 'fovgym study: ppo_random_v1_no_rna seed 2'
  wall_time_total_s: 1434.76
  steps_per_s: 699.4
  notes: 'seed 2 of seeds 0-4 of the study configs/study_v1.yaml (fovgym study --config
    study_v1, resumed to all 10 trials with fovgym study --resume on 2026-12-24):
    the median validation score (successes with every point in view on seeds 20000-20099,
    pool_seed 2: 53%, 44%, 48%, 53%, 40% for seeds 0-4), not the best; final model
    of the 1M-step run on the native batched env, with other jobs sharing the 2-core
    machine'
ppo:
  learning_rate: 0.0005
  n_steps: 32
  batch_size: 1024
  n_epochs: 8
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
