"""The RNA shield around the steps of fovgym envs: :class:`Shield` (decide, count,
penalise, flag) and its Gymnasium wrappers :class:`RNAShield` (one PyBullet env) and
:class:`RNAShieldVector` (the native batched env). :mod:`fovgym.rl.sb3_shield` and
:class:`fovgym.rl.policy_specs.ShieldedPolicy` adapt the same :class:`Shield` to SB3 and
to ``fovgym eval shielded:SPEC``."""

from __future__ import annotations

from typing import Any, Mapping

import gymnasium as gym
import numpy as np

from fovgym.shield.core import ShieldCore, ShieldResult
from fovgym.shield.envs import EnvReader, is_batched, motion_of
from fovgym.shield.rollout import rollout
from fovgym.shield.settings import ShieldConfig


class Shield:
    """The RNA shield around the steps of N robots, as every shield wrapper uses it: before
    a step :meth:`before_step` shields the policy's actions (:class:`ShieldCore`) and counts
    the actions and the replaced ones; after it :meth:`after_step` lowers the reward of each
    step whose action was replaced by ``settings.penalty`` and gives ``info["shield"]`` (1.0
    replaced, else 0.0).

    Args:
        settings: :class:`ShieldConfig` or a mapping of them.
    """

    def __init__(self, settings: "ShieldConfig | Mapping | None" = None) -> None:
        self.settings = ShieldConfig.read(settings)
        self.steps = 0
        """Actions shielded (every robot, all episodes)."""
        self.interventions = 0
        """Actions the shield replaced."""
        self._core: ShieldCore | None = None
        self._world: Any = None
        self._readers: dict[int, EnvReader] = {}

    def core_for(self, env: Any) -> ShieldCore:
        """The decision part for ``env``'s robot (a PyBullet or batched fovgym env), rebuilt
        when the env's world settings change."""
        world = env.unwrapped.config.world_config()
        if self._core is None or self._world != world:
            self._core = ShieldCore(motion_of(env), self.settings)
            self._world = world
        return self._core

    def reader_for(self, env: Any) -> EnvReader:
        """The state reader of ``env`` (one per env, kept)."""
        reader = self._readers.get(id(env))
        if reader is None or reader.env is not env:
            reader = self._readers[id(env)] = EnvReader(env, self.settings)
        return reader

    def decide(self, env: Any, actions: np.ndarray) -> tuple[np.ndarray, ShieldResult]:
        """The actions (N, action size; float32) ``env`` is to get for the policy's ``actions``
        and the decision, counting nothing."""
        core = self.core_for(env)
        model, states, head = self.reader_for(env).read()
        a = np.asarray(actions, dtype=np.float64)
        n = states.x.shape[0]
        if a.ndim != 2 or a.shape[0] != n:
            raise ValueError(f"actions: expected shape ({n}, {head.action_dim}), got {a.shape}")
        res = core.filter(model, states, a, head)
        return res.actions.astype(np.float32), res

    def backup_safe(self, env: Any) -> np.ndarray:
        """(N,) bool: braking now (the backup) keeps every point of ``env``'s robots in view:
        the states in the safe set (at a reset, the starts the claim covers)."""
        core = self.core_for(env)
        model, states, _ = self.reader_for(env).read()
        worst, settled = rollout(model, states, np.zeros((states.x.shape[0], 2)), core.settings.backup_steps)
        return core.safe(model, worst, settled)

    def before_step(self, env: Any, actions: np.ndarray) -> tuple[np.ndarray, ShieldResult]:
        """:meth:`decide`, counting the actions and the replaced ones."""
        safe, res = self.decide(env, actions)
        self.steps += len(res.replaced)
        self.interventions += int(res.replaced.sum())
        return safe, res

    def after_step(self, rewards: np.ndarray, replaced: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The (N,) rewards of the step taken, less ``penalty`` where the action was
        ``replaced`` (their dtype kept), and ``info["shield"]``: (N,) 1.0 replaced, else 0.0."""
        rewards = np.asarray(rewards)
        if self.settings.penalty > 0:
            rewards = rewards - rewards.dtype.type(self.settings.penalty) * replaced
        return rewards, replaced.astype(np.float64)


def shield_batch(venv: Any, actions: np.ndarray, shield: "Shield | None" = None) -> tuple[np.ndarray, ShieldResult]:
    """Shield the actions (N, action size) of a native batched env (before its ``step``):
    the actions to pass on (float32) and the decision. Counts nothing and changes no reward."""
    if not is_batched(venv):
        raise TypeError(f"venv: expected a fovgym batched env (FovNavVectorEnv), got {type(venv).__name__}")
    return (shield or Shield()).decide(venv, actions)


class ShieldCounts:
    """``steps`` (actions shielded) and ``interventions`` (actions replaced) of a wrapper's
    :class:`Shield` (its ``shield``), over the wrapper's life."""

    shield: Shield

    @property
    def steps(self) -> int:
        return self.shield.steps

    @property
    def interventions(self) -> int:
        return self.shield.interventions


class RNAShield(ShieldCounts, gym.Wrapper):
    """Wrap any fovgym PyBullet env: each action goes through the RNA shield (see
    :mod:`fovgym.shield`) before the env applies it. ``RNAShield(env).unwrapped`` is the env
    (planners still see it).

    Info keys added on every step: ``shield`` (1.0 replaced, else 0.0), ``shield_level``
    (``LEVEL_*``), ``shield_margin`` (px, the smallest predicted margin of the applied
    action's plan). With ``penalty`` > 0 the reward of a replaced step is lowered by it.

    Args:
        env: a fovgym env (``gym.make("fovgym/FovNav...")``, possibly wrapped).
        settings: :class:`ShieldConfig` or a mapping of them.
    """

    def __init__(self, env: gym.Env, settings: "ShieldConfig | Mapping | None" = None) -> None:
        super().__init__(env)
        self.shield = Shield(settings)
        self.settings = self.shield.settings
        self.shield.reader_for(self.env)          # fails early on anything but a fovgym env
        self.shield.core_for(self.env)            # and on settings this robot cannot brake with

    @property
    def core(self) -> ShieldCore:
        """The decision part, rebuilt when the env's world settings change."""
        return self.shield.core_for(self.env)

    def shield_action(self, action: np.ndarray) -> tuple[np.ndarray, ShieldResult]:
        """The action the env will get for ``action`` (same shape, float32) and the decision."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        dims = self.env.unwrapped.action_space.shape[0]
        if a.shape != (dims,):
            raise ValueError(f"action: expected {dims} numbers in [-1, 1], got shape {np.shape(action)}")
        safe, res = self.shield.before_step(self.env, a[None, :])
        return safe[0], res

    def step(self, action: np.ndarray):
        safe, res = self.shield_action(action)
        obs, reward, terminated, truncated, info = self.env.step(safe)
        rewards, flags = self.shield.after_step(np.array([reward], dtype=np.float64), res.replaced)
        info = dict(info)
        info["shield"] = float(flags[0])
        info["shield_level"] = int(res.level[0])
        info["shield_margin"] = float(res.margin[0])
        return obs, float(rewards[0]), terminated, truncated, info


class RNAShieldVector(ShieldCounts, gym.vector.VectorWrapper):
    """The RNA shield around a native batched env (``gym.make_vec(...,
    vectorization_mode="vector_entry_point")``), all sub-envs in one array decision: info
    gains ``shield`` (N,) 1.0 where the action was replaced. With ``penalty`` > 0 the rewards
    of replaced steps are lowered by it."""

    def __init__(self, env: gym.vector.VectorEnv, settings: "ShieldConfig | Mapping | None" = None) -> None:
        super().__init__(env)
        if not is_batched(env):
            raise TypeError(f"venv: expected a fovgym batched env (FovNavVectorEnv), got {type(env).__name__}")
        self.shield = Shield(settings)
        self.settings = self.shield.settings
        self.shield.core_for(env)

    @property
    def core(self) -> ShieldCore:
        """The decision part, rebuilt when the env's world settings change."""
        return self.shield.core_for(self.env)

    def step(self, actions: np.ndarray):
        safe, res = self.shield.before_step(self.env, actions)
        obs, reward, terminated, truncated, info = self.env.step(safe)
        reward, flags = self.shield.after_step(reward, res.replaced)
        info = dict(info)
        info["shield"] = flags
        info["_shield"] = np.ones(res.replaced.shape, dtype=bool)
        return obs, reward, terminated, truncated, info
