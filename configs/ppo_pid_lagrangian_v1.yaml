# PID-Lagrangian PPO on the camera-model random layouts: configs/ppo_pid_lagrangian_v0.yaml's
# constrained agent (view terms of the reward removed, mean episode cost <= 1 step out of
# view, OmniSafe CPPOPID's gains, cost normalisation, 800k steps) on configs/ppo_v1.yaml's env
# and PPO settings (fovgym/FovNavRandom-v1, 256-layout pool, 128 envs x 32 steps, 8 epochs).
#   fovgym train --config ppo_pid_lagrangian_v1
# Over 5 seeds: fovgym study --config study_pid_lagrangian_v1 (docs/results.md "FovNav-v1").
# Every key is checked; command-line overrides: --set key.path=value.
name: ppo_pid_lagrangian_v1
seed: 0
total_timesteps: 800000     # env steps over all envs (the v0 baseline's budget)
n_envs: 128
vec_env: native             # the batched numpy env; evaluation runs in the PyBullet env
checkpoint_freq: 100000     # env steps
device: cpu
torch_threads: 1
progress_bar: false
env:
  id: fovgym/FovNavRandom-v1
  scenario: random
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:
    observation:
      rna: sdf              # signed distance + direction to the camera-model region
    reward:                 # no view terms: only the constraint keeps the view
      out_of_view: 0.0
      low_margin: 0.0
      in_rna: 0.0
    layout:
      pool_size: 256        # layouts trained on; boxes, plate depth and clearances are the
                            # v1 family's defaults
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
  freq: 100000              # env steps
  episodes: 20
  seed: 20000
agent:
  algo: ppo_lagrangian
  lagrangian:
    cost_limit: 1.0         # steps out of view per episode (info["cost"], the camera model's view)
    multiplier: pid
    pid: {kp: 0.1, ki: 0.01, kd: 0.01, d_delay: 10, d_ema: 0.95}   # OmniSafe CPPOPID's gains
    lambda_init: 0.0
    lambda_max: 100.0
    normalize_cost: true
    cost_gamma: 0.99
    cost_gae_lambda: 0.95
