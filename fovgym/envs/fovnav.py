"""FovNavEnv: drive a pan-tilt camera robot to a goal while keeping the markers in view.

Actions: ``(v, omega)`` in [-1, 1]^2 (float32), scaled to the world's speed limits
(``max_linear_speed`` m/s, ``max_yaw_rate`` rad/s). A tracker drives the pan-tilt head
towards the best view of the feature points (the paper's premise), within the joint
speed limits.

Observation (a Dict of float32 Boxes with finite bounds, values clipped into them):

- ``state`` (13,): goal in the robot frame (forward, left) m; distance to the goal m;
  heading error rad (goal bearing minus yaw, in [-pi, pi]); v m/s; omega rad/s; pan
  joint angle relative to the base rad in [-pi, pi]; tilt rad; the four pixel margins
  (left, right, top, bottom) divided by the image width/height and clipped to [-1, 1];
  the fraction of feature points inside the image.
- ``rna`` (cells * cells,): egocentric, heading-aligned RNA occupancy (1 inside),
  flattened row-major with row 0 the farthest ahead and column 0 the farthest left.
  It is flat because Stable-Baselines3 warns on 2-D Boxes and wants 3-D ones to be
  uint8 images of at least 36x36 px; reshape to (cells, cells) for a CNN.
- ``rna_sdf`` (3,): signed distance to the RNA boundary (m, negative inside, clipped to
  +-FAR) and the unit direction to its nearest point in the robot frame (forward, left).

The ``observation.rna`` config selects raster / sdf / both / none.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Callable, Mapping

import gymnasium as gym
import numpy as np
import pybullet
from gymnasium import spaces

from fovgym.camera import margins, project, visible_fraction
from fovgym.envs.config import SOURCE, FovNavConfig, RegionMethod, parse_config
from fovgym.tracking import PanTiltTracker, wrap
from fovgym.errors import ScenarioError
from fovgym.rna import RNARegion, analytic_rna, exact_rna, raster_offsets
from fovgym.rna.region import FAR
from fovgym.scenario import Scenario, load_scenario
from fovgym.schema import Section
from fovgym.sim.world import RobotState, World

STATE_FIELDS = ("goal_forward", "goal_left", "distance", "heading_error", "v", "omega",
                "pan", "tilt", "margin_left", "margin_right", "margin_top", "margin_bottom",
                "visible_fraction")
"""Names of the entries of ``obs["state"]``, in order."""
REWARD_TERMS = ("progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision")
"""Keys of ``info["rewards"]``; the reward is their sum."""
CAMERA_VIEW_PX = 160
"""Width of the camera view in ``render()``, px (height keeps the camera's aspect)."""
TRAIL_LENGTH = 1000
"""Poses kept for the trail drawn by ``render()``."""
_START_TRIES = 20

_REGIONS: dict[RegionMethod, Callable[[Scenario, float], RNARegion]] = {
    RegionMethod.EXACT: lambda sc, res: exact_rna(sc, resolution=res),
    RegionMethod.ANALYTIC: lambda sc, res: analytic_rna(sc),
}


class FovNavEnv(gym.Env):
    """Field-of-view-constrained navigation on one scenario (see the module doc).

    Args:
        scenario: a shipped scenario name, a YAML path, a dict of the schema or a Scenario.
        render_mode: None or ``"rgb_array"`` (camera view beside a top-down map).
        config: overrides of the default config (:mod:`fovgym.envs.config`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario: "str | Mapping | Scenario" = "paper_sim", render_mode: str | None = None,
                 config: Mapping[str, Any] | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        self._world: World | None = None
        self.render_mode = render_mode
        self.scenario = load_scenario(scenario)
        self.config = parse_config(config)
        self.metadata = {**type(self).metadata, "render_fps": self.config.world.control_hz}
        self._points = self.scenario.feature_points()
        self._camera = self.scenario.camera
        self._region = self._build_region()
        self._open_world()
        obs_cfg = self.config.observation
        self._offsets = raster_offsets(obs_cfg.raster_cells, obs_cfg.raster_cell_size)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = self._build_observation_space()
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_LENGTH)
        self._map_base: np.ndarray | None = None
        self._reset_episode_state(self._world.state())

    # ------------------------------------------------------------------ building
    def _build_region(self) -> RNARegion:
        cfg = self.config.rna
        region = _REGIONS[cfg.method](self.scenario, cfg.resolution)
        region.grid   # build the look-up grid now, not in the first step
        return region

    def _open_world(self) -> None:
        world_cfg = self.config.world_config()
        self._world = World(self.scenario, world_cfg)
        self._limits = (world_cfg.max_linear_speed, world_cfg.max_yaw_rate)
        self._dt = world_cfg.control_dt
        self._tracker = PanTiltTracker.for_scenario(self.scenario, world_cfg.max_pan_speed,
                                                    world_cfg.max_tilt_speed)
        self._lead = np.array([0.0, 0.0, self._camera.mount_height])

    def _build_observation_space(self) -> spaces.Dict:
        xmin, ymin, xmax, ymax = self.scenario.workspace
        reach = math.hypot(xmax - xmin, ymax - ymin) + 1.0
        v_max, w_max = self._limits
        lo_t, hi_t = self._camera.tilt_limits
        low = [-reach, -reach, 0.0, -math.pi, -2 * v_max, -2 * w_max, -math.pi, lo_t] + [-1.0] * 4 + [0.0]
        high = [reach, reach, reach, math.pi, 2 * v_max, 2 * w_max, math.pi, hi_t] + [1.0] * 4 + [1.0]
        parts = {"state": spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)}
        rna = self.config.observation.rna
        cells = self.config.observation.raster_cells
        if rna.raster:
            parts["rna"] = spaces.Box(0.0, 1.0, shape=(cells * cells,), dtype=np.float32)
        if rna.sdf:
            parts["rna_sdf"] = spaces.Box(np.array([-FAR, -1, -1], np.float32),
                                          np.array([FAR, 1, 1], np.float32), dtype=np.float32)
        return spaces.Dict(parts)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode at the scenario's start pose plus ``reset`` noise (from ``np_random``).

        ``options={"config": {...}}`` merges into the current config from this episode on;
        the observation settings are fixed at construction.
        """
        super().reset(seed=seed)
        if options is not None:
            self._apply_options(options)
        x, y, yaw = self._draw_start()
        self._lead[:2] = x, y
        pan, tilt = self._tracker.target(self._lead)
        world = self._world_or_fail()
        _forget_contacts(world)
        state = world.reset(x, y, yaw, pan, tilt)
        self._reset_episode_state(state)
        obs, view = self._observe(state)
        return obs, self._info(state, view, dict.fromkeys(REWARD_TERMS, 0.0), success=False)

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One control step (1/control_hz s): drive with ``action`` = (v, omega) in [-1, 1]
        (scaled to the speed limits), the head following the best-view tracker."""
        world = self._world_or_fail()
        a = np.asarray(action, dtype=np.float64).reshape(2)
        v, omega = _unit(float(a[0])) * self._limits[0], _unit(float(a[1])) * self._limits[1]
        before = world.state()
        # aim from the optical centre expected half-way through the step (lead)
        heading = before.yaw + 0.5 * omega * self._dt
        travel = 0.5 * (before.v + v) * self._dt
        self._lead[0] = before.x + travel * math.cos(heading)
        self._lead[1] = before.y + travel * math.sin(heading)
        pan_rate, tilt_rate = self._tracker.rates(self._lead, before.pan, before.tilt_joint, omega, self._dt)
        world.apply(v, omega, pan_rate, tilt_rate)
        world.step()
        state = world.state()
        self._trail.append((state.x, state.y))
        obs, view = self._observe(state)
        distance = view["distance"]
        success = distance <= self.scenario.goal_tolerance
        collision = world.in_collision()
        outside = not self._in_workspace(state.x, state.y)
        self._out_of_view_steps = self._out_of_view_steps + 1 if view["cost"] > 0 else 0
        k = self.config.termination.max_consecutive_out_of_view
        lost = k > 0 and self._out_of_view_steps >= k
        rewards = self._rewards(view, success, collision or outside)
        self._distance = distance
        terminated = bool(success or collision or outside or lost)
        info = self._info(state, view, rewards, success, collision=collision, out_of_workspace=outside,
                          lost_view=lost)
        return obs, float(sum(rewards.values())), terminated, False, info

    def render(self) -> np.ndarray | None:
        """``rgb_array``: the camera view (160 px wide) beside a top-down map of the same
        height (RNA red, feature points black, trail grey, goal green, robot blue)."""
        if self.render_mode is None:
            return None
        world = self._world_or_fail()
        view = world.render_camera(CAMERA_VIEW_PX)
        return np.concatenate([view, self._draw_map(view.shape[0])], axis=1)

    def close(self) -> None:
        """Disconnect the world; safe to call more than once."""
        world, self._world = self._world, None
        if world is not None:
            world.close()

    # ------------------------------------------------------------------ helpers
    @property
    def world(self) -> World:
        """The PyBullet world (raises once closed)."""
        return self._world_or_fail()

    @property
    def region(self) -> RNARegion:
        """The RNA region the env uses."""
        return self._region

    def _world_or_fail(self) -> World:
        if self._world is None:
            raise RuntimeError("FovNavEnv is closed; create a new env")
        return self._world

    def _apply_options(self, options: Mapping[str, Any]) -> None:
        sec = Section(options, "reset options")
        overrides = sec.raw("config", None)
        sec.done()
        if overrides is None:
            return
        new = parse_config(overrides, base=self.config)
        if new.observation != self.config.observation:
            raise ScenarioError(SOURCE, "observation", "fixed at construction (it sets the observation "
                                "space); pass it to gym.make(..., config=...) instead")
        old, self.config = self.config, new
        if new.rna != old.rna:
            self._region = self._build_region()
            self._map_base = None
        if new.world != old.world:
            self.close()
            self._open_world()
            self.metadata = {**self.metadata, "render_fps": new.world.control_hz}

    def _draw_start(self) -> tuple[float, float, float]:
        x0, y0, yaw0 = self.scenario.start
        cfg = self.config.reset
        for _ in range(_START_TRIES):
            dx, dy = self.np_random.uniform(-cfg.start_xy_noise, cfg.start_xy_noise, size=2)
            dyaw = self.np_random.uniform(-cfg.start_yaw_noise, cfg.start_yaw_noise)
            x, y = x0 + float(dx), y0 + float(dy)
            if self._in_workspace(x, y) and not any(o.contains((x, y)) for o in self.scenario.obstacles):
                return x, y, float(wrap(yaw0 + float(dyaw)))
        return x0, y0, yaw0

    def _in_workspace(self, x: float, y: float) -> bool:
        xmin, ymin, xmax, ymax = self.scenario.workspace
        return xmin <= x <= xmax and ymin <= y <= ymax

    def _reset_episode_state(self, state: RobotState) -> None:
        gx, gy = self.scenario.goal
        self._distance = math.hypot(gx - state.x, gy - state.y)
        self._out_of_view_steps = 0
        self._trail.clear()
        self._trail.append((state.x, state.y))

    def _observe(self, state: RobotState) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Observation dict and the per-step quantities behind it (distance, margins, ...)."""
        cam = self._camera
        uv = project(cam, self._points, state.centre, state.pan, state.tilt)
        m = margins(cam, uv)
        px = np.array([m.left, m.right, m.top, m.bottom], dtype=np.float64)
        visible = float(visible_fraction(cam, uv))
        gx, gy = self.scenario.goal
        dx, dy = gx - state.x, gy - state.y
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        distance = math.hypot(dx, dy)
        heading_error = wrap(math.atan2(dy, dx) - state.yaw) if distance > 1e-9 else 0.0
        size = np.array([cam.width, cam.width, cam.height, cam.height], dtype=np.float64)
        vec = np.concatenate([[c * dx + s * dy, -s * dx + c * dy, distance, heading_error, state.v,
                               state.omega, wrap(state.pan - state.yaw), state.tilt],
                              np.clip(px / size, -1.0, 1.0), [visible]])
        obs = {"state": self._fit("state", vec)}
        inside, sdf, direction = self._region.lookup(state.x, state.y)
        rna = self.config.observation.rna
        if rna.raster:
            obs["rna"] = self._region.raster(state.x, state.y, state.yaw, self._offsets).reshape(-1)
        if rna.sdf:
            d = (c * direction[0] + s * direction[1], -s * direction[0] + c * direction[1])
            obs["rna_sdf"] = self._fit("rna_sdf", np.array([sdf, d[0], d[1]]))
        view = {"margins": px, "visible_fraction": visible, "in_rna": bool(inside), "distance": distance,
                "cost": 0.0 if visible >= 1.0 and px.min() >= 0.0 else 1.0}
        return obs, view

    def _fit(self, key: str, values: np.ndarray) -> np.ndarray:
        """float32 values clipped into the bounds of ``observation_space[key]``, NaN -> 0."""
        box = self.observation_space[key]
        out = np.asarray(values, dtype=np.float32)
        if not np.isfinite(out).all():
            out = np.nan_to_num(out, nan=0.0, posinf=np.inf, neginf=-np.inf)
        np.maximum(out, box.low, out=out)
        return np.minimum(out, box.high, out=out)

    def _rewards(self, view: Mapping[str, Any], success: bool, crashed: bool) -> dict[str, float]:
        w = self.config.reward
        shortfall = (w.margin_threshold_px - float(view["margins"].min())) / w.margin_threshold_px
        return {
            "progress": w.progress * (self._distance - view["distance"]),
            "out_of_view": -w.out_of_view * (1.0 - view["visible_fraction"]),
            "low_margin": -w.low_margin * min(max(shortfall, 0.0), 1.0),
            "in_rna": -w.in_rna * float(view["in_rna"]),
            "time": -w.time,
            "success": w.success * float(success),
            "collision": -w.collision * float(crashed),
        }

    def _info(self, state: RobotState, view: Mapping[str, Any], rewards: dict[str, float],
              success: bool, collision: bool = False, out_of_workspace: bool = False,
              lost_view: bool = False) -> dict[str, Any]:
        """The info dict: pose (x m, y m, yaw rad), pan_tilt (world pan, tilt; rad), margins
        (left, right, top, bottom; px), visible_fraction, in_rna, cost, is_success, rewards,
        and why an episode ended (collision, out_of_workspace, lost_view)."""
        return {
            "pose": np.array([state.x, state.y, state.yaw]),
            "pan_tilt": np.array([state.pan, state.tilt]),
            "margins": view["margins"].copy(),
            "visible_fraction": view["visible_fraction"],
            "in_rna": view["in_rna"],
            "cost": view["cost"],
            "is_success": bool(success),
            "rewards": rewards,
            "collision": bool(collision),
            "out_of_workspace": bool(out_of_workspace),
            "lost_view": bool(lost_view),
        }

    # ------------------------------------------------------------------ drawing
    def _draw_map(self, height: int) -> np.ndarray:
        """Top-down map, (height, width, 3) uint8, north (+y) up."""
        xmin, ymin, xmax, ymax = self.scenario.workspace
        scale = height / (ymax - ymin)                       # px per m
        width = max(1, round((xmax - xmin) * scale))
        if self._map_base is None or self._map_base.shape[:2] != (height, width):
            self._map_base = self._draw_map_base(height, width, scale)
        img = self._map_base.copy()

        def to_px(x: float, y: float) -> tuple[float, float]:
            return (x - xmin) * scale, (ymax - y) * scale

        for x, y in self._trail:
            _disc(img, *to_px(x, y), 1.0, (140, 140, 140))
        _disc(img, *to_px(*self.scenario.goal), max(2.0, self.scenario.goal_tolerance * scale), (40, 170, 60))
        state = self._world_or_fail().state()
        cx, cy = to_px(state.x, state.y)
        _disc(img, cx, cy, 3.0, (40, 80, 220))
        for r in np.linspace(0.0, 8.0, 9):                   # heading tick
            _disc(img, cx + r * math.cos(state.yaw), cy - r * math.sin(state.yaw), 0.8, (40, 80, 220))
        return img

    def _draw_map_base(self, height: int, width: int, scale: float) -> np.ndarray:
        xmin, _, _, ymax = self.scenario.workspace
        cols, rows = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
        xy = np.stack([xmin + cols / scale, ymax - rows / scale], axis=-1)
        grid = self._region.grid
        r, c, valid = grid.cell_index(xy)
        img = np.full((height, width, 3), 245, dtype=np.uint8)
        img[grid.inside[r, c] & valid] = (240, 150, 150)
        for o in self.scenario.obstacles:
            c, s = math.cos(o.yaw), math.sin(o.yaw)
            d = xy - o.center
            fwd, left = c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]
            img[(np.abs(fwd) <= o.size[0] / 2) & (np.abs(left) <= o.size[1] / 2)] = (90, 110, 170)
        for x, y, _ in self._points:
            _disc(img, (x - xmin) * scale, (ymax - y) * scale, 1.5, (0, 0, 0))
        return img


def _unit(value: float) -> float:
    """``value`` clipped to [-1, 1]; NaN becomes 0."""
    return min(max(value, -1.0), 1.0) if value == value else 0.0


def _forget_contacts(world: World) -> None:
    """Drop the robot's cached contact manifolds so an episode does not depend on the last one.

    ``World.reset`` teleports the robot but Bullet keeps the wheel-ground contact points
    and their warm-start impulses, so the same seed and actions gave trajectories that
    differed by ~1e-2 after some histories (32 of 300 trials). Lifting the robot far
    above everything and running collision detection (no time step) removes them.
    Ideally World.reset would do this itself.
    """
    cid = world.client
    pybullet.resetBasePositionAndOrientation(world.robot_id, [0.0, 0.0, 1.0e3], [0.0, 0.0, 0.0, 1.0],
                                             physicsClientId=cid)
    pybullet.performCollisionDetection(physicsClientId=cid)


def _disc(img: np.ndarray, cx: float, cy: float, radius: float, colour: tuple[int, int, int]) -> None:
    """Fill a disc of ``radius`` px centred at column ``cx``, row ``cy`` (px) in place."""
    h, w = img.shape[:2]
    r0, r1 = max(int(cy - radius), 0), min(int(cy + radius) + 2, h)
    c0, c1 = max(int(cx - radius), 0), min(int(cx + radius) + 2, w)
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    mask = (rr + 0.5 - cy) ** 2 + (cc + 0.5 - cx) ** 2 <= radius ** 2
    img[r0:r1, c0:c1][mask] = colour
