# The baseline the agent recipes of docs/agents.md compare with at equal steps (1M): the shipped
# recipe's reward-shaped view terms, rna: sdf and 256 layouts on the native batched env, on the
# env's default layout family (markers outside the workspace). configs/ppo_v0.yaml has since moved
# to layouts with plates inside the workspace and 1.5M steps; these agents were trained before.
#   fovgym train --config ppo_native_v0
name: ppo_native
seed: 0
total_timesteps: 1000000
n_envs: 32
vec_env: native             # numpy batched env in this process; evaluation stays in PyBullet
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
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 256
ppo:
  learning_rate: 0.0003
  n_steps: 128              # per env (4,096 per update)
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch: [64, 64]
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
