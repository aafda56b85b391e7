# PPO on FovNav-v0 / paper_sim (agents/train_ppo.py --config configs/ppo_paper_sim.yaml): the recipe
# of the shipped ppo_paper_sim policies (fovgym demo). The random-layout recipe is configs/ppo.yaml.
# Every key is checked (an unknown key is an error naming its path); command-line
# overrides: --set key.path=value, e.g. --set env.config.observation.rna=none.
name: ppo_paper_sim
seed: 0
total_timesteps: 200000     # env steps over all envs
n_envs: 1                   # > 1: SubprocVecEnv (spawn), else DummyVecEnv; on the 2-core
                            # project machine 1 env ran 805 steps/s, 2 subprocess envs 388
checkpoint_freq: 20000      # env steps
device: cpu
torch_threads: 1           # small MLPs: more threads only contend with the env
progress_bar: true
env:
  id: fovgym/FovNav-v0
  scenario: paper_sim
  max_episode_steps: null   # null: the registered limit (600 steps = 60 s)
  config:                   # FovNav config overrides (fovgym/envs/config.py)
    observation:
      rna: both             # the ablation trains with: none
ppo:
  learning_rate: 0.0003
  n_steps: 1024             # per env
  batch_size: 128
  n_epochs: 10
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
  freq: 10000               # env steps
  episodes: 10
  seed: 10000               # held-out seeds 10000..10009
