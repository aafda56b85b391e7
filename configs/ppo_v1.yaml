# PPO on the camera-model random layouts (fovgym/FovNavRandom-v1: 0-3 box obstacles, plates
# up to 0.5 m inside the workspace, one-sided plates, shadows) on the native batched env:
# fovgym train --config ppo_v1; with --set env.config.observation.rna=none, its ablation.
# The shipped v1 policies (fovgym/policies/ppo_random_v1*.yaml) are the median-validation seeds
# of the study of this recipe (configs/study_v1.yaml, docs/results.md "FovNav-v1").
# The training settings are the first fast recipe of issue 21 (128 envs x 32 steps, 8 epochs,
# lr 5e-4; configs/ppo_v0.yaml at commit 61bf76e: 114 s to 99% validation success on v0);
# configs/ppo_v0.yaml has since moved to 256 envs, lr 1e-3. The layout section is the v1
# family's own defaults (fovgym/envs/config.py, RANDOM_LAYOUT_V1_DEFAULTS) with a 256-layout
# pool. 1M steps took 859-1,779 s beside 5-7 other jobs on the 2-core machine (1,169 steps/s).
# Every key is checked; command-line overrides: --set key.path=value.
name: ppo_random_v1
seed: 0
total_timesteps: 1000000    # env steps over all envs
n_envs: 128
vec_env: native             # the batched numpy env; evaluation runs in the PyBullet env
checkpoint_freq: 250000     # env steps
device: cpu
torch_threads: 1
progress_bar: true
env:
  id: fovgym/FovNavRandom-v1
  scenario: random
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:
    observation:
      rna: sdf              # signed distance + direction to the camera-model region
    reward:                 # the v0 recipe's view terms
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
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
