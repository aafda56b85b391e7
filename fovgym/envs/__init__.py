"""Gymnasium envs of fovgym, registered on ``import fovgym``.

- ``fovgym/FovNav-v0``: :class:`fovgym.envs.fovnav.FovNavEnv`, actions (v, omega), the
  pan-tilt head driven by the best-view tracker.
- ``fovgym/FovNavPanTilt-v0``: :class:`fovgym.envs.fovnav.FovNavPanTiltEnv`, actions
  (v, omega, pan rate, tilt rate), the agent drives the head.
- ``fovgym/FovNavRandom-v0``: :class:`fovgym.envs.fovnav.FovNavRandomEnv`, FovNav-v0 on a
  random layout (:mod:`fovgym.layouts`) each reset.

Each id also has a native batched env (:mod:`fovgym.envs.vector`, no PyBullet):
``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``.

The env module (PyBullet) is imported only when an env is made.
"""

from __future__ import annotations

from typing import Any

import gymnasium

FOVNAV_ID = "fovgym/FovNav-v0"
FOVNAV_PANTILT_ID = "fovgym/FovNavPanTilt-v0"
FOVNAV_RANDOM_ID = "fovgym/FovNavRandom-v0"
MAX_EPISODE_STEPS = 600
"""Time limit of every id: 600 steps = 60 s at the default 10 Hz control rate."""

ENV_IDS: dict[str, str] = {
    FOVNAV_ID: "fovgym.envs.fovnav:FovNavEnv",
    FOVNAV_PANTILT_ID: "fovgym.envs.fovnav:FovNavPanTiltEnv",
    FOVNAV_RANDOM_ID: "fovgym.envs.fovnav:FovNavRandomEnv",
}
"""Registered ids and their entry points."""
VECTOR_ENTRY_POINTS: dict[str, str] = {
    FOVNAV_ID: "fovgym.envs.vector:FovNavVectorEnv",
    FOVNAV_PANTILT_ID: "fovgym.envs.vector:FovNavPanTiltVectorEnv",
    FOVNAV_RANDOM_ID: "fovgym.envs.vector:FovNavRandomVectorEnv",
}
"""The native batched env of each id (``gym.make_vec(..., vectorization_mode="vector_entry_point")``)."""


def register_envs() -> None:
    """Register the fovgym env ids with Gymnasium (harmless when already registered)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, vector_entry_point=VECTOR_ENTRY_POINTS[env_id],
                               max_episode_steps=MAX_EPISODE_STEPS)


_LAZY = ("FovNavEnv", "FovNavPanTiltEnv", "FovNavRandomEnv")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from fovgym.envs import fovnav
        return getattr(fovnav, name)
    raise AttributeError(f"module 'fovgym.envs' has no attribute {name!r}")


__all__ = ["ENV_IDS", "VECTOR_ENTRY_POINTS", "FOVNAV_ID", "FOVNAV_PANTILT_ID", "FOVNAV_RANDOM_ID", "MAX_EPISODE_STEPS",
           "register_envs", *_LAZY]
