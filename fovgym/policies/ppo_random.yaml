env:
  id: fovgym/FovNavRandom-v0
  scenario: random
  config:
    observation:
      rna: sdf
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 256
  max_episode_steps: null
trained:
  run_dir: runs/ppo/ppo_random256
  model: step:1100000
  num_timesteps: 1100000
  seed: 0
  n_envs: 4
  commands:
  - python agents/train_ppo.py --config configs/ppo.yaml --no-progress --run-dir runs/ppo/ppo_random256
  wall_time_total_s: 2417.58
  steps_per_s: 620.9
  notes: 'checkpoint at 1,100,000 of the 1,500,000-step run (wall time to it ~2,030
    s of 2,418 s, two runs sharing the 2-core machine), picked with agents/pick_checkpoint.py
    runs/ppo/ppo_random256 --env-config ''{layout: {pool_seed: 2}}'': validation seeds
    20000-20099 on 32 layouts the run never saw; the test seeds 10000-10099 were not
    used for the pick'
ppo:
  learning_rate: 0.0003
  n_steps: 512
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
