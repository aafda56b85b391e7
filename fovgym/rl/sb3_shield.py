"""The RNA shield (:mod:`fovgym.shield`) inside SB3 training: :class:`VecRNAShield`, an SB3
``VecEnvWrapper`` that shields the actions of the training envs (the native batched env
through :class:`fovgym.rl.sb3_vec.NativeVecEnv`, or a DummyVecEnv of PyBullet envs),
subtracts ``penalty`` from the reward of a step whose action it replaced, and adds
``infos[i]["shield"]`` (:class:`fovgym.shield.Shield` does all three). The batched env's
sub-envs are shielded in one array decision, a DummyVecEnv's PyBullet envs one row each.
Put it above VecMonitor (episode statistics are the env's own rewards) and below VecNormalize.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper

from fovgym.rl.sb3_vec import NativeVecEnv
from fovgym.shield import Shield, ShieldConfig, ShieldCounts, require_fovgym_env


def _base(venv: VecEnv) -> VecEnv:
    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    return venv


class VecRNAShield(ShieldCounts, VecEnvWrapper):
    """Shield every sub-env's action before it is applied (see the module doc).

    Args:
        venv: SB3 vec env whose base is a NativeVecEnv or a DummyVecEnv of fovgym envs.
        settings: :class:`fovgym.shield.ShieldConfig` or a mapping (``penalty`` used here).
    """

    def __init__(self, venv: VecEnv, settings: "ShieldConfig | Mapping | None" = None) -> None:
        super().__init__(venv)
        self.shield = Shield(settings)
        self.settings = self.shield.settings
        base = _base(venv)
        if isinstance(base, NativeVecEnv):
            self._groups: list[tuple[Any, slice]] = [(base.venv, slice(0, self.num_envs))]
        elif isinstance(base, DummyVecEnv):
            for env in base.envs:
                require_fovgym_env(env)
            self._groups = [(env, slice(i, i + 1)) for i, env in enumerate(base.envs)]
        else:
            raise TypeError(f"venv: expected a NativeVecEnv or DummyVecEnv of fovgym envs, got {type(base).__name__}")
        self.shield.core_for(self._groups[0][0])       # fails now on settings this robot cannot brake with
        self._replaced = np.zeros(self.num_envs, dtype=bool)
        """Sub-envs whose last action the shield replaced."""

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        """Shield the (num_envs, action size) actions: the batched env at once, or each
        PyBullet env of a DummyVecEnv as its own row."""
        a = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)
        parts = [self.shield.before_step(env, a[rows]) for env, rows in self._groups]
        self._replaced = np.concatenate([res.replaced for _, res in parts])
        self.venv.step_async(np.concatenate([safe for safe, _ in parts]))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards, flags = self.shield.after_step(rewards, self._replaced)
        for info, flag in zip(infos, flags):
            info["shield"] = float(flag)
        return obs, rewards, dones, infos
