display_name: PPO v2, no RNA channel
env:
  id: fovgym/FovNavRandom-v2
  scenario: random
  config:
    observation:
      rna: none
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 1024
  max_episode_steps: null
trained:
  run_dir: runs/study_v2/trials/ppo_random_v2_no_rna/seed_3
  model: final
  num_timesteps: 3006464
  seed: 3
  n_envs: 256
  commands:
  - 'fovgym study: ppo_random_v2_no_rna seed 3'
  wall_time_total_s: 994.54
  steps_per_s: 3023.0
  notes: 'seed 3 of seeds 0-4 of the study configs/study.yaml (variant ppo_random_v2_no_rna:
    env.config.observation.rna=none; fovgym study --config study, 2026-12-25): the
    median validation score (successes with every point in view on seeds 20000-20099,
    pool_seed 2: 61%, 49%, 50%, 49%, 47% for seeds 0-4; seeds 1 and 3 tie, median_seed
    takes the higher-ordered seed of the tie at the middle), not the best; final model
    of the 3M-step run on the native batched env (observation: state, scan, camera),
    beside another trial and other jobs on the 2-core machine'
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
