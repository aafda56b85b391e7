"""Gymnasium envs of fovgym, registered on ``import fovgym``.

- ``fovgym/FovNav-v*``: :class:`fovgym.envs.fovnav.FovNavEnv`, actions (v, omega), the
  pan-tilt head driven by the best-view tracker.
- ``fovgym/FovNavPanTilt-v*``: :class:`fovgym.envs.fovnav.FovNavPanTiltEnv`, actions
  (v, omega, pan rate, tilt rate), the agent drives the head.
- ``fovgym/FovNavRandom-v*``: :class:`fovgym.envs.fovnav.FovNavRandomEnv`, FovNav on a
  random layout (:mod:`fovgym.layouts`) each reset.

Versions (Gymnasium's convention: a change that alters results gets a new version):

- ``v0``: the paper's visibility model: a feature point is in view when it projects
  inside the image (through walls and from behind its plate).
- ``v1``: the camera model (:mod:`fovgym.geometry.detection`): a point must also be detectable,
  i.e. seen from the front of its plate within the detector's view angle and not hidden
  by an obstacle or another plate. The RNA channel, cost, reward and termination follow
  it; FovNavRandom-v1 draws 0-3 box obstacles and plates that stand inside the workspace.
- ``v2``: v1 plus what a policy needs to transfer: a range scan of the boxes, plates and
  workspace edge (``obs["scan"]``, :mod:`fovgym.geometry.ranging`) and the camera's
  apertures, mount height and tilt limits (``obs["camera"]``); FovNavRandom-v2 draws a
  camera per layout, 1-3 markers of 4, 5 or 9 points at the edge and inside, and 0-6
  obstacles (boxes of every height, walls with a gap, pillars) with a start and goal the
  RNA planner joins. The default of every command.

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
FOVNAV_V1_ID = "fovgym/FovNav-v1"
FOVNAV_PANTILT_V1_ID = "fovgym/FovNavPanTilt-v1"
FOVNAV_RANDOM_V1_ID = "fovgym/FovNavRandom-v1"
FOVNAV_V2_ID = "fovgym/FovNav-v2"
FOVNAV_PANTILT_V2_ID = "fovgym/FovNavPanTilt-v2"
FOVNAV_RANDOM_V2_ID = "fovgym/FovNavRandom-v2"
DEFAULT_ENV_ID = FOVNAV_V2_ID
"""The id every command uses by default (``fovgym demo``, ``fovgym eval``)."""
DEFAULT_RANDOM_ENV_ID = FOVNAV_RANDOM_V2_ID
"""The random-layout id the default recipe trains on."""
MAX_EPISODE_STEPS = 600
"""Time limit of every id: 600 steps = 60 s at the default 10 Hz control rate."""

ENV_IDS: dict[str, str] = {
    FOVNAV_ID: "fovgym.envs.fovnav:FovNavEnv",
    FOVNAV_PANTILT_ID: "fovgym.envs.fovnav:FovNavPanTiltEnv",
    FOVNAV_RANDOM_ID: "fovgym.envs.fovnav:FovNavRandomEnv",
    FOVNAV_V1_ID: "fovgym.envs.fovnav:FovNavV1Env",
    FOVNAV_PANTILT_V1_ID: "fovgym.envs.fovnav:FovNavPanTiltV1Env",
    FOVNAV_RANDOM_V1_ID: "fovgym.envs.fovnav:FovNavRandomV1Env",
    FOVNAV_V2_ID: "fovgym.envs.fovnav:FovNavV2Env",
    FOVNAV_PANTILT_V2_ID: "fovgym.envs.fovnav:FovNavPanTiltV2Env",
    FOVNAV_RANDOM_V2_ID: "fovgym.envs.fovnav:FovNavRandomV2Env",
}
"""Registered ids and their entry points."""
VECTOR_ENTRY_POINTS: dict[str, str] = {
    FOVNAV_ID: "fovgym.envs.vector:FovNavVectorEnv",
    FOVNAV_PANTILT_ID: "fovgym.envs.vector:FovNavPanTiltVectorEnv",
    FOVNAV_RANDOM_ID: "fovgym.envs.vector:FovNavRandomVectorEnv",
    FOVNAV_V1_ID: "fovgym.envs.vector:FovNavV1VectorEnv",
    FOVNAV_PANTILT_V1_ID: "fovgym.envs.vector:FovNavPanTiltV1VectorEnv",
    FOVNAV_RANDOM_V1_ID: "fovgym.envs.vector:FovNavRandomV1VectorEnv",
    FOVNAV_V2_ID: "fovgym.envs.vector:FovNavV2VectorEnv",
    FOVNAV_PANTILT_V2_ID: "fovgym.envs.vector:FovNavPanTiltV2VectorEnv",
    FOVNAV_RANDOM_V2_ID: "fovgym.envs.vector:FovNavRandomV2VectorEnv",
}
"""The native batched env of each id (``gym.make_vec(..., vectorization_mode="vector_entry_point")``)."""


def env_version(env_id: str) -> int:
    """The version number of a fovgym env id (``"fovgym/FovNav-v1"`` -> 1)."""
    return int(env_id.rsplit("-v", 1)[1])


def register_envs() -> None:
    """Register the fovgym env ids with Gymnasium (harmless when already registered)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, vector_entry_point=VECTOR_ENTRY_POINTS[env_id],
                               max_episode_steps=MAX_EPISODE_STEPS)


_LAZY = ("FovNavEnv", "FovNavPanTiltEnv", "FovNavRandomEnv", "FovNavV1Env", "FovNavPanTiltV1Env",
         "FovNavRandomV1Env", "FovNavV2Env", "FovNavPanTiltV2Env", "FovNavRandomV2Env")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from fovgym.envs import fovnav
        return getattr(fovnav, name)
    raise AttributeError(f"module 'fovgym.envs' has no attribute {name!r}")


__all__ = ["DEFAULT_ENV_ID", "DEFAULT_RANDOM_ENV_ID", "ENV_IDS", "VECTOR_ENTRY_POINTS", "FOVNAV_ID",
           "FOVNAV_PANTILT_ID", "FOVNAV_RANDOM_ID", "FOVNAV_V1_ID", "FOVNAV_PANTILT_V1_ID", "FOVNAV_RANDOM_V1_ID",
           "FOVNAV_V2_ID", "FOVNAV_PANTILT_V2_ID", "FOVNAV_RANDOM_V2_ID", "MAX_EPISODE_STEPS", "env_version",
           "register_envs", *_LAZY]
