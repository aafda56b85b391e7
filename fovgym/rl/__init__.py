"""fovgym's reinforcement-learning library: training recipes, PPO training with
Stable-Baselines3, checkpoints, policy loading, evaluation against the planners, shipping
and checkpoint picking. ``fovgym train``/``fovgym eval`` and the scripts in ``agents/``
are thin command lines over it. Needs the ``train`` extra (``pip install fovgym[train]``).
"""
