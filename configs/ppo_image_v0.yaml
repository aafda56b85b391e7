# The camera-image stretch of docs/agents.md: PPO on the PyBullet env (the batched env has no
# renderer) with the 64x64 RGB camera image obs["image"] beside the state, no RNA channel.
# SB3's MultiInputPolicy sends the image through its NatureCNN (CombinedExtractor) and the
# state through a flatten; VecNormalize leaves the image raw (SB3 scales uint8 images to
# [0, 1] itself). Rendering makes every step cost a TinyRenderer frame, so this trains at a
# few hundred steps/s: reported at the steps it reached in its budget, not at equal steps.
#   fovgym train --config ppo_image_v0
name: ppo_image
seed: 0
total_timesteps: 300000
n_envs: 2
vec_env: subproc            # one PyBullet env per core
checkpoint_freq: 20000
device: cpu
torch_threads: 1
progress_bar: true
env:
  id: fovgym/FovNavRandom-v0
  scenario: random
  max_episode_steps: null
  config:
    observation:
      rna: none
      image: true
      image_width: 64
      image_height: 64
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 256
ppo:
  learning_rate: 0.0003
  n_steps: 512              # per env (1,024 per update)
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
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  clip_reward: 10.0
eval:
  freq: 0
  episodes: 20
  seed: 20000
agent:
  raw_obs_keys: image
