# PPO-Lagrangian (fovgym.rl.lagrangian) on random layouts: the view terms of the reward are
# removed (out_of_view, low_margin, in_rna all 0), so only the constraint keeps the view:
# mean episode cost (steps with a point out of view, info["cost"]) <= cost_limit.
# Otherwise the native baseline configs/ppo_native_v0.yaml, at equal steps.
#   fovgym train --config ppo_lagrangian_v0
name: ppo_lagrangian
seed: 0
total_timesteps: 1000000
n_envs: 32
vec_env: native
checkpoint_freq: 100000
device: cpu
torch_threads: 1
progress_bar: true
env:
  id: fovgym/FovNavRandom-v0
  scenario: random
  max_episode_steps: null
  config:
    observation:
      rna: sdf
    reward:
      out_of_view: 0.0
      low_margin: 0.0
      in_rna: 0.0
    layout:
      pool_size: 256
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
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  clip_reward: 10.0
eval:
  freq: 100000
  episodes: 20
  seed: 20000
agent:
  algo: ppo_lagrangian
  lagrangian:
    cost_limit: 1.0
    lambda_lr: 0.035
    lambda_init: 0.0
    lambda_max: 100.0
    cost_gamma: 0.99
    cost_gae_lambda: 0.95
