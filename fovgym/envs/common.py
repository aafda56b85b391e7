"""The one implementation of what the PyBullet env and the batched env compute alike.

Every function here takes a batch: arrays of N sub-envs (the batched env's N, or N = 1 for
the PyBullet env), so a change to the observation space, the state vector, the cost, the
rewards, termination, truncation or the info dict is made once and both envs follow (they
call this module's functions through the module, so a patched function reaches both).
:func:`build_parts` is the constructor checks and the parts both envs are made of. Pure
numpy (no PyBullet).

Frames and units as everywhere: world frame z up, yaw from +x towards +y; the robot frame
forward, left; m, rad, px.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np
from gymnasium import spaces

from fovgym.core.angles import wrap_angle
from fovgym.core.errors import ScenarioError
from fovgym.envs.config import EnvVariant, FovNavConfig, RewardConfig, parse_config
from fovgym.envs.head import HeadControl, head_control_for
from fovgym.envs.layout_source import RANDOM, FixedLayout, LayoutSource, RandomLayouts, load_fixed_scenario
from fovgym.geometry.rna.region import FAR

if TYPE_CHECKING:
    from fovgym.geometry.scenario import CameraConfig, Scenario
    from fovgym.sim.config import WorldConfig


# ---------------------------------------------------------------------------- spaces and terms
STATE_FIELDS = ("goal_forward", "goal_left", "distance", "heading_error", "v", "omega",
                "pan", "tilt", "margin_left", "margin_right", "margin_top", "margin_bottom",
                "visible_fraction")
"""Names of the entries of ``obs["state"]``, in order."""
REWARD_TERMS = ("progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision")
"""Keys of ``info["rewards"]``; the reward is their sum."""


def observation_space(config: FovNavConfig, workspace: tuple[float, float, float, float], camera: CameraConfig,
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
    if obs.scan is not None:
        parts["scan"] = spaces.Box(0.0, obs.scan.max_range, shape=(obs.scan.beams,), dtype=np.float32)
    if obs.camera:
        parts["camera"] = spaces.Box(np.array(CAMERA_LOW, np.float32), np.array(CAMERA_HIGH, np.float32),
                                     dtype=np.float32)
    return spaces.Dict(parts)


CAMERA_CHANNEL = ("h_fov", "v_fov", "mount_height", "tilt_lo", "tilt_hi")
"""The entries of ``obs["camera"]``: the apertures theta and phi (rad), the optical centre's
height (m) and the tilt limits (rad) of the layout's camera."""
CAMERA_LOW = (0.0, 0.0, 0.0, -math.pi / 2, -math.pi / 2)
CAMERA_HIGH = (math.pi, math.pi, 3.0, math.pi / 2, math.pi / 2)


def camera_channel(h_fov: np.ndarray, v_fov: np.ndarray, mount_height: np.ndarray, tilt_lo: np.ndarray,
                   tilt_hi: np.ndarray) -> np.ndarray:
    """``obs["camera"]``, (N, 5) float32 (:data:`CAMERA_CHANNEL`), clipped into its bounds."""
    values = np.stack([h_fov, v_fov, mount_height, tilt_lo, tilt_hi], axis=1).astype(np.float32)
    return np.clip(values, np.array(CAMERA_LOW, np.float32), np.array(CAMERA_HIGH, np.float32), out=values)


def reward_terms(w: RewardConfig, progress_m: Any, visible_fraction: Any, min_margin_px: Any, in_rna: Any,
                 success: Any, crashed: Any) -> dict[str, Any]:
    """The reward terms of one step (the Rewards section of :class:`fovgym.envs.fovnav.FovNavEnv`):
    floats or (N,) arrays alike.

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


# ---------------------------------------------------------------------------- construction
@dataclass(frozen=True)
class EnvParts:
    """What an env of one id is made of, from its arguments (both envs build it alike).

    Attributes:
        variant: the id's variant, with ``random_layout`` set when ``scenario="random"``.
        config: the checked config.
        layouts: where the layouts come from (one scenario or random ones).
        head: who drives the head (the class; each env makes its instances).
        world: the world settings of the config.
        limits: (v m/s, omega rad/s, pan rad/s, tilt rad/s) of an action of +-1.
        observation_space: one env's observation space.
        action_space: one env's action space.
    """

    variant: EnvVariant
    config: FovNavConfig
    layouts: LayoutSource
    head: type[HeadControl]
    world: WorldConfig
    limits: tuple[float, float, float, float]
    observation_space: spaces.Dict
    action_space: spaces.Box


def build_parts(variant: EnvVariant, head: type[HeadControl], scenario: "str | Mapping | Scenario",
                config: Mapping[str, Any] | None) -> EnvParts:
    """The constructor checks and parts of an env of ``variant`` (head part ``head``) made
    with ``scenario`` and ``config``.

    Raises:
        ScenarioError: a scenario given to a random-layout id, or a bad config (naming the key).
    """
    env_id = variant.env_id
    wants_random = isinstance(scenario, str) and scenario == RANDOM
    if variant.random_layout and not wants_random:
        raise ScenarioError(f"{env_id} config", "scenario",
                            f"{env_id} draws a random layout each reset: leave scenario out (or pass "
                            "'random') and set the generator with config={'layout': {...}}")
    variant = replace(variant, random_layout=variant.random_layout or wants_random)
    cfg = parse_config(config, variant=variant)
    layouts: LayoutSource = RandomLayouts(cfg) if variant.random_layout else FixedLayout(
        load_fixed_scenario(scenario, cfg.visibility.model))
    head_kind = head_control_for(head, cfg.action.head.value if cfg.action is not None else None)
    world = cfg.world_config()
    limits = (world.max_linear_speed, world.max_yaw_rate, world.max_pan_rate, world.max_tilt_rate)
    return EnvParts(variant=variant, config=cfg, layouts=layouts, head=head_kind, world=world, limits=limits,
                    observation_space=observation_space(cfg, layouts.workspace, layouts.camera, *limits[:2]),
                    action_space=spaces.Box(-1.0, 1.0, shape=(head_kind.action_dim,), dtype=np.float32))


# ---------------------------------------------------------------------------- observation
def state_vector(goal: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, v: np.ndarray,
                 omega: np.ndarray, pan: np.ndarray, tilt: np.ndarray, margins: np.ndarray,
                 visible_fraction: np.ndarray, camera: "CameraConfig",
                 space: spaces.Box) -> tuple[np.ndarray, np.ndarray]:
    """``obs["state"]`` of N robots, (N, 13) float32 clipped into ``space`` (NaN read as 0),
    and the distance to the goal, (N,) m.

    Args:
        goal: (N, 2) goal, world m. x, y, yaw: (N,) pose, world m and rad. v, omega: (N,)
            base speed m/s and yaw rate rad/s. pan: (N,) world pan of the optical axis, rad.
        tilt: (N,) tilt, rad. margins: (N, 4) left, right, top, bottom, px.
        visible_fraction: (N,) share of the layout's points in view.
    """
    gx, gy = goal[:, 0] - x, goal[:, 1] - y
    c, s = np.cos(yaw), np.sin(yaw)
    distance = np.hypot(gx, gy)
    heading_error = np.where(distance > 1e-9, wrap_angle(np.arctan2(gy, gx) - yaw), 0.0)
    state = np.stack([c * gx + s * gy, -s * gx + c * gy, distance, heading_error, v, omega,
                      wrap_angle(pan - yaw), tilt, margins[:, 0] / camera.width,
                      margins[:, 1] / camera.width, margins[:, 2] / camera.height, margins[:, 3] / camera.height,
                      visible_fraction], axis=1).astype(np.float32)
    np.nan_to_num(state, copy=False, nan=0.0)
    np.clip(state, space.low, space.high, out=state)
    return state, distance


def rna_sdf_channel(sdf: np.ndarray, dx: np.ndarray, dy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """``obs["rna_sdf"]``, (N, 3) float32: the signed distance to RNA (m, clipped to +-FAR)
    and the robot-frame unit direction (forward, left) to its nearest boundary point, from
    the world direction (dx, dy)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.clip(sdf, -FAR, FAR), c * dx + s * dy, -s * dx + c * dy], axis=1).astype(np.float32)


def view_summary(margins: np.ndarray, in_view: np.ndarray, point_count: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(visible_fraction (N,), cost (N,)) from the margins (N, 4) px, which points are in view
    (N, P) bool (padding False) and each layout's own point count (N,): the cost is 1.0 on a
    step with a point not in view or a negative margin, else 0.0."""
    visible = in_view.sum(axis=1) / point_count
    cost = np.where((visible >= 1.0) & (margins.min(axis=1) >= 0.0), 0.0, 1.0)
    return visible, cost


# ---------------------------------------------------------------------------- step outcome
@dataclass(frozen=True)
class Outcome:
    """How a step of N sub-envs ended, each (N,) bool."""

    success: np.ndarray
    collision: np.ndarray
    outside: np.ndarray
    lost: np.ndarray

    @property
    def terminated(self) -> np.ndarray:
        return self.success | self.collision | self.outside | self.lost

    def only(self, keep: np.ndarray) -> "Outcome":
        """This outcome where ``keep`` (N,) is True, no ending elsewhere."""
        return Outcome(self.success & keep, self.collision & keep, self.outside & keep, self.lost & keep)

    @classmethod
    def none(cls, n: int) -> "Outcome":
        """No sub-env ended (the outcome reported on reset)."""
        z = np.zeros(n, dtype=bool)
        return cls(z, z, z, z)


def in_workspace(x: np.ndarray, y: np.ndarray, workspace: np.ndarray) -> np.ndarray:
    """(N,) bool: the reference points (x, y) m lie in the workspace (xmin, ymin, xmax, ymax)."""
    return (x >= workspace[0]) & (x <= workspace[2]) & (y >= workspace[1]) & (y <= workspace[3])


def out_of_view_count(count: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Steps in a row with a point out of view, after a step with ``cost`` (N,)."""
    return np.where(cost > 0, count + 1, 0)


def step_outcome(distance: np.ndarray, tolerance: np.ndarray, collision: np.ndarray, outside: np.ndarray,
                 out_of_view_steps: np.ndarray, max_consecutive_out_of_view: int) -> Outcome:
    """Termination: success (the goal within ``tolerance`` m), a collision, leaving the
    workspace, or ``max_consecutive_out_of_view`` > 0 steps in a row out of view."""
    k = max_consecutive_out_of_view
    lost = out_of_view_steps >= k if k > 0 else np.zeros(distance.shape, bool)
    return Outcome(success=distance <= tolerance, collision=collision, outside=outside, lost=lost)


def truncation(ended: np.ndarray, elapsed: np.ndarray, max_episode_steps: int | None) -> np.ndarray:
    """(N,) bool: the time limit (``elapsed`` steps of ``max_episode_steps``, None for none)
    ended an episode that did not end otherwise (``ended``)."""
    if max_episode_steps is None:
        return np.zeros(elapsed.shape, dtype=bool)
    return ~ended & (elapsed >= max_episode_steps)


def step_rewards(weights: RewardConfig, progress_m: np.ndarray, visible_fraction: np.ndarray,
                 margins: np.ndarray, in_rna: np.ndarray, outcome: Outcome) -> dict[str, np.ndarray]:
    """The reward terms of a step (:func:`reward_terms`), (N,) each;
    collisions and leaving the workspace both pay the collision term."""
    return reward_terms(weights, progress_m, visible_fraction, margins.min(axis=1), in_rna, outcome.success,
                        outcome.collision | outcome.outside)


def zero_rewards(terms: tuple[str, ...], n: int) -> dict[str, np.ndarray]:
    """Every reward term 0 (the rewards reported on reset)."""
    return {k: np.zeros(n) for k in terms}


# ---------------------------------------------------------------------------- info
def info_dict(pose: np.ndarray, pan_tilt: np.ndarray, margins: np.ndarray, visible: np.ndarray,
              visible_fraction: np.ndarray, in_rna: np.ndarray, cost: np.ndarray, rewards: Mapping[str, np.ndarray],
              outcome: Outcome, goal: np.ndarray, centre: np.ndarray) -> dict[str, Any]:
    """The info dict of N sub-envs (the env docstring's Info section), each entry (N, ...).

    Args:
        pose: (N, 3) x m, y m, yaw rad. pan_tilt: (N, 2) world pan, tilt, rad.
        margins: (N, 4) px. visible: (N, P) bool. visible_fraction, in_rna, cost: (N,).
        rewards: the terms, (N,) each. goal: (N, 2) m. centre: (N, 3) optical centre, m.
    """
    return {
        "pose": pose,
        "pan_tilt": pan_tilt,
        "margins": margins,
        "visible": visible,
        "visible_fraction": visible_fraction,
        "in_rna": in_rna,
        "cost": cost,
        "is_success": np.asarray(outcome.success, dtype=bool),
        "rewards": {k: np.asarray(v, dtype=np.float64) for k, v in rewards.items()},
        "collision": np.asarray(outcome.collision, dtype=bool),
        "out_of_workspace": np.asarray(outcome.outside, dtype=bool),
        "lost_view": np.asarray(outcome.lost, dtype=bool),
        "goal": goal,
        "camera_centre": centre,
    }


def single_info(batch: Mapping[str, Any]) -> dict[str, Any]:
    """Sub-env 0 of an :func:`info_dict`, as the PyBullet env reports it: per-env vectors as
    arrays, per-env numbers and flags as Python floats and bools, the rewards as floats."""
    out: dict[str, Any] = {}
    for key, value in batch.items():
        if key == "rewards":
            out[key] = {k: float(v[0]) for k, v in value.items()}
        elif value.ndim > 1:
            out[key] = value[0]
        else:
            out[key] = value[0].item()
    return out
