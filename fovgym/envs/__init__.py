"""Gymnasium envs of fovgym, registered on ``import fovgym``.

``fovgym/FovNav-v0``: :class:`fovgym.envs.fovnav.FovNavEnv` (actions (v, omega), the
pan-tilt head driven by the best-view tracker). The env module (PyBullet) is imported
only when an env is made.
"""

from __future__ import annotations

from typing import Any

import gymnasium

FOVNAV_ID = "fovgym/FovNav-v0"
MAX_EPISODE_STEPS = 600
"""Time limit of FovNav-v0: 600 steps = 60 s at the default 10 Hz control rate."""


def register_envs() -> None:
    """Register the fovgym env ids with Gymnasium (harmless when already registered)."""
    if FOVNAV_ID not in gymnasium.registry:
        gymnasium.register(id=FOVNAV_ID, entry_point="fovgym.envs.fovnav:FovNavEnv",
                           max_episode_steps=MAX_EPISODE_STEPS)


def __getattr__(name: str) -> Any:
    if name == "FovNavEnv":
        from fovgym.envs.fovnav import FovNavEnv
        return FovNavEnv
    raise AttributeError(f"module 'fovgym.envs' has no attribute {name!r}")


__all__ = ["FOVNAV_ID", "MAX_EPISODE_STEPS", "FovNavEnv", "register_envs"]
