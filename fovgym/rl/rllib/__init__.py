"""PPO with RLlib (new API stack, the ``[ray]`` extra): the trainer of ``fovgym train
--engine rllib`` (:mod:`~fovgym.rl.rllib.trainer`), its checkpoints
(:mod:`~fovgym.rl.rllib.checkpoints`, readable without Ray) and the trained policy for
``fovgym eval`` (:mod:`~fovgym.rl.rllib.policy`). Ray is imported only where it is used.
"""
