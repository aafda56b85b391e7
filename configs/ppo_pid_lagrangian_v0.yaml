# PID-Lagrangian PPO (fovgym.rl.lagrangian with fovgym.rl.multipliers.PIDMultiplier) on random
# layouts (the env config of configs/ppo_v0.yaml): the view terms of the reward are removed
# (out_of_view, low_margin, in_rna all 0), so only the constraint keeps the view: mean episode
# cost (steps with a point out of view, info["cost"]) <= cost_limit. The costs the cost critic
# sees are scaled by a running std of the discounted cost return (normalize_cost).
# PPO settings: the fast recipe of issue 21 (128 envs x 32 steps, 8 epochs, lr 5e-4).
#   fovgym train --config ppo_pid_lagrangian_v0
# Over 5 seeds: fovgym study --config study_pid_lagrangian_v0 (docs/agents.md).
name: ppo_pid_lagrangian
seed: 0
total_timesteps: 800000
n_envs: 128
vec_env: native
checkpoint_freq: 100000
device: cpu
torch_threads: 1
progress_bar: false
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
      boundary_offset: [-1.0, 0.3]
      plate_clearance: 0.45
ppo:
  learning_rate: 0.0005
  n_steps: 32               # per env (4,096 per update)
  batch_size: 1024
  n_epochs: 8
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
agent:
  algo: ppo_lagrangian
  lagrangian:
    cost_limit: 1.0         # steps out of view per episode
    multiplier: pid
    pid: {kp: 0.1, ki: 0.01, kd: 0.01, d_delay: 10, d_ema: 0.95}   # OmniSafe CPPOPID's gains
    lambda_init: 0.0
    lambda_max: 100.0
    normalize_cost: true
    cost_gamma: 0.99
    cost_gae_lambda: 0.95
