"""The RNA shield (:mod:`fovgym.shield`) in training and evaluation.

* :class:`VecRNAShield`: an SB3 ``VecEnvWrapper`` that shields the actions of the training
  envs (the native batched env through :class:`fovgym.rl.sb3_vec.NativeVecEnv`, or a
  DummyVecEnv of PyBullet envs), subtracts ``penalty`` from the reward of a step whose
  action it replaced, and adds ``infos[i]["shield"]``. Put it above VecMonitor (episode
  statistics are the env's own rewards) and below VecNormalize.
* :class:`ShieldedPolicy` and :func:`shielded_spec`: ``fovgym eval shielded:SPEC`` runs any
  policy spec (planner, PPO run, shipped policy) with the shield between it and the env.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper

from fovgym.shield import RNAShield, ShieldCore, ShieldSettings, motion_of, shield_batch

SHIELD_PREFIX = "shielded:"
"""Policy-spec prefix of ``fovgym eval``: ``shielded:rna_planner``, ``shielded:runs/x``, ..."""


def _base(venv: VecEnv) -> VecEnv:
    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    return venv


class VecRNAShield(VecEnvWrapper):
    """Shield every sub-env's action before it is applied (see the module doc).

    Args:
        venv: SB3 vec env whose base is a NativeVecEnv or a DummyVecEnv of fovgym envs.
        settings: :class:`fovgym.shield.ShieldSettings` or a mapping (``penalty`` used here).
    """

    def __init__(self, venv: VecEnv, settings: "ShieldSettings | Mapping | None" = None) -> None:
        super().__init__(venv)
        from fovgym.rl.sb3_vec import NativeVecEnv
        self.settings = ShieldSettings.read(settings)
        base = _base(venv)
        if isinstance(base, NativeVecEnv):
            self._batched = base.venv
            self._core = ShieldCore(motion_of(self._batched), self.settings)
            self._shields = None
        elif isinstance(base, DummyVecEnv):
            self._batched = None
            self._shields = [RNAShield(e, self.settings) for e in base.envs]
        else:
            raise TypeError(f"venv: expected a NativeVecEnv or DummyVecEnv of fovgym envs, got {type(base).__name__}")
        self._replaced = np.zeros(self.num_envs, dtype=bool)
        self.steps = 0
        self.interventions = 0

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        a = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)
        if self._batched is not None:
            safe, res = shield_batch(self._batched, a, self._core)
            self._replaced = res.replaced.copy()
        else:
            out = []
            for i, sh in enumerate(self._shields):
                s, r = sh.shield_action(a[i])
                out.append(s)
                self._replaced[i] = bool(r.replaced[0])
            safe = np.stack(out)
        self.steps += self.num_envs
        self.interventions += int(self._replaced.sum())
        self.venv.step_async(safe)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        if self.settings.penalty > 0:
            rewards = rewards - np.float32(self.settings.penalty) * self._replaced
        for i, info in enumerate(infos):
            info["shield"] = float(self._replaced[i])
        return obs, rewards, dones, infos


class ShieldedPolicy:
    """A policy with the RNA shield between it and one env: ``act`` returns the shielded
    action. Counts ``steps`` and ``interventions`` over its life."""

    def __init__(self, policy: Any, env: Any, settings: "ShieldSettings | Mapping | None" = None) -> None:
        self.policy = policy
        self.shield = RNAShield(env, settings)
        self.steps = 0
        self.interventions = 0

    def reset(self) -> None:
        self.policy.reset()

    def act(self, obs: Any) -> np.ndarray:
        safe, res = self.shield.shield_action(self.policy.act(obs))
        self.steps += 1
        self.interventions += int(res.replaced[0])
        return safe


def shielded_spec(label: str, spec: str, inner: Any, settings: "ShieldSettings | Mapping | None" = None) -> Any:
    """The :class:`fovgym.rl.evaluate.PolicySpec` of ``shielded:<inner spec>``: the inner
    policy's env settings, its policy wrapped in :class:`ShieldedPolicy`."""
    from fovgym.rl.evaluate import PolicySpec

    def build(env: Any) -> ShieldedPolicy:
        return ShieldedPolicy(inner.build(env), env, settings)
    return PolicySpec(label or f"shielded:{inner.label}", spec, env_id=inner.env_id, observation=inner.observation,
                      build=build)

