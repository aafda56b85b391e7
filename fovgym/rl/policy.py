"""The policies ``fovgym eval`` runs: what a policy must do (:class:`Policy`, :class:`TrainedPolicy`)
and trained SB3 PPO policies on disk: locating a run's model, stats and env settings,
loading them to act, and the policies shipped inside the package (``fovgym/policies/``).
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import yaml

from fovgym.envs import env_version
from fovgym.rl.checkpoints import MODEL_FILE, STATS_FILE, STATS_SUFFIX, latest_checkpoint
from fovgym.rl.runs import CONFIG_FILE
from fovgym.rl.validation import act

SHIPPED = Path(str(resources.files("fovgym") / "policies"))
"""Folder of the shipped policies: <name>.zip, <name>.vecnormalize.pkl, <name>.yaml."""


class Policy(Protocol):
    """What the evaluation needs from a policy bound to one env: ``reset()`` after each
    ``env.reset()`` (a new episode), then ``act(obs)`` per step."""

    def reset(self) -> None: ...

    def act(self, obs: Any) -> np.ndarray: ...


class TrainedPolicy(Policy, Protocol):
    """A trained policy (either engine): it also knows the env settings it was trained with
    (``env``: the recipe's ``env`` section, may be {}) and checks an env against them."""

    env: dict

    def check_env(self, env: gym.Env) -> None: ...


@dataclass(frozen=True)
class PolicyFiles:
    """A trained PPO policy on disk: model zip, VecNormalize stats, env settings (may be {})."""

    model: Path
    stats: Path | None
    env: dict


def _read_env_settings(config_path: Path) -> dict:
    data = yaml.safe_load(config_path.read_text()) or {}
    return dict(data.get("env", {}))


def find_policy_files(spec: str | Path) -> PolicyFiles:
    """Locate model, stats and env settings for a run directory or a model zip.

    Run directory: ``final_model.zip`` + ``vecnormalize.pkl`` (else the newest complete
    checkpoint) and ``config.yaml``. Zip ``x.zip``: stats from ``x.vecnormalize.pkl``,
    ``best_vecnormalize.pkl`` (for ``best_model.zip``) or ``vecnormalize.pkl`` beside it;
    env settings from ``x.yaml`` or the ``config.yaml`` of its folder or the folder above.
    """
    path = Path(spec)
    if path.is_dir():
        model, stats = path / MODEL_FILE, path / STATS_FILE
        if not model.is_file():
            found = latest_checkpoint(path)
            if found is None:
                raise FileNotFoundError(f"{path}: no final_model.zip and no complete checkpoint")
            model, stats = found.model, found.stats
        config = path / CONFIG_FILE
        return PolicyFiles(model, stats if stats.is_file() else None,
                           _read_env_settings(config) if config.is_file() else {})
    if path.suffix != ".zip" or not path.is_file():
        raise FileNotFoundError(f"{spec}: expected a PPO run directory or a model .zip")
    candidates = [path.with_name(f"{path.stem}{STATS_SUFFIX}"),
                  path.with_name(path.stem.replace("model", "vecnormalize") + ".pkl"),
                  path.with_name(STATS_FILE)]
    stats = next((c for c in candidates if c.is_file()), None)
    env: dict = {}
    for config in (path.with_suffix(".yaml"), path.parent / CONFIG_FILE, path.parent.parent / CONFIG_FILE):
        if config.is_file():
            env = _read_env_settings(config)
            break
    return PolicyFiles(path, stats, env)


def _same_shape(trained: tuple, env: tuple) -> bool:
    """Whether a trained key's shape fits the env's: equal, or an (H, W, C) image that SB3
    trained channel-first as (C, H, W) (VecTransposeImage; ``predict`` transposes it back)."""
    return trained == env or (len(env) == 3 and trained == (env[2], env[0], env[1]))


class PPOPolicy:
    """A trained SB3 PPO policy: normalises the observation with the training stats and
    acts deterministically.

    Args:
        files: see :func:`find_policy_files`.
        device: torch device.
    """

    def __init__(self, files: PolicyFiles, device: str = "cpu"):
        # SB3 (and torch) only when a PPO policy is loaded: evaluating planners loads neither
        from stable_baselines3 import PPO
        self.files = files
        self.model = PPO.load(str(files.model), device=device)
        self.stats = None
        if files.stats is not None:
            with open(files.stats, "rb") as fh:
                self.stats = pickle.load(fh)
            self.stats.training = False

    @property
    def env(self) -> dict:
        """The env settings it was trained with (may be {})."""
        return self.files.env

    def check_env(self, env: gym.Env) -> None:
        """Raise ValueError when ``env``'s spaces differ from the ones the policy was trained on."""
        want, have = self.model.observation_space, env.observation_space
        if isinstance(want, gym.spaces.Dict) and isinstance(have, gym.spaces.Dict):
            mismatch = {k: (want[k].shape if k in want.spaces else None, have[k].shape if k in have.spaces else None)
                        for k in set(want.spaces) | set(have.spaces)
                        if k not in want.spaces or k not in have.spaces
                        or not _same_shape(want[k].shape, have[k].shape)}
        else:
            mismatch = {} if want.shape == have.shape else {"obs": (want.shape, have.shape)}
        if mismatch or self.model.action_space.shape != env.action_space.shape:
            raise ValueError(f"{self.files.model}: trained on other spaces than the env's "
                             f"(observation key: (trained, env) shapes {mismatch}; actions "
                             f"{self.model.action_space.shape} vs {env.action_space.shape}); "
                             "evaluate it with the observation config it was trained with")

    def reset(self) -> None:
        """Nothing to forget between episodes (the MLP policy has no memory)."""

    def act(self, obs: Any) -> np.ndarray:
        return act(self.model, self.stats, obs)


def shipped_display_name(name: str) -> str | None:
    """The ``display_name`` of shipped policy ``name`` (its ``<name>.yaml``), None without one."""
    path = SHIPPED / f"{name}.yaml"
    data = yaml.safe_load(path.read_text()) if path.is_file() else None
    value = data.get("display_name") if isinstance(data, dict) else None
    return str(value) if value else None


def shipped_policies(version: int | None = None) -> list[str]:
    """Names of the policies in ``fovgym/policies/`` (``<name>.zip``); with ``version``, only
    those trained on an env id of that version (``env.id`` of ``<name>.yaml``: a v0 policy
    for the v0 ids, a v1 policy for the v1 ids)."""
    names = sorted(p.stem for p in SHIPPED.glob("*.zip")) if SHIPPED.is_dir() else []
    if version is None:
        return names
    return [n for n in names if (env := shipped_env_id(n)) is not None and env_version(env) == version]


def shipped_env_id(name: str) -> str | None:
    """The env id shipped policy ``name`` was trained on (its ``<name>.yaml``), None if unknown."""
    path = SHIPPED / f"{name}.yaml"
    data = yaml.safe_load(path.read_text()) if path.is_file() else None
    env = data.get("env") if isinstance(data, dict) else None
    return str(env["id"]) if isinstance(env, dict) and env.get("id") else None
