display_name: PPO v2, no scan
env:
  id: fovgym/FovNavRandom-v2
  scenario: random
  config:
    observation:
      rna: sdf
      scan: false
    reward:
      out_of_view: 3.0
      low_margin: 0.5
      in_rna: 2.0
    layout:
      pool_size: 1024
  max_episode_steps: null
trained:
  run_dir: runs/study_v2/trials/ppo_random_v2_no_scan/seed_0
  model: final
  num_timesteps: 3006464
  seed: 0
  n_envs: 256
  commands:
  - 'fovgym study: ppo_random_v2_no_scan seed 0'
  wall_time_total_s: 582.31
  steps_per_s: 5163.0
  notes: 'seed 0 of seeds 0-4 of the study configs/study.yaml (variant ppo_random_v2_no_scan:
    env.config.observation.scan=false; fovgym study --config study, 2026-12-25, seeds 2-4
    with fovgym study --resume): a median of the validation scores (successes with every
    point in view on seeds 20000-20099, pool_seed 2: 78%, 81%, 81%, 78%, 75% for seeds 0-4;
    seeds 0 and 3 tie), not the best; final model of the 3M-step run on the native batched
    env (observation: state, rna_sdf, camera), beside another trial on the 2-core machine'
ppo:
  learning_rate: 0.001
  n_steps: 32
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch:
  - 128
  - 128
  log_std_init: -0.5
