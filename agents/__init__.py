"""Training and evaluation scripts (outside the package): train_ppo, evaluate."""
