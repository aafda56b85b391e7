# PID-Lagrangian PPO on FovNav-v2's random layouts: configs/ppo_pid_lagrangian_v1.yaml's
# constrained agent (the view terms of the reward removed, mean episode cost <= 1 step out of
# view, OmniSafe CPPOPID's gains, cost normalisation) moved onto configs/ppo.yaml's env, network
# and PPO settings (fovgym/FovNavRandom-v2, the RNA channel, the scan, 1,024-layout pool, 256
# envs x 32 steps).
#   fovgym train --config ppo_pid_lagrangian_v2
# Over seeds: fovgym study --config study_pid_lagrangian_v2 (docs/results.md "FovNav-v2").
# Every key is checked; command-line overrides: --set key.path=value.
name: ppo_pid_lagrangian_v2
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
    reward:                 # no view terms: only the constraint keeps the view
      out_of_view: 0.0
      low_margin: 0.0
      in_rna: 0.0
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
