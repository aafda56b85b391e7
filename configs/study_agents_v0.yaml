# The agents of docs/agents.md over 3 training seeds each (fovgym study --config study_agents_v0):
# the reward-shaped baseline (configs/ppo_native_v0.yaml, 1M steps, the env's default layout
# family) and, as overrides of it, the recipes configs/ppo_lagrangian_v0.yaml (view terms removed,
# PPO-Lagrangian on the cost), configs/ppo_shielded_v0.yaml (the RNA shield inside the training env
# with a 0.2 penalty per replaced action) and configs/ppo_pantilt_v0.yaml (the agent drives the
# head). Then fovgym report runs/study/agents.
# Cost: 12 runs x 1M steps; measured on the 2-core project machine: docs/agents.md.
name: agents
recipe: ppo_native_v0
overrides: []
variants:
  ppo_shaped: []
  ppo_lagrangian: [agent.algo=ppo_lagrangian, env.config.reward.out_of_view=0.0,
                   env.config.reward.low_margin=0.0, env.config.reward.in_rna=0.0]
  ppo_shield_trained: [agent.shield_training=true, agent.shield.penalty=0.2]
  ppo_pantilt: [env.id=fovgym/FovNavPanTilt-v0]
seeds: [0, 1, 2]
cpus_per_trial: 1
max_failures: 2
max_concurrent: 0
evaluation:
  validation:               # picks the shipped seed only (32 layouts no run trains on)
    scenario: random
    seeds: 20000-20099
    env_config: {layout: {pool_seed: 2}}
  sets:
    test:                   # new starts and goals on the env's default 32 layouts (trained on)
      scenario: random
      seeds: 10000-10099
    unseen:                 # 32 layouts no run trained or validated on
      scenario: random
      seeds: 10000-10099
      env_config: {layout: {pool_seed: 1}}
    paper_sim:
      scenario: paper_sim
      seeds: 10000-10019
  baselines: [rna_planner, straight]
report:
  comparisons: [[ppo_lagrangian, ppo_shaped], [ppo_shield_trained, ppo_shaped]]
  confidence: 0.95
  resamples: 2000
