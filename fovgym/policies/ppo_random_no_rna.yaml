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
  run_dir: runs/ppo/ppo_random256_no_rna
  model: step:1200000
  num_timesteps: 1200000
  seed: 0
  n_envs: 4
  commands:
  - python agents/train_ppo.py --config configs/ppo.yaml --set env.config.observation.rna=none
    --set name=ppo_random256_no_rna --no-progress --run-dir runs/ppo/ppo_random256_no_rna
  wall_time_total_s: 2350.64
  steps_per_s: 638.6
  notes: 'ablation: the same training with observation.rna none; checkpoint at 1,200,000
    of 1,500,000 steps picked by the same rule (agents/pick_checkpoint.py runs/ppo/ppo_random256_no_rna
    --env-config ''{layout: {pool_seed: 2}}'')'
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
