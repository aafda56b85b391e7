"""FovNavEnv: drive a pan-tilt camera robot to a goal while keeping the markers in view.

Three registered ids share this module:

- ``fovgym/FovNav-v0`` (:class:`FovNavEnv`): actions ``(v, omega)`` in [-1, 1]^2
  (float32), scaled to the world's speed limits (``max_linear_speed`` m/s,
  ``max_yaw_rate`` rad/s). A tracker drives the pan-tilt head towards the best view of
  the feature points (the paper's premise), within the joint speed limits.
- ``fovgym/FovNavPanTilt-v0`` (:class:`FovNavPanTiltEnv`): actions ``(v, omega, pan
  rate, tilt rate)`` in [-1, 1]^4; the agent drives the head, action[2] and action[3]
  scaled to ``action.max_pan_rate`` / ``action.max_tilt_rate`` rad/s (pan joint rate
  relative to the base, tilt joint rate).
- ``fovgym/FovNavRandom-v0`` (:class:`FovNavRandomEnv`): FovNav-v0 on a random layout
  each reset (:mod:`fovgym.layouts`); ``scenario="random"`` does the same for the other
  ids. The generator settings are the config's ``layout`` section.

Observation (a Dict of Boxes with finite bounds, values clipped into them; the bounds
come from the workspace and camera, so they are fixed across random layouts):

- ``state`` (13,) float32: goal in the robot frame (forward, left) m; distance to the
  goal m; heading error rad (goal bearing minus yaw, in [-pi, pi]); v m/s; omega rad/s;
  pan joint angle relative to the base rad in [-pi, pi]; tilt rad; the four pixel
  margins (left, right, top, bottom) divided by the image width/height and clipped to
  [-1, 1]; the fraction of feature points inside the image.
- ``rna`` (cells * cells,) float32: egocentric, heading-aligned RNA occupancy (1 inside),
  flattened row-major with row 0 the farthest ahead and column 0 the farthest left
  (see :mod:`fovgym.envs.raster` for its accuracy). It is flat because Stable-Baselines3
  warns on 2-D Boxes and wants 3-D ones to be uint8 images; reshape to (cells, cells).
- ``rna_sdf`` (3,) float32: signed distance to the RNA boundary (m, negative inside,
  clipped to +-FAR) and the unit direction to its nearest point in the robot frame.
- ``image`` (H, W, 3) uint8, only with ``observation.image: true``: the camera image
  (ER_TINY_RENDERER, the scenario's apertures at W x H px, row 0 at the top).

The ``observation.rna`` config selects raster / sdf / both / none.
"""

from __future__ import annotations

import math
import os
import sys
from collections import deque
from dataclasses import dataclass
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
import pybullet
from gymnasium import spaces

from fovgym.envs import FOVNAV_ID, FOVNAV_PANTILT_ID, FOVNAV_RANDOM_ID
from fovgym.envs.config import EnvVariant, FovNavConfig, RegionMethod, parse_config
from fovgym.envs.drawing import MapPainter
from fovgym.envs.raster import EgoRaster
from fovgym.envs.view import ViewProbe
from fovgym.errors import ScenarioError
from fovgym.layouts import random_scenario
from fovgym.rna import RNARegion, analytic_rna, exact_rna, raster_offsets
from fovgym.rna.region import FAR
from fovgym.scenario import CameraSpec, Scenario, load_scenario
from fovgym.schema import Section
from fovgym.sim.world import RobotState, World
from fovgym.tracking import BestViewField, PanTiltTracker, wrap
from fovgym.visibility import best_view


STATE_FIELDS = ("goal_forward", "goal_left", "distance", "heading_error", "v", "omega",
                "pan", "tilt", "margin_left", "margin_right", "margin_top", "margin_bottom",
                "visible_fraction")
"""Names of the entries of ``obs["state"]``, in order."""
REWARD_TERMS = ("progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision")
"""Keys of ``info["rewards"]``; the reward is their sum."""
CAMERA_VIEW_PX = 240
"""Width of the camera view in ``render()``, px (height keeps the camera's aspect)."""
TRAIL_LENGTH = 1000
"""Poses kept for the trail drawn by ``render()``."""
RANDOM_FIELD_RESOLUTION = 0.2
"""Grid step of the tracker's best-view field on random layouts, m (0.1 m on fixed
scenarios): a 6 m x 6 m layout costs ~0.3 s instead of ~1.2 s."""
_START_TRIES = 20


@dataclass(frozen=True)
class RegionFn:
    """Scenario -> RNARegion by config; hashable by value, so the layout pool caches by it."""

    method: RegionMethod
    resolution: float
    use_cache: bool = True

    def __call__(self, scenario: Scenario) -> RNARegion:
        if self.method is not RegionMethod.EXACT:
            return analytic_rna(scenario, conservative=self.method is RegionMethod.CONSERVATIVE)
        return exact_rna(scenario, resolution=self.resolution, use_cache=self.use_cache)


def display_available() -> bool:
    """Whether a PyBullet GUI window can open (on Linux: DISPLAY or WAYLAND_DISPLAY is set)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class FovNavEnv(gym.Env):
    """Field-of-view-constrained navigation (see the module doc).

    Args:
        scenario: a shipped scenario name, a YAML path, a dict of the schema, a Scenario,
            or ``"random"`` for a random layout each reset.
        render_mode: None, ``"rgb_array"`` (camera view beside a top-down map) or
            ``"human"`` (the PyBullet GUI; needs a display).
        config: overrides of this id's default config (:mod:`fovgym.envs.config`).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}
    """Declared modes; an instance lists ``"human"`` only when a display exists."""
    variant = EnvVariant(FOVNAV_ID)
    """Which sections of the config this env id uses (subclasses change it)."""

    def __init__(self, scenario: "str | Mapping | Scenario" = "paper_sim", render_mode: str | None = None,
                 config: Mapping[str, Any] | None = None) -> None:
        self._world: World | None = None
        self._closed = False
        env_id = type(self).variant.env_id
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        if render_mode == "human" and not display_available():
            raise RuntimeError("render_mode='human' opens the PyBullet GUI and needs a display (DISPLAY is "
                               "not set); use render_mode='rgb_array' when headless")
        self.render_mode = render_mode
        random_layout = type(self).variant.random_layout or (isinstance(scenario, str) and scenario == "random")
        if type(self).variant.random_layout and not (isinstance(scenario, str) and scenario == "random"):
            raise ScenarioError(f"{env_id} config", "scenario",
                                f"{env_id} draws a random layout each reset: leave scenario out (or pass "
                                "'random') and set the generator with config={'layout': {...}}")
        self._variant = EnvVariant(env_id, type(self).variant.head_actions, random_layout)
        self.config: FovNavConfig = parse_config(config, variant=self._variant)
        # "human" is declared on the instance only where a display exists, so checkers that
        # try every declared mode (gymnasium's check_env) work headless
        modes = [m for m in type(self).metadata["render_modes"] if m != "human" or display_available()]
        self.metadata = {**type(self).metadata, "render_modes": modes, "render_fps": self.config.world.control_hz}
        self.scenario: Scenario | None = None if random_layout else load_scenario(scenario)
        self._region: RNARegion | None = None
        self._tracker: PanTiltTracker | None = None
        self._layout_key: str | None = None
        cfg = self.config
        self._workspace = cfg.layout.workspace if random_layout else self.scenario.workspace
        self._camera: CameraSpec = cfg.layout.camera if random_layout else self.scenario.camera
        world_cfg = cfg.world_config()
        self._limits = (world_cfg.max_linear_speed, world_cfg.max_yaw_rate,
                        world_cfg.max_pan_speed, world_cfg.max_tilt_speed)
        self._dt = world_cfg.control_dt
        self._offsets = raster_offsets(cfg.observation.raster_cells, cfg.observation.raster_cell_size)
        n_actions = 4 if self._variant.head_actions else 2
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_actions,), dtype=np.float32)
        self.observation_space = self._build_observation_space()
        self._state_low = self.observation_space["state"].low
        self._state_high = self.observation_space["state"].high
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_LENGTH)
        self._painter: MapPainter | None = None
        self._lead = np.array([0.0, 0.0, self._camera.mount_height])
        self._distance = 0.0
        self._out_of_view_steps = 0
        if not random_layout:
            self._use_layout(self.scenario, self._build_region(self.scenario))

    # ------------------------------------------------------------------ building
    @property
    def random_layout(self) -> bool:
        """True when each reset draws a new layout."""
        return self._variant.random_layout

    def _region_fn(self) -> RegionFn:
        cfg = self.config
        pooled = cfg.layout is None or cfg.layout.pool_size is not None
        return RegionFn(cfg.rna.method, cfg.rna.resolution, use_cache=pooled)

    def _build_region(self, scenario: Scenario) -> RNARegion:
        return self._region_fn()(scenario)

    def _use_layout(self, scenario: Scenario, region: RNARegion) -> None:
        """Make ``scenario`` (and its region) current: rebuild the world and the tracker
        when its markers differ from the current layout's."""
        self.scenario = scenario
        if region is not self._region:
            self._region = region
            region.grid   # build the look-up grid now, not in the first step
            self._raster = EgoRaster(region, self._offsets)
            self._raster_size = self._offsets.shape[0] * self._offsets.shape[1]
            self._painter = None
        key = scenario.content_hash()
        if key == self._layout_key and self._world is not None:
            return
        self._close_world()
        world_cfg = self.config.world_config()
        connection = "gui" if self.render_mode == "human" else "direct"
        self._world = World(scenario, world_cfg, connection=connection)
        self._layout_key = key
        self._probe = ViewProbe(scenario.camera, scenario.feature_points())
        self._painter = None
        self._start_field = None
        if self._variant.head_actions:
            self._tracker = None
            if not self.random_layout:      # cached per scenario; fresh layouts use best_view once
                self._start_field = BestViewField.for_scenario(scenario)
        elif self.random_layout:
            pooled = self.config.layout.pool_size is not None
            field = (BestViewField.for_scenario(scenario, RANDOM_FIELD_RESOLUTION) if pooled
                     else BestViewField.compute(scenario, RANDOM_FIELD_RESOLUTION))
            self._tracker = PanTiltTracker(scenario.camera, scenario.feature_points(), world_cfg.max_pan_speed,
                                           world_cfg.max_tilt_speed, refresh_distance=0.0,
                                           view=lambda c: field.target(c[0], c[1]))
        else:
            self._tracker = PanTiltTracker.for_scenario(scenario, world_cfg.max_pan_speed,
                                                        world_cfg.max_tilt_speed)

    def _build_observation_space(self) -> spaces.Dict:
        xmin, ymin, xmax, ymax = self._workspace
        reach = math.hypot(xmax - xmin, ymax - ymin) + 1.0
        v_max, w_max = self._limits[:2]
        lo_t, hi_t = self._camera.tilt_limits
        low = [-reach, -reach, 0.0, -math.pi, -2 * v_max, -2 * w_max, -math.pi, lo_t] + [-1.0] * 4 + [0.0]
        high = [reach, reach, reach, math.pi, 2 * v_max, 2 * w_max, math.pi, hi_t] + [1.0] * 4 + [1.0]
        parts: dict[str, spaces.Space] = {
            "state": spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)}
        obs = self.config.observation
        if obs.rna.raster:
            parts["rna"] = spaces.Box(0.0, 1.0, shape=(obs.raster_cells ** 2,), dtype=np.float32)
        if obs.rna.sdf:
            parts["rna_sdf"] = spaces.Box(np.array([-FAR, -1, -1], np.float32),
                                          np.array([FAR, 1, 1], np.float32), dtype=np.float32)
        if obs.image:
            parts["image"] = spaces.Box(0, 255, shape=(obs.image_height, obs.image_width, 3), dtype=np.uint8)
        return spaces.Dict(parts)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode (randomness from ``np_random`` only): on random layouts draw a
        layout first, then the start pose is the scenario's plus ``reset`` noise.

        ``options={"config": {...}}`` merges into the current config from this episode on;
        the observation settings and the layout's workspace and camera are fixed at
        construction (they set the spaces).
        """
        if self._closed:
            raise RuntimeError("FovNavEnv is closed; create a new env")
        super().reset(seed=seed)
        if options is not None:
            self._apply_options(options)
        if self.random_layout:
            scenario, region = random_scenario(self.np_random, self.config.layout, self._region_fn())
            self._use_layout(scenario, region)
        x, y, yaw = self._draw_start()
        pan, tilt = self._start_view(x, y)
        world = self._world_or_fail()
        _forget_contacts(world)
        state = world.reset(x, y, yaw, pan, tilt)
        self._reset_episode_state(state)
        obs, view = self._observe(state)
        return obs, self._info(state, view, dict.fromkeys(REWARD_TERMS, 0.0), success=False)

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One control step (1/control_hz s) with ``action`` in [-1, 1] (values outside are
        clipped; NaN or inf raise ValueError): (v, omega) scaled to the speed limits, plus (pan rate, tilt rate) when the agent
        drives the head; otherwise the head follows the best-view tracker."""
        world = self._world_or_fail()
        n = self.action_space.shape[0]
        a = np.asarray(action, dtype=np.float64).reshape(-1).tolist()
        if len(a) != n:
            raise ValueError(f"action: expected {n} numbers in [-1, 1], got shape {np.shape(action)}")
        if not all(math.isfinite(x) for x in a):
            raise ValueError(f"action: expected finite numbers in [-1, 1], got {a}")
        lim = self._limits
        v, omega = _unit(a[0]) * lim[0], _unit(a[1]) * lim[1]
        before = world.state()
        if self._tracker is None:
            pan_rate, tilt_rate = _unit(a[2]) * lim[2], _unit(a[3]) * lim[3]
        else:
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
        """``rgb_array``: the camera view (240 px wide) beside a top-down map of the same
        height (see :class:`fovgym.envs.drawing.MapPainter`). ``human``: the PyBullet GUI
        shows the world live; returns None."""
        if self.render_mode != "rgb_array":
            return None
        world = self._world_or_fail()
        view = world.render_camera(CAMERA_VIEW_PX)
        if self._painter is None or self._painter.height != view.shape[0]:
            self._painter = MapPainter(self.scenario, self._region, view.shape[0])
        state = world.state()
        return np.concatenate([view, self._painter.draw(state, self._trail, self.scenario.goal)], axis=1)

    def close(self) -> None:
        """Disconnect the world; safe to call more than once."""
        self._closed = True
        self._close_world()

    def _close_world(self) -> None:
        world, self._world = self._world, None
        self._layout_key = None
        if world is not None:
            world.close()

    # ------------------------------------------------------------------ helpers
    @property
    def world(self) -> World:
        """The PyBullet world (raises once closed, or before the first reset on random layouts)."""
        return self._world_or_fail()

    @property
    def region(self) -> RNARegion:
        """The RNA region of the current layout."""
        if self._region is None:
            raise RuntimeError("no layout yet: call reset() first (random layouts are drawn on reset)")
        return self._region

    @property
    def tracker(self) -> PanTiltTracker | None:
        """The head tracker, None when the agent drives the head."""
        return self._tracker

    def _world_or_fail(self) -> World:
        if self._world is None:
            if self._closed:
                raise RuntimeError("FovNavEnv is closed; create a new env")
            raise RuntimeError("call reset() before step() or render() (random layouts are drawn on reset)")
        return self._world

    def _apply_options(self, options: Mapping[str, Any]) -> None:
        sec = Section(options, "reset options")
        overrides = sec.raw("config", None)
        sec.done()
        if overrides is None:
            return
        new = parse_config(overrides, base=self.config, variant=self._variant)
        source = self._variant.source
        if new.observation != self.config.observation:
            raise ScenarioError(source, "observation", "fixed at construction (it sets the observation "
                                "space); pass it to gym.make(..., config=...) instead")
        if new.layout is not None and (new.layout.workspace != self.config.layout.workspace
                                       or new.layout.camera != self.config.layout.camera):
            raise ScenarioError(source, "layout", "workspace and camera are fixed at construction (they set "
                                "the observation space); pass them to gym.make(..., config=...) instead")
        if new.action != self.config.action:
            raise ScenarioError(source, "action", "fixed at construction (it sets the head speed limits); "
                                "pass it to gym.make(..., config=...) instead")
        old, self.config = self.config, new
        if new.world != old.world:
            self.metadata = {**self.metadata, "render_fps": new.world.control_hz}
            world_cfg = new.world_config()
            self._dt = world_cfg.control_dt
        if new.rna != old.rna or new.world != old.world:
            self._close_world()
            if not self.random_layout:
                self._use_layout(self.scenario, self._build_region(self.scenario))

    def _start_view(self, x: float, y: float) -> tuple[float, float]:
        """Head pose (world pan, tilt), rad, at the start: the best view from (x, y) (the
        tracker's field; with agent-driven heads the scenario's cached best-view field, or
        one best_view call on a fresh random layout)."""
        self._lead[0], self._lead[1] = x, y
        if self._tracker is not None:
            self._tracker.reset()
            return self._tracker.target(self._lead)
        if self._start_field is not None:
            pan, tilt = self._start_field.target(x, y)
        else:
            bv = best_view(self.scenario.camera, self.scenario.feature_points(), self._lead[None])
            pan, tilt = float(bv.pan[0]), float(bv.tilt[0])
        lo, hi = self.scenario.camera.tilt_limits
        return wrap(pan), min(max(tilt, lo), hi)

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
        xmin, ymin, xmax, ymax = self._workspace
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
        px, visible = self._probe(state.centre, state.pan, state.tilt)
        gx, gy = self.scenario.goal
        dx, dy = gx - state.x, gy - state.y
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        distance = math.hypot(dx, dy)
        heading_error = wrap(math.atan2(dy, dx) - state.yaw) if distance > 1e-9 else 0.0
        w, h = cam.width, cam.height
        left, right, top, bottom = px.tolist()
        values = (c * dx + s * dy, -s * dx + c * dy, distance, heading_error, state.v, state.omega,
                  wrap(state.pan - state.yaw), state.tilt, left / w, right / w, top / h, bottom / h, visible)
        vec = np.array(values, dtype=np.float32)
        if not math.isfinite(sum(values)):          # NaN or inf anywhere
            vec = np.nan_to_num(vec, nan=0.0)
        np.maximum(vec, self._state_low, out=vec)
        obs = {"state": np.minimum(vec, self._state_high, out=vec)}
        inside, sdf, dfx, dfy = self._raster.lookup(state.x, state.y)
        obs_cfg = self.config.observation
        if obs_cfg.rna.raster:
            obs["rna"] = self._raster(state.x, state.y, state.yaw, np.empty(self._raster_size, np.float32))
        if obs_cfg.rna.sdf:
            obs["rna_sdf"] = np.array((min(max(sdf, -FAR), FAR), c * dfx + s * dfy, -s * dfx + c * dfy),
                                      dtype=np.float32)
        if obs_cfg.image:
            obs["image"] = self._world.render_camera(obs_cfg.image_width, obs_cfg.image_height)
        view = {"margins": px, "visible_fraction": visible, "in_rna": bool(inside), "distance": distance,
                "cost": 0.0 if visible >= 1.0 and px.min() >= 0.0 else 1.0}
        return obs, view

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
        why an episode ended (collision, out_of_workspace, lost_view) and the goal (x, y) m."""
        return {
            "pose": np.array((state.x, state.y, state.yaw)),
            "pan_tilt": np.array((state.pan, state.tilt)),
            "margins": view["margins"],
            "visible_fraction": view["visible_fraction"],
            "in_rna": view["in_rna"],
            "cost": view["cost"],
            "is_success": bool(success),
            "rewards": rewards,
            "collision": bool(collision),
            "out_of_workspace": bool(out_of_workspace),
            "lost_view": bool(lost_view),
            "goal": np.array(self.scenario.goal, dtype=np.float64),
        }


class FovNavPanTiltEnv(FovNavEnv):
    """``fovgym/FovNavPanTilt-v0``: actions (v, omega, pan rate, tilt rate) in [-1, 1]^4; the
    agent drives the head (rates scaled by the config's ``action`` section)."""

    variant = EnvVariant(FOVNAV_PANTILT_ID, head_actions=True)


class FovNavRandomEnv(FovNavEnv):
    """``fovgym/FovNavRandom-v0``: FovNav-v0 on a random layout each reset (config ``layout``)."""

    variant = EnvVariant(FOVNAV_RANDOM_ID, random_layout=True)

    def __init__(self, scenario: str = "random", render_mode: str | None = None,
                 config: Mapping[str, Any] | None = None) -> None:
        super().__init__(scenario, render_mode, config)


def _unit(value: float) -> float:
    """``value`` clipped to [-1, 1]."""
    return min(max(value, -1.0), 1.0)


def _forget_contacts(world: World) -> None:
    """Drop the robot's cached contact manifolds so an episode does not depend on the last one.

    ``World.reset`` teleports the robot but Bullet keeps the wheel-ground contact points
    and their warm-start impulses, so the same seed and actions gave trajectories that
    differed by ~1e-2 after some histories (32 of 300 trials). Lifting the robot far
    above everything and running collision detection (no time step) removes them.
    """
    cid = world.client
    pybullet.resetBasePositionAndOrientation(world.robot_id, [0.0, 0.0, 1.0e3], [0.0, 0.0, 0.0, 1.0],
                                             physicsClientId=cid)
    pybullet.performCollisionDetection(physicsClientId=cid)
