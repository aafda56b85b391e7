# Head control on the camera-model random layouts (fovgym/FovNavPanTilt-v1): the v1 recipe
# (configs/ppo_v1.yaml) with the agent also driving the pan-tilt head, as a residual on the
# tracker's command (action.head: residual; a zero head action is the tracker, so the policy
# learns corrections, not the best view from scratch). fovgym train --config ppo_pantilt_v1;
# docs/agents.md "Head control" compares it with the tracker.
# Every key is checked; command-line overrides: --set key.path=value.
name: ppo_pantilt_v1
seed: 0
total_timesteps: 1000000    # env steps over all envs
n_envs: 128
vec_env: native             # the batched numpy env; evaluation runs in the PyBullet env
checkpoint_freq: 250000     # env steps
device: cpu
torch_threads: 1
progress_bar: true
env:
  id: fovgym/FovNavPanTilt-v1
  scenario: random
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:
    observation:
      rna: sdf              # signed distance + direction to the camera-model region
    reward:                 # the v0 recipe's view terms
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    action:
      head: residual        # the agent's head rates are added to the tracker's (fovgym/envs/head.py)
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
  freq: 250000              # env steps
  episodes: 20
  seed: 20000
