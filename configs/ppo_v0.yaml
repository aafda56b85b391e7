# PPO on random layouts (fovgym/FovNavRandom-v0) on the native batched env: fovgym train
# --config ppo_v0; with
# --set env.config.observation.rna=none, its ablation. The shipped policies
# (fovgym/policies/*.yaml) are the median-validation seeds of the study (configs/study_v0.yaml)
# of this recipe's previous version (commit 3a624bc: 32 envs x 128 steps, 10 epochs, lr 3e-4,
# 1.5M steps), which fovgym/bench/train.py keeps as recipe_r2 (--set overrides there).
# Every key is checked (an unknown key is an error naming its path and the key it probably
# meant); command-line overrides: --set key.path=value. For a fixed scenario set
# env.id: fovgym/FovNav-v0 and env.scenario: paper_sim (and drop env.config.layout).
name: ppo_random
seed: 0
total_timesteps: 1200000    # env steps over all envs: 176 s of training at 6,800 steps/s beside
                            # other jobs on the 2-core project machine (seed 0; 13,000 steps/s
                            # when less loaded); final model on validation (seeds 20000-20099,
                            # pool_seed 2, PyBullet): 100% success, 100% of steps in view.
                            # Time to quality (fovgym bench train, docs/training.md): 62/94/121 s
                            # for seeds 0-2 (811k-934k steps); the recipe of commit 3a624bc
                            # (recipe_r2: 32 envs x 128 steps, 10 epochs, lr 3e-4, 1.5M steps)
                            # took 141/282/180 s and 5.6-6.6 min for its 1.5M steps
n_envs: 256                 # many sub-envs: the batched env's per-call cost is shared
vec_env: native             # the batched numpy env (fovgym/envs/vector.py); evaluation runs in
                            # the PyBullet env (sim-to-sim)
checkpoint_freq: 200000     # env steps
device: cpu
torch_threads: 1            # small MLPs: more threads only contend with the env
progress_bar: true
env:
  id: fovgym/FovNavRandom-v0
  scenario: random
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:                   # FovNav config overrides (fovgym/envs/config.py)
    observation:
      rna: sdf              # signed distance + direction to RNA; the ablation trains with none
    reward:                 # heavier view terms than the env's defaults (1.0, 0.2, 0.5): at
      out_of_view: 3.0      # full speed progress pays +1 per step, so with the defaults cutting
      low_margin: 0.5       # through RNA while losing one of five points still pays
      in_rna: 2.0
    layout:
      pool_size: 256        # marker layouts trained on (the env's default pool is 32): more
                            # layouts generalise better to unseen ones; ~3.5 MB each in memory
      boundary_offset: [-1.0, 0.3]  # marker centres up to 1 m inside the workspace (the env's
                            # default: 0-0.3 m outside), so training meets plates it can hit, as
                            # in paper_sim; one run without them drove into paper_sim's low
                            # plate (README)
      plate_clearance: 0.45 # start and goal this far from every plate footprint, m
ppo:
  learning_rate: 0.001      # larger than SB3's 3e-4: fewer, larger updates per second of wall time
  n_steps: 32               # per env (8,192 per update)
  batch_size: 4096          # two minibatches per epoch
  n_epochs: 5               # with lr 1e-3; 8 epochs of 1,024 at lr 5e-4 stepped half as fast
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
  freq: 250000              # env steps (each evaluation: 20 PyBullet episodes, ~6 s)
  episodes: 20
  seed: 20000               # validation seeds 20000..20019 pick the best model; the README's
                            # test table uses 10000..10099
