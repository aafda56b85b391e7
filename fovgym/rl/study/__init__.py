"""Studies: recipe variants x training seeds as Ray Tune trials, and their statistics.

:mod:`~fovgym.rl.study.config` (the study config), :mod:`~fovgym.rl.study.results` (the
study directory and what its trials left there), :mod:`~fovgym.rl.study.runner` (the Tune
trials; the ``[ray]`` extra), :mod:`~fovgym.rl.study.report` (``fovgym report``) and
:mod:`~fovgym.rl.study.intervals` (interval estimates over runs). Only the runner needs Ray;
the config, results and report import neither Ray nor PyBullet nor torch.
"""
