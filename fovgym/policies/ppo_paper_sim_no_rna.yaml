env:
  id: fovgym/FovNav-v0
  scenario: paper_sim
  config:
    observation:
      rna: none
  max_episode_steps: null
trained:
  run_dir: runs/ppo/rna_none
  model: best
  num_timesteps: 40000
  seed: 0
  n_envs: 1
  command: python agents/train_ppo.py --config configs/ppo_paper_sim.yaml --run-dir runs/ppo/rna_none
    --steps 100000 --no-progress --set env.config.observation.rna=none --set name=ppo_paper_sim_no_rna
    --set checkpoint_freq=10000
  notes: 'ablation: env.config.observation.rna=none (--set), 100,000-step budget,
    best held-out evaluation at 40,000 steps; stopped at ~45k for time. Wall time
    12 min on the shared 2-core machine.'
  wall_time_to_this_model_s: 734
ppo:
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 128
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
