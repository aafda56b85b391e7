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
  run_dir: runs/study/fovnav_study_v1/trials/ppo_random_v1_no_rna/seed_0
  model: final
  num_timesteps: 1003520
  seed: 0
  n_envs: 128
  commands:
  - 'fovgym study: ppo_random_v1_no_rna seed 0'
  wall_time_total_s: 1778.92
  steps_per_s: 564.1
  notes: 'seed 0 of seeds 0, 3 of the study configs/study_v1.yaml (stopped after 5
    of its 10 trials for time, 2026-12-24): validation 53% and 53% (a tie; the study''s
    median rule takes the lower seed); final model of the 1M-step run on the native
    batched env'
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
