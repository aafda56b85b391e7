"""What the PyBullet env and the batched env share: the observation space, the state
vector's fields and the reward terms (pure numpy; no PyBullet here).

Robot frame: forward, left. World frame as everywhere: z up, yaw from +x towards +y; m, rad, px.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from fovgym.envs.config import FovNavConfig, RewardConfig
from fovgym.geometry.rna.region import FAR
from fovgym.geometry.scenario import CameraSpec

STATE_FIELDS = ("goal_forward", "goal_left", "distance", "heading_error", "v", "omega",
                "pan", "tilt", "margin_left", "margin_right", "margin_top", "margin_bottom",
                "visible_fraction")
"""Names of the entries of ``obs["state"]``, in order."""
REWARD_TERMS = ("progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision")
"""Keys of ``info["rewards"]``; the reward is their sum."""


def observation_space(config: FovNavConfig, workspace: tuple[float, float, float, float], camera: CameraSpec,
                      max_linear_speed: float, max_yaw_rate: float) -> spaces.Dict:
    """The Dict observation space of one env (finite bounds from the workspace and camera,
    so the same for every random layout over that workspace)."""
    xmin, ymin, xmax, ymax = workspace
    reach = math.hypot(xmax - xmin, ymax - ymin) + 1.0
    v_max, w_max = max_linear_speed, max_yaw_rate
    lo_t, hi_t = camera.tilt_limits
    low = [-reach, -reach, 0.0, -math.pi, -2 * v_max, -2 * w_max, -math.pi, lo_t] + [-1.0] * 4 + [0.0]
    high = [reach, reach, reach, math.pi, 2 * v_max, 2 * w_max, math.pi, hi_t] + [1.0] * 4 + [1.0]
    parts: dict[str, spaces.Space] = {
        "state": spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)}
    obs = config.observation
    if obs.rna.raster:
        parts["rna"] = spaces.Box(0.0, 1.0, shape=(obs.raster_cells ** 2,), dtype=np.float32)
    if obs.rna.sdf:
        parts["rna_sdf"] = spaces.Box(np.array([-FAR, -1, -1], np.float32),
                                      np.array([FAR, 1, 1], np.float32), dtype=np.float32)
    if obs.image:
        parts["image"] = spaces.Box(0, 255, shape=(obs.image_height, obs.image_width, 3), dtype=np.uint8)
    return spaces.Dict(parts)


def reward_terms(w: RewardConfig, progress_m: Any, visible_fraction: Any, min_margin_px: Any, in_rna: Any,
                 success: Any, crashed: Any) -> dict[str, Any]:
    """The reward terms (the env docstring's Rewards section, :class:`fovgym.envs.fovnav.FovNavEnv`) for one step: floats or (N,) arrays alike.

    Args:
        w: the weights.
        progress_m: metres gained towards the goal in this step.
        visible_fraction: share of the feature points inside the image, [0, 1].
        min_margin_px: the smallest of the four pixel margins.
        in_rna, success, crashed: booleans (or bool arrays).
    """
    shortfall = (w.margin_threshold_px - min_margin_px) / w.margin_threshold_px
    return {
        "progress": w.progress * progress_m,
        "out_of_view": -w.out_of_view * (1.0 - visible_fraction),
        "low_margin": -w.low_margin * np.clip(shortfall, 0.0, 1.0),
        "in_rna": -w.in_rna * np.asarray(in_rna, dtype=np.float64),
        "time": -w.time + 0.0 * progress_m,
        "success": w.success * np.asarray(success, dtype=np.float64),
        "collision": -w.collision * np.asarray(crashed, dtype=np.float64),
    }
