env:
  id: fovgym/FovNav-v0
  scenario: paper_sim
  config:
    observation:
      rna: both
  max_episode_steps: null
trained:
  run_dir: runs/ppo/rna_both
  model: best
  num_timesteps: 80000
  seed: 0
  n_envs: 1
  command: python agents/train_ppo.py --config configs/ppo_paper_sim.yaml --run-dir runs/ppo/rna_both
    --steps 200000 --no-progress
  notes: best held-out evaluation (seeds 10000-10009) at 80,000 of a 200,000-step
    budget; training stopped at 80k for time. Wall time 34 min on the shared 2-core
    machine (load 4-7; 805 steps/s measured unloaded with n_envs 1).
  wall_time_to_this_model_s: 2039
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
