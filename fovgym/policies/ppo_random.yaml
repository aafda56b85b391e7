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
  max_episode_steps: null
trained:
  run_dir: /tmp/runs/nat32
  model: step:1300000
  num_timesteps: 1300000
  seed: 0
  n_envs: 32
  commands:
  - fovgym train --config ppo --set vec_env=native --set n_envs=32 --set ppo.n_steps=128
    --set ppo.batch_size=1024 --set name=nat32 --run-dir /tmp/runs/nat32 --no-progress
  wall_time_total_s: 489.17
  steps_per_s: 3073.0
  notes: 'native batched env (vec_env: native, 32 envs, n_steps 128, batch 1024),
    1.5M steps in 489 s of training (3,073 steps/s) on the shared 2-core machine;
    picked by fovgym pick on validation seeds 20000-20099 of 32 unseen layouts (pool_seed
    2): 1.3M steps, 97% success with every point in view, 100.0% of steps in view,
    smallest margin 16.3 px'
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
