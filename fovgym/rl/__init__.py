"""fovgym's reinforcement-learning library. ``fovgym train``/``eval``/``pick``/``ship``/
``study``/``report`` and the scripts in ``agents/`` are thin command lines over it
(:mod:`fovgym.cli.commands`). Needs the ``train`` extra (``pip install fovgym[train]``).

The SB3 path is flat: recipes (:mod:`~fovgym.rl.recipe`), the model a recipe makes
(:mod:`~fovgym.rl.sb3_model`), training (:mod:`~fovgym.rl.train`, its envs and
checkpoints), policies and their specs, evaluation, summaries, figures, pick and ship. All
of it stands on :mod:`~fovgym.rl.runs`, the run directory both engines write. RLlib
training lives in :mod:`fovgym.rl.rllib` (the ``[ray]`` extra), studies and their
statistics in :mod:`fovgym.rl.study`.
"""
