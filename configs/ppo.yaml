# PPO on FovNav-v2's random layouts (fovgym/FovNavRandom-v2: a camera per layout, 1-3
# markers of 4, 5 or 9 points at the edge and inside, 0-6 boxes, walls with a gap and
# pillars), seeing the RNA as a signed distance, the range scan and the camera's parameters,
# on the native batched env: fovgym train --config ppo. Its ablations: --set
# env.config.observation.rna=none (no RNA channel), --set env.config.observation.scan=false
# (no scan). The v0 and v1 recipes are configs/ppo_v0.yaml and configs/ppo_v1.yaml.
# Every key is checked (an unknown key is an error naming its path and the key it probably
# meant); command-line overrides: --set key.path=value. For a fixed scenario set
# env.id: fovgym/FovNav-v2 and env.scenario: paper_sim (and drop env.config.layout).
name: ppo_random_v2
seed: 0
total_timesteps: 3000000    # env steps over all envs
n_envs: 256                 # many sub-envs: the batched env's per-call cost is shared
vec_env: native             # the batched numpy env (fovgym/envs/vector.py); evaluation runs in
                            # the PyBullet env (sim-to-sim)
checkpoint_freq: 500000     # env steps
device: cpu
torch_threads: 1            # small MLPs: more threads only contend with the env
progress_bar: true
env:
  id: fovgym/FovNavRandom-v2
  scenario: random
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:                   # FovNav config overrides (fovgym/envs/config.py)
    observation:
      rna: sdf              # signed distance + direction to the camera-model region; obs["scan"]
                            # and obs["camera"] are the v2 defaults
    reward:                 # the v0/v1 recipes' view terms
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 1024       # layouts trained on (the env's default pool is 64): generalising to
                            # unseen scenes needs many; built once into the disk cache
ppo:
  learning_rate: 0.001
  n_steps: 32               # per env (8,192 per update)
  batch_size: 4096          # two minibatches per epoch
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch: [128, 128]      # the scan adds 32 inputs and the family is wider than v0's
  log_std_init: -0.5
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  clip_reward: 10.0
eval:
  freq: 500000              # env steps (each evaluation: 20 PyBullet episodes)
  episodes: 20
  seed: 20000               # validation seeds (fovgym.rl.validation); the test sets use 10000..
