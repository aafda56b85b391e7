# PPO with the 32x32 RNA raster (observation rna: raster, no sdf) as a (1, 32, 32) image to a
# small CNN features extractor (fovgym.rl.extractors.RasterCNN; the raster is not normalised);
# otherwise configs/ppo_native_v0.yaml. Compare with rna: sdf (ppo_native) and rna: none.
#   fovgym train --config ppo_cnn_v0
name: ppo_cnn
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
      rna: raster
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
agent:
  extractor:
    kind: raster_cnn
    raster_key: rna
    channels:
    - 16
    - 32
    - 32
    raster_features: 64
  raw_obs_keys: rna
