# PPO on fovgym/FovNavPanTilt-v0 over random layouts: the agent drives pan and tilt itself
# (actions v, omega, pan rate, tilt rate); reward and layouts as configs/ppo_native_v0.yaml.
#   fovgym train --config ppo_pantilt_v0
name: ppo_pantilt
seed: 0
total_timesteps: 1000000
n_envs: 32
vec_env: native
checkpoint_freq: 100000
device: cpu
torch_threads: 1
progress_bar: true
env:
  id: fovgym/FovNavPanTilt-v0
  scenario: random
  max_episode_steps: null
  config:
    observation:
      rna: sdf
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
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
