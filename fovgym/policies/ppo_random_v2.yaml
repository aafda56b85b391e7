display_name: PPO v2, RNA channel
env:
  id: fovgym/FovNavRandom-v2
  scenario: random
  config:
    observation:
      rna: sdf
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 1024
  max_episode_steps: null
trained:
  run_dir: runs/study_v2/trials/ppo_random_v2/seed_0
  model: final
  num_timesteps: 3006464
  seed: 0
  n_envs: 256
  commands:
  - 'fovgym study: ppo_random_v2 seed 0'
  wall_time_total_s: 1022.7
  steps_per_s: 2939.7
  notes: 'seed 0 of seeds 0-4 of the study configs/study.yaml (fovgym study --config
    study, 2026-12-25): the median validation score (successes with every point in
    view on seeds 20000-20099, pool_seed 2: 70%, 76%, 83%, 65%, 49% for seeds 0-4),
    not the best; final model of the 3M-step run on the native batched env (observation:
    state, rna_sdf, scan, camera), with another trial and other jobs sharing the 2-core
    machine'
ppo:
  learning_rate: 0.001
  n_steps: 32
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch:
  - 128
  - 128
  log_std_init: -0.5
