env:
  id: fovgym/FovNavRandom-v0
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
  run_dir: /tmp/runs/nat32_no_rna
  model: step:1500000
  num_timesteps: 1500000
  seed: 0
  n_envs: 32
  commands:
  - fovgym train --config ppo --set vec_env=native --set n_envs=32 --set ppo.n_steps=128
    --set ppo.batch_size=1024 --set env.config.observation.rna=none --set name=nat32_no_rna
    --run-dir /tmp/runs/nat32_no_rna --no-progress
  wall_time_total_s: 827.91
  steps_per_s: 1815.7
  notes: 'ablation without the RNA channel (observation.rna: none), same recipe and
    native env, 1.5M steps; picked by the same rule: 1.5M steps, 100% success with
    every point in view, 100.0% of steps in view'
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
