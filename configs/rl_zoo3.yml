# rl-zoo3 hyperparameters (PPO) for fovgym's env ids: pass this file with -conf, e.g.
#   python -m rl_zoo3.train --algo ppo --env fovgym/FovNav-v2 --gym-packages fovgym \
#     -conf "$(python -c 'import fovgym.rl.clients as c; print(c.RL_ZOO3_CONF)')"
# (docs/clients.md). Without it rl-zoo3 falls back to its `default` entry (MlpPolicy), which
# SB3 refuses for fovgym's Dict observation ("You must use MultiInputPolicy ...").
# rl-zoo3 steps the PyBullet env in a DummyVecEnv (about 1,000 steps/s per core); for the
# batched numpy env and long runs use `fovgym train` (configs/ppo.yaml) instead.
# Override any key on the command line: -n 500000, --hyperparams n_envs:4, or env options with
# --env-kwargs config:"dict(observation=dict(rna='sdf'))".
# The file ends in .yml so that fovgym's recipe loader (configs/*.yaml) does not list it.

fovgym/FovNav-v2: &fovnav-ppo
  policy: 'MultiInputPolicy'  # the observation is a Dict (state, rna, rna_sdf, scan, camera)
  normalize: true             # VecNormalize on every observation key and on the reward
  n_envs: 8
  n_timesteps: !!float 1e5    # a smoke-scale default: raise it with -n (the shipped policies
                              # trained for millions of steps)
  n_steps: 256                # per env: 2,048 steps per update
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-0.5)"

fovgym/FovNavRandom-v2: *fovnav-ppo    # random layouts (a pool of 64 built into the disk cache)
fovgym/FovNavPanTilt-v2: *fovnav-ppo   # the pan and tilt are actions too (4 of them)
fovgym/FovNav-v1: *fovnav-ppo          # the v1 ids: observation state, rna, rna_sdf
fovgym/FovNavRandom-v1: *fovnav-ppo
fovgym/FovNavPanTilt-v1: *fovnav-ppo
