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
  max_episode_steps: null
trained:
  run_dir: runs/ppo/ppo_random
  model: step:300000
  num_timesteps: 300000
  seed: 0
  n_envs: 4
  commands:
  - python agents/train_ppo.py --config configs/ppo.yaml --no-progress
  wall_time_total_s: 1405.25
  steps_per_s: 1068.3
  notes: checkpoint at 300,000 of the 1,500,000-step run, picked on validation seeds
    20000-20099 (highest rate of successes with every point in view at every step
    over the 15 checkpoints; ties by steps in view); the test seeds 10000-10099 were
    not used for the pick
ppo:
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 256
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
