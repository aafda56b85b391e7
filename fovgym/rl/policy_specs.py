"""Policy specs: the text that names a policy for ``fovgym eval`` (and the study, pick and
the scripts), parsed in this one place into a :class:`PolicySpec`.

- ``rna_planner`` or ``straight``: the planners of :mod:`fovgym.planners`;
- an RLlib run directory (``fovgym train --engine rllib``; its newest complete
  checkpoint, :class:`fovgym.rl.rllib.policy.RLlibPolicy`; needs the ``[ray]`` extra);
- a PPO run directory (its ``final_model.zip`` + ``vecnormalize.pkl``, or its newest
  complete checkpoint, and its ``config.yaml``) or a model zip (stats and env config found
  next to it, see :func:`fovgym.rl.policy.find_policy_files`);
- ``shipped`` (or ``shipped:<name>``): a policy shipped in ``fovgym/policies/``;
- ``shielded:<spec>``: any of these with the RNA shield between it and the env
  (:class:`ShieldedPolicy`);
- any of these prefixed with ``label=`` to name the policy in the tables.

A trained policy (either engine) brings the env id and observation settings it was trained
with; the planners use the evaluation's env.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import gymnasium as gym
import numpy as np

from fovgym.core.errors import ConfigError
from fovgym.envs import DEFAULT_ENV_ID, env_version
from fovgym.planners import PLANNERS, RNAPlanner
from fovgym.rl.policy import (
    SHIPPED,
    Policy,
    PPOPolicy,
    TrainedPolicy,
    find_policy_files,
    shipped_display_name,
    shipped_policies,
)
from fovgym.rl.rllib.checkpoints import is_rllib_run
from fovgym.rl.rllib.policy import RLlibPolicy
from fovgym.shield import RNAShield, ShieldConfig, ShieldCounts

INTERFACE_SECTIONS = ("observation", "action")
"""Env config sections a trained policy brings to its evaluation env: what it observes and
what its actions mean (``action.head: residual`` vs ``agent`` on FovNavPanTilt-v*). The
rest of the config, rewards included, is the evaluation's."""
SHIELD_PREFIX = "shielded:"
"""Policy-spec prefix of the RNA shield: ``shielded:rna_planner``, ``shielded:runs/x``, ..."""
SHIPPED_PREFIX = "shipped"
"""``shipped`` (the first shipped policy) or ``shipped:<name>``."""


@dataclass
class PolicySpec:
    """One policy to evaluate: its label, the env settings it needs, and how to build it."""

    label: str
    spec: str
    env_id: str | None = None                    # None: the evaluation's env id
    interface: dict = field(default_factory=dict)  # env config sections the policy was trained
                                                   # with and needs (INTERFACE_SECTIONS)
    build: Callable[[gym.Env], Policy] | None = None
    display_name: str | None = None              # shown in tables and figures with the label


def _planner_spec(label: str, name: str, planner_kwargs: Mapping[str, Any]) -> PolicySpec:
    kwargs = dict(planner_kwargs) if name == RNAPlanner.name else {}
    return PolicySpec(label, name, build=lambda env: PLANNERS[name](env.unwrapped, **kwargs))


def trained_spec(label: str, spec: str, policy: TrainedPolicy) -> PolicySpec:
    """The spec of a trained policy (SB3 or RLlib): its training env id and the config
    sections of :data:`INTERFACE_SECTIONS` it was trained with; ``build`` checks the env's
    spaces against the policy's."""
    env = policy.env
    trained = env.get("config", {}) if env else {}
    interface = {key: dict(trained[key]) for key in INTERFACE_SECTIONS if trained.get(key) is not None}

    def build(e: gym.Env) -> Policy:
        policy.check_env(e)
        return policy
    return PolicySpec(label, spec, env_id=env.get("id") if env else None, interface=interface, build=build)


class ShieldedPolicy(ShieldCounts):
    """A policy with the RNA shield between it and one env (``fovgym eval shielded:SPEC``):
    ``act`` returns the shielded action. Counts ``steps`` and ``interventions`` over its life.

    Args:
        policy: any :class:`Policy` bound to ``env``.
        env: the fovgym PyBullet env it acts in.
        settings: :class:`fovgym.shield.ShieldConfig` or a mapping of them.
    """

    def __init__(self, policy: Policy, env: gym.Env, settings: "ShieldConfig | Mapping | None" = None) -> None:
        self.policy = policy
        self.shield = RNAShield(env, settings)

    def reset(self) -> None:
        self.policy.reset()

    def act(self, obs: Any) -> np.ndarray:
        return self.shield.shield_action(self.policy.act(obs))[0]


def shielded_spec(label: str, spec: str, inner: PolicySpec) -> PolicySpec:
    """The spec of ``shielded:<inner spec>``: the inner policy's env settings, its policy
    wrapped in :class:`ShieldedPolicy` (default shield settings)."""
    def build(env: gym.Env) -> ShieldedPolicy:
        return ShieldedPolicy(inner.build(env), env)
    return PolicySpec(label or f"{SHIELD_PREFIX}{inner.label}", spec, env_id=inner.env_id,
                      interface=inner.interface, build=build,
                      display_name=f"{inner.display_name}, shielded" if inner.display_name else None)


def parse_policy(text: str, planner_kwargs: Mapping[str, Any] | None = None) -> PolicySpec:
    """A :class:`PolicySpec` from ``[label=]spec`` (see the module doc).

    Raises:
        ConfigError: an unknown spec.
        FileNotFoundError: no such shipped policy, or a run without a model.
    """
    label, sep, spec = text.partition("=")
    if not sep:
        label, spec = "", text
    if spec.startswith(SHIELD_PREFIX):
        return shielded_spec(label, spec, parse_policy(spec[len(SHIELD_PREFIX):], planner_kwargs))
    if spec in PLANNERS:
        return _planner_spec(label or spec, spec, planner_kwargs or {})
    if spec == SHIPPED_PREFIX or spec.startswith(f"{SHIPPED_PREFIX}:"):
        names = shipped_policies()
        name = spec.partition(":")[2] or (names[0] if names else "")
        if name not in names:
            raise FileNotFoundError(f"{spec}: no such shipped policy in {SHIPPED} (have: {names or 'none'})")
        found = trained_spec(label or name, spec, PPOPolicy(find_policy_files(SHIPPED / f"{name}.zip")))
        found.display_name = shipped_display_name(name)
        return found
    path = Path(spec)
    if path.exists() and is_rllib_run(path):
        return trained_spec(label or f"rllib:{path.name}", spec, RLlibPolicy(path))
    if path.exists():
        default = f"ppo:{path.name if path.is_dir() else path.stem}"
        return trained_spec(label or default, spec, PPOPolicy(find_policy_files(path)))
    raise ConfigError("policies", spec, f"unknown policy: expected one of {sorted(PLANNERS)}, 'shipped', "
                        "a PPO run directory or a model .zip (optionally label=spec)")


def default_policies(env_id: str = DEFAULT_ENV_ID) -> list[str]:
    """The planners and every shipped policy made for ``env_id``'s version (``fovgym eval``
    without policies)."""
    return [*PLANNERS, *(f"shipped:{n}" for n in shipped_policies(env_version(env_id)))]
