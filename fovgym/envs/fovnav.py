"""The PyBullet FovNav envs: a pan-tilt camera robot drives to a goal while keeping the markers in view.

Six registered ids share this module (:mod:`fovgym.envs` registers them): ``fovgym/FovNav-v*``
(:class:`FovNavEnv`), ``fovgym/FovNavPanTilt-v*`` (:class:`FovNavPanTiltEnv`, the agent drives
the head) and ``fovgym/FovNavRandom-v*`` (:class:`FovNavRandomEnv`, a random layout each
reset), each as v0 (the paper's visibility model) and v1 (the camera model). Each id's
reference lives in the class docstrings below, in Gymnasium's sections (Description, Action
Space, Observation Space, Rewards, Starting State, Episode End, Arguments, Version History):
a subclass states only the sections it changes. The docs site's environment pages are made
from them and from the id's default config (``docs/_ext/fovgym_pages.py``).
"""

from __future__ import annotations

import math
import os
import sys
from collections import deque
from typing import Any, Mapping

import gymnasium as gym
import numpy as np

from fovgym.control.tracking import PanTiltTracker
from fovgym.core import progress
from fovgym.core.errors import EnvConfigError
from fovgym.core.schema import Section
from fovgym.envs import (
    FOVNAV_ID,
    FOVNAV_PANTILT_ID,
    FOVNAV_PANTILT_V1_ID,
    FOVNAV_PANTILT_V2_ID,
    FOVNAV_RANDOM_ID,
    FOVNAV_RANDOM_V1_ID,
    FOVNAV_RANDOM_V2_ID,
    FOVNAV_V1_ID,
    FOVNAV_V2_ID,
    common,
)
from fovgym.envs.common import REWARD_TERMS
from fovgym.envs.config import EnvVariant, parse_config
from fovgym.envs.head import AgentHead, HeadControl, TrackerHead
from fovgym.envs.layout_source import LayoutSource, draw_start
from fovgym.envs.raster import EgoRaster
from fovgym.envs.topdown_map import MapPainter
from fovgym.envs.view import ViewProbe
from fovgym.geometry.detection import VisibilityModel
from fovgym.geometry.ranging import beam_directions, boundary_ranges
from fovgym.geometry.rna import RNARegion, raster_offsets
from fovgym.geometry.rna.hidden import detectability_grid
from fovgym.geometry.scenario import CameraConfig, Scenario
from fovgym.sim.world import RobotState, World

CAMERA_VIEW_PX = 240
"""Width of the camera view in ``render()``, px (height keeps the camera's aspect)."""
TRAIL_LENGTH = 1000
"""Poses kept for the trail drawn by ``render()``."""


def display_available() -> bool:
    """Whether a PyBullet GUI window can open (on Linux: DISPLAY or WAYLAND_DISPLAY is set)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class FovNavEnv(gym.Env):
    """``fovgym/FovNav-v0``: drive to the goal while the camera keeps every feature point in view.

    Description:
        A differential-drive robot carries a pan-tilt camera at ``camera.mount_height`` above
        its reference point. It must reach a goal on the ground while every feature point of
        one or more planar markers stays in the camera image, as in *The Field-of-View
        Constraint of Markers for Mobile Robot with Pan-Tilt Camera* (Ma et al.). The
        region RNA of the ground is where no pan/tilt keeps every point in view
        (:mod:`fovgym.geometry.rna`); the observation carries it, and crossing it loses points.

        In FovNav the head follows the best-view tracker (:mod:`fovgym.control.tracking`: the pan/tilt
        that maximises the smallest pixel margin, the paper's premise) within the joint
        speed limits, so the agent only drives the base. The layout is one scenario
        (``scenario=``, default ``paper_sim``); ``scenario="random"`` draws a random layout
        each reset instead (:mod:`fovgym.layouts`).

    Visibility:
        *In view* is the id's visibility model (config ``visibility.model``). In the v0 ids
        (``fov``, the paper's model) a feature point is in view when it projects inside the
        image, even through a wall or from behind its plate. In the v1 ids (``camera``,
        :mod:`fovgym.geometry.detection`) it must also be detectable: in front of its plate within
        the scenario's ``detection.max_view_angle``, not hidden by an obstacle box or another
        marker plate and, when ``detection.min_marker_px`` is set, at least that large in the
        image. The margins, ``visible_fraction``, ``info["visible"]``, the cost, the reward,
        the termination and the RNA channel (RNA united with the region where some point
        is undetectable, :mod:`fovgym.geometry.rna.hidden`) all follow the model.

    Action Space:
        ``Box(-1.0, 1.0, (2,), float32)``: ``(v, omega)``, scaled to the base's speed limits,
        v x 1.0 m/s (forwards and backwards) and omega x 1.5 rad/s. Values outside [-1, 1]
        are clipped; NaN or inf raise ValueError. The head is not the agent's: the tracker
        drives it.

    Observation Space:
        A ``Dict`` of Boxes with finite bounds; values are clipped into them. The bounds
        depend only on the workspace and the camera, so they are the same for every random
        layout of one generator. Robot frame: forward, left.

        ===========  ==================  ==============================================================
        key          shape, dtype        content
        ===========  ==================  ==============================================================
        ``state``    (13,) float32       goal forward, left (m); distance to the goal (m); heading error
                                         (goal bearing minus yaw, rad, [-pi, pi]); v (m/s); omega
                                         (rad/s); pan joint angle relative to the base (rad, [-pi, pi]);
                                         tilt (rad, within the tilt limits); margins left, right, top,
                                         bottom divided by the image width or height, clipped to
                                         [-1, 1]; fraction of the feature points in view, [0, 1]
                                         (names: :data:`fovgym.envs.common.STATE_FIELDS`)
        ``rna``      (32*32,) float32    egocentric, heading-aligned RNA occupancy (1 inside), 0.1 m
                                         cells, flattened row-major, row 0 the farthest ahead and
                                         column 0 the farthest left (reshape to 32 x 32; flat because
                                         Stable-Baselines3 wants 3-D Boxes to be uint8 images)
        ``rna_sdf``  (3,) float32        signed distance to the RNA boundary (m, negative inside,
                                         clipped to +-10) and the unit direction to its nearest point
        ``image``    (64, 64, 3) uint8   the camera image (ER_TINY_RENDERER, the scenario's
                                         apertures, row 0 at the top); only with
                                         ``observation.image: true``
        ``scan``     (32,) float32       the range scan (v2 ids; ``observation.scan``): beam k from the
                                         robot's reference point at yaw + 2 pi k / 32 (beam 0 straight
                                         ahead, counter-clockwise), 0.1 m above the ground, the distance
                                         in m to the first obstacle box, marker plate or workspace edge,
                                         capped at 3 m; ``beams``, ``max_range`` and ``height`` set it,
                                         ``scan: false`` drops it
        ``camera``   (5,) float32        the layout's camera (v2 ids; ``observation.camera``): h_fov and
                                         v_fov (rad), mount height (m), lowest and highest tilt (rad)
        ===========  ==================  ==============================================================

        ``observation.rna`` chooses the RNA channels (``raster``, ``sdf``, ``both`` or
        ``none``, the ablation without RNA); ``observation.raster_cells`` and
        ``.raster_cell_size`` size the raster, ``.image_width`` and ``.image_height`` the
        image. The raster is sampled from precomputed offsets (position rounded to the 2.5 cm
        region grid, heading to 1 degree): cells move by at most ~3 cm against exact sampling
        (:mod:`fovgym.envs.raster`).

    Rewards:
        The sum of the terms in ``info["rewards"]``; the weights are ``config["reward"]``
        (each >= 0, the signs fixed):

        ===============  =======  ===============================================================
        term             weight   per step
        ===============  =======  ===============================================================
        ``progress``     10.0     adds weight x metres gained towards the goal
        ``out_of_view``  1.0      subtracts weight x the fraction of the feature points not in view
        ``low_margin``   0.2      subtracts weight x (50 px - smallest margin) / 50 px, clipped to
                                  [0, 1] (50 px is ``margin_threshold_px``)
        ``in_rna``       0.5      subtracts weight while the robot is inside RNA
        ``time``         0.01     subtracts weight
        ``success``      10.0     adds weight once, on reaching the goal
        ``collision``    10.0     subtracts weight once, on a collision or on leaving the workspace
        ===============  =======  ===============================================================

        ``info["cost"]`` is 1.0 on a step with any feature point not in view (or a negative
        margin), else 0.0: the constraint signal for constrained RL.

    Info:
        On reset and on every step: ``pose`` (x m, y m, yaw rad), ``pan_tilt`` (world pan,
        tilt, rad), ``margins`` (left, right, top, bottom, px; under the camera model over
        the detectable points only), ``visible`` ((N,) bool, each
        feature point in view; on random layouts N is the generator's largest point count
        and the points a layout lacks read False), ``visible_fraction`` (of the layout's own
        points), ``in_rna``, ``cost``, ``is_success``, ``rewards`` (the terms above), why an
        episode ended (``collision``, ``out_of_workspace``, ``lost_view``), ``goal`` (x, y m)
        and ``camera_centre`` (the optical centre the margins were computed from, world m).

    Starting State:
        The scenario's start (x, y, yaw) plus uniform noise, ``reset.start_xy_noise`` (0.1 m)
        on x and y and ``reset.start_yaw_noise`` (0.2 rad) on the yaw, redrawn while it falls
        outside the workspace or inside an obstacle. The robot is at rest and the head at the
        tracker's view from there. All randomness (start noise, random layouts) comes from
        ``reset(seed=...)``.

    Episode End:
        Terminated on success (the goal within the scenario's ``goal_tolerance``, 0.15 m by
        default), a collision with a marker plate or an obstacle box, leaving the workspace,
        and, when ``termination.max_consecutive_out_of_view`` is k > 0, after k steps in a row
        with a point not in view (``info["lost_view"]``). Truncated by the time limit of
        every id: 600 steps, 60 s at the default 10 Hz control rate.

    Rendering:
        ``render_mode="rgb_array"``: the camera view (240 px wide) beside a top-down map of
        the same height (RNA red with its outline, markers as dark blue segments with their
        feature points, the trail grey, the goal green, the robot blue with its heading, the
        optical axis orange). ``render_mode="human"``: the PyBullet GUI, where a display
        exists (headless, making the env raises an error that says so).

        ``env.unwrapped.camera_image(width=None, height=None)`` returns the camera's RGB image
        at the scenario camera's resolution (or the size given), whatever the render mode. In
        the v2 ids the marker squares are AprilTag 36h11 tags (``markers[i].tag_id``, default
        i) that OpenCV decodes (:mod:`fovgym.sim.detector`, the ``[vision]`` extra); v0 and v1
        keep the plain bit pattern their results were made with.

    Args:
        scenario: a shipped scenario name, a YAML path, a dict of the schema, a Scenario,
            or ``"random"`` for a random layout each reset.
        render_mode: None, ``"rgb_array"`` (camera view beside a top-down map) or
            ``"human"`` (the PyBullet GUI; needs a display).
        config: overrides of this id's default config (:mod:`fovgym.envs.config`), merged
            into it and checked key by key (an unknown key raises
            :class:`fovgym.ScenarioError` naming it). ``reset(options={"config": {...}})``
            merges more from the next episode on, except what sets the spaces (the
            observation settings, the layout's workspace and camera, the ``action`` section).

    Version History:
        - v2: what a policy needs to transfer across scenes and cameras. ``obs["scan"]``: a
          planar range scan (``observation.scan``: 32 beams from the robot's reference point,
          beam k at yaw + 2 pi k / 32, distances in m to the first box, plate or workspace
          edge, capped at 3 m, at 0.1 m above the ground, below every box the chassis can
          touch; PyBullet's ``rayTestBatch`` here, the exact ray-segment solution in the
          batched env, :mod:`fovgym.geometry.ranging`). ``obs["camera"]``: the camera's
          apertures, mount height and tilt limits (``observation.camera``). FovNavRandom-v2
          draws a camera per layout (h_fov 0.6-1.3 rad, three aspects and image widths, mount
          heights 0.3-0.6 m, tilt limits), 1-3 markers of 4, 5 or 9 points leaning 45-135
          degrees at the edge and inside, 0-6 obstacles (boxes 0.15-2 m high, walls with a
          gap, pillars), and only start-goal pairs the RNA planner joins. The camera model as
          in v1. The default of every ``fovgym`` command.
        - v1: the camera model (``visibility.model: camera``). A feature point is in view
          only when it is also detectable (:mod:`fovgym.geometry.detection`): in front of its plate
          within ``detection.max_view_angle`` (a scenario key, 75 degrees by default), not
          hidden by an obstacle box or another marker plate, and optionally at least
          ``detection.min_marker_px`` large. ``info["visible"]`` reports each point; the RNA
          channel, the cost, the reward and the termination follow the model.
          FovNavRandom-v1 draws 0-3 box obstacles and lets marker plates stand up to 1 m
          inside the workspace.
        - v0: the paper's visibility model (``visibility.model: fov``): a feature point is in
          view when it projects inside the image, even through a wall or from behind its
          plate. Gymnasium warns when a v0 or v1 id is made (``The environment
          fovgym/FovNav-v0 is out of date. You should consider upgrading to version `v2`.``);
          they stay for the results made with them.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}
    """Declared modes; an instance lists ``"human"`` only when a display exists."""
    variant = EnvVariant(FOVNAV_ID)
    """Which sections of the config this env id uses (subclasses change it)."""
    head_control: type[HeadControl] = TrackerHead
    """Who drives the pan-tilt head (:mod:`fovgym.envs.head`; subclasses change it)."""

    def __init__(self, scenario: "str | Mapping | Scenario" = "paper_sim", render_mode: str | None = None,
                 config: Mapping[str, Any] | None = None) -> None:
        self._world: World | None = None
        self._closed = False
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        if render_mode == "human" and not display_available():
            raise RuntimeError("render_mode='human' opens the PyBullet GUI and needs a display (DISPLAY is "
                               "not set); use render_mode='rgb_array' when headless")
        self.render_mode = render_mode
        parts = common.build_parts(type(self).variant, type(self).head_control, scenario, config)
        self._variant, self.config = parts.variant, parts.config
        cfg = self.config
        # "human" is declared on the instance only where a display exists, so checkers that
        # try every declared mode (gymnasium's check_env) work headless
        modes = [m for m in type(self).metadata["render_modes"] if m != "human" or display_available()]
        self.metadata = {**type(self).metadata, "render_modes": modes, "render_fps": cfg.world.control_hz}
        self._layouts: LayoutSource = parts.layouts
        self._head: HeadControl = parts.head()
        self.scenario: Scenario | None = None
        self._region: RNARegion | None = None
        self._layout_key: str | None = None
        self._workspace = np.array(self._layouts.workspace, dtype=np.float64)
        self._camera: CameraConfig = self._layouts.camera      # the layout's, from its first reset on
        self._max_points = self._layouts.max_points
        self._limits = parts.limits
        self._dt = parts.world.control_dt
        self._offsets = raster_offsets(cfg.observation.raster_cells, cfg.observation.raster_cell_size)
        self.action_space = parts.action_space
        self.observation_space = parts.observation_space
        self._beams = beam_directions(cfg.observation.scan.beams) if cfg.observation.scan is not None else None
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_LENGTH)
        self._painter: MapPainter | None = None
        self._distance = 0.0
        self._out_of_view_steps = 0
        with progress.task("RNA region and view field of the scenario"):
            first = self._layouts.first(cfg)
            if first is not None:
                self._use_layout(*first)

    # ------------------------------------------------------------------ building
    @property
    def random_layout(self) -> bool:
        """True when each reset draws a new layout."""
        return self._layouts.random

    def _use_layout(self, scenario: Scenario, region: RNARegion) -> None:
        """Make ``scenario`` (and its region) current: rebuild the world and the tracker
        when its markers differ from the current layout's."""
        self.scenario = scenario
        if region is not self._region:
            self._region = region
            _ = region.grid   # build the look-up grid now, not in the first step
            self._raster = EgoRaster(region, self._offsets)
            self._raster_size = self._offsets.shape[0] * self._offsets.shape[1]
            self._painter = None
        key = scenario.content_hash()
        if key == self._layout_key and self._world is not None:
            return
        self._close_world()
        world_cfg = self.config.world_config()
        connection = "gui" if self.render_mode == "human" else "direct"
        self._world = World(scenario, world_cfg, connection=connection, marker_style=self.marker_style)
        self._layout_key = key
        self._camera = scenario.camera
        self._probe = ViewProbe(scenario.camera, scenario.feature_points())
        self._detect = (detectability_grid(scenario, use_cache=self._layouts.pooled)
                        if self.config.visibility.model is VisibilityModel.CAMERA else None)
        self._painter = None
        self._head.bind(scenario, world_cfg, self.random_layout, self._layouts.pooled)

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
        with progress.task("RNA region and view field of a new random layout"):
            drawn = self._layouts.draw(self.np_random, self.config)
            if drawn is not None:
                self._use_layout(*drawn)
        x, y, yaw = draw_start(self.np_random, self.scenario, self.config.reset, self._workspace)
        pan, tilt = self._head.start_view(self.scenario, x, y)
        state = self._world_or_fail().reset(x, y, yaw, pan, tilt)
        self._reset_episode_state(state)
        obs, view = self._observe(state)
        return obs, self._info(state, view, common.zero_rewards(REWARD_TERMS, 1), common.Outcome.none(1))

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One control step (1/control_hz s) with ``action`` in [-1, 1] (values outside are
        clipped; NaN or inf raise ValueError): (v, omega) scaled to the speed limits, plus (pan
        rate, tilt rate) when the agent drives the head; otherwise the head follows the
        best-view tracker."""
        world = self._world_or_fail()
        n = self.action_space.shape[0]
        if np.shape(action) != (n,):
            raise ValueError(f"action: expected shape ({n},), {n} numbers in [-1, 1], got shape {np.shape(action)} "
                             "(a batch of actions goes to the batched env, gym.make_vec)")
        a = np.asarray(action, dtype=np.float64).tolist()
        if not all(math.isfinite(x) for x in a):
            raise ValueError(f"action: expected finite numbers in [-1, 1], got {a}")
        a = [min(max(x, -1.0), 1.0) for x in a]
        v, omega = a[0] * self._limits[0], a[1] * self._limits[1]
        before = world.state()
        pan_rate, tilt_rate = self._head.rates(before, a, v, omega, self._dt)
        world.apply(v, omega, pan_rate, tilt_rate)
        world.step()
        state = world.state()
        self._trail.append((state.x, state.y))
        obs, view = self._observe(state)
        self._out_of_view_steps = common.out_of_view_count(self._out_of_view_steps, view["cost"])
        x, y = np.array([state.x]), np.array([state.y])
        outcome = common.step_outcome(view["distance"], self._tolerance, np.array([world.in_collision()]),
                                      ~common.in_workspace(x, y, self._workspace), self._out_of_view_steps,
                                      self.config.termination.max_consecutive_out_of_view)
        rewards = common.step_rewards(self.config.reward, self._distance - view["distance"],
                                      view["visible_fraction"], view["margins"], view["in_rna"], outcome)
        self._distance = view["distance"]
        info = self._info(state, view, rewards, outcome)
        return obs, float(sum(rewards.values())[0]), bool(outcome.terminated[0]), False, info

    @property
    def marker_style(self) -> str:
        """What the marker squares show in the images: ``"apriltag"`` (AprilTag 36h11, the v2
        ids) or ``"pattern"`` (v0, v1; :class:`fovgym.sim.markers.MarkerStyle`)."""
        return "apriltag" if self._variant.version >= 2 else "pattern"

    def camera_image(self, width: int | None = None, height: int | None = None) -> np.ndarray:
        """The pan-tilt camera's RGB image now, (height, width, 3) uint8, row 0 at the top.

        ``width=None`` is the scenario camera's resolution (``scenario.camera.width`` x
        ``.height``, the image the margins are measured in); a width alone keeps the aspect
        ratio. Rendered by PyBullet's ER_TINY_RENDERER from the camera link's pose with the
        scenario's pinhole intrinsics scaled to the size (:meth:`fovgym.sim.World.render_camera`;
        ``world.camera_at(width, height)`` is its camera model). ``obs["image"]`` stays the
        small observation. Raises RuntimeError before the first reset or once closed.
        """
        world = self._world_or_fail()
        if width is None:
            width, height = world.camera.width, (world.camera.height if height is None else height)
        return world.render_camera(width, height)

    def render(self) -> np.ndarray | None:
        """``rgb_array``: the camera view (240 px wide) beside a top-down map of the same
        height (see :class:`fovgym.envs.topdown_map.MapPainter`). ``human``: the PyBullet GUI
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
        return self._head.tracker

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
            raise EnvConfigError(source, "observation", "fixed at construction (it sets the observation "
                                "space); pass it to gym.make(..., config=...) instead")
        if new.layout is not None and (new.layout.workspace != self.config.layout.workspace
                                       or new.layout.camera != self.config.layout.camera):
            raise EnvConfigError(source, "layout", "workspace and camera are fixed at construction (they set "
                                "the observation space); pass them to gym.make(..., config=...) instead")
        if new.action != self.config.action:
            raise EnvConfigError(source, "action", "fixed at construction (it sets the head speed limits); "
                                "pass it to gym.make(..., config=...) instead")
        old, self.config = self.config, new
        if new.world != old.world:
            self.metadata = {**self.metadata, "render_fps": new.world.control_hz}
            world_cfg = new.world_config()
            self._dt = world_cfg.control_dt
        if new.rna != old.rna or new.world != old.world or new.visibility != old.visibility:
            self._close_world()
            first = self._layouts.first(new)
            if first is not None:
                self._use_layout(*first)

    def _reset_episode_state(self, state: RobotState) -> None:
        gx, gy = self.scenario.goal
        self._goal = np.array([[gx, gy]], dtype=np.float64)
        self._tolerance = np.array([self.scenario.goal_tolerance])
        self._distance = np.hypot(self._goal[:, 0] - state.x, self._goal[:, 1] - state.y)
        self._out_of_view_steps = np.zeros(1, dtype=np.int64)
        self._trail.clear()
        self._trail.append((state.x, state.y))

    def _observe(self, state: RobotState) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Observation dict and the per-step quantities behind it (distance, margins, ...),
        as batches of one (:mod:`fovgym.envs.common`)."""
        seen = self._detect.lookup(state.x, state.y) if self._detect is not None else None
        px, in_view = self._probe(state.centre, state.pan, state.tilt, seen)
        count = len(in_view)
        if count < self._max_points:          # random layouts: one length for every layout
            in_view = np.concatenate([in_view, np.zeros(self._max_points - count, dtype=bool)])
        margins, in_view = px[None], in_view[None]
        visible, cost = common.view_summary(margins, in_view, np.array([count]))
        x, y, yaw = np.array([state.x]), np.array([state.y]), np.array([state.yaw])
        vec, distance = common.state_vector(self._goal, x, y, yaw, np.array([state.v]), np.array([state.omega]),
                                     np.array([state.pan]), np.array([state.tilt]), margins, visible, self._camera,
                                     self.observation_space["state"])
        obs = {"state": vec[0]}
        inside, sdf, dfx, dfy = self._raster.lookup(state.x, state.y)
        obs_cfg = self.config.observation
        if obs_cfg.rna.raster:
            obs["rna"] = self._raster(state.x, state.y, state.yaw, np.empty(self._raster_size, np.float32))
        if obs_cfg.rna.sdf:
            obs["rna_sdf"] = common.rna_sdf_channel(np.array([sdf]), np.array([dfx]), np.array([dfy]), yaw)[0]
        if obs_cfg.image:
            obs["image"] = self._world.render_camera(obs_cfg.image_width, obs_cfg.image_height)
        if obs_cfg.scan is not None:
            obs["scan"] = self._scan(state)
        if obs_cfg.camera:
            cam = self._camera
            obs["camera"] = common.camera_channel(*(np.array([v]) for v in (
                cam.h_fov, cam.v_fov, cam.mount_height, *cam.tilt_limits)))[0]
        view = {"margins": margins, "visible_fraction": visible, "visible": in_view, "in_rna": np.array([inside]),
                "distance": distance, "cost": cost}
        return obs, view

    def _scan(self, state: RobotState) -> np.ndarray:
        """``obs["scan"]``: PyBullet's rays (:meth:`fovgym.sim.World.scan`) against the boxes and
        plates, and the workspace edge in closed form (it is no body), (beams,) float32 m."""
        scan = self.config.observation.scan
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        beams = self._beams
        world_dirs = np.stack([c * beams[:, 0] - s * beams[:, 1], s * beams[:, 0] + c * beams[:, 1]], axis=1)
        hits = self.world.scan((state.x, state.y), world_dirs, scan.height, scan.max_range)
        edge = boundary_ranges(np.array([state.x]), np.array([state.y]), world_dirs[None], self._workspace)[0]
        return np.minimum(hits, edge).astype(np.float32)

    def _info(self, state: RobotState, view: Mapping[str, Any], rewards: Mapping[str, np.ndarray],
              outcome: common.Outcome) -> dict[str, Any]:
        """The info dict (the Info section; :func:`fovgym.envs.common.info_dict` of a batch of one)."""
        batch = common.info_dict(np.array([[state.x, state.y, state.yaw]]), np.array([[state.pan, state.tilt]]),
                          view["margins"], view["visible"], view["visible_fraction"], view["in_rna"], view["cost"],
                          rewards, outcome, self._goal.copy(), np.asarray(state.centre, dtype=np.float64)[None])
        return common.single_info(batch)


class FovNavPanTiltEnv(FovNavEnv):
    """``fovgym/FovNavPanTilt-v0``: FovNav where the agent drives the pan-tilt head too.

    Description:
        FovNav (the same robot, scenarios, observation and reward) without the best-view
        tracker: the agent commands the pan and tilt joint rates itself, so keeping the
        points in view is its job. The head starts at the best view of the start position.

    Action Space:
        ``Box(-1.0, 1.0, (4,), float32)``: ``(v, omega, pan rate, tilt rate)``. v x 1.0 m/s
        and omega x 1.5 rad/s as in FovNav; the pan rate (the pan joint, relative to the
        base) x ``action.max_pan_rate`` and the tilt rate x ``action.max_tilt_rate`` (2.0
        rad/s each by default; they are also the joints' speed limits). Values outside
        [-1, 1] are clipped; NaN or inf raise ValueError.
    """

    variant = EnvVariant(FOVNAV_PANTILT_ID, head_actions=True)
    head_control = AgentHead


class FovNavRandomEnv(FovNavEnv):
    """``fovgym/FovNavRandom-v0``: FovNav on a random marker layout each reset.

    Description:
        FovNav (the tracker drives the head) where each reset draws a layout from the
        generator :func:`fovgym.layouts.random_scenario`, set by the config's ``layout``
        section (:class:`fovgym.layouts.LayoutConfig`): 1-3 markers on the workspace's
        sides, their heights, sizes and inclinations, the camera, and a start and goal.
        By default the env draws from a pool of 32 layouts (``layout.pool_size``) whose
        regions and best-view fields are computed once (about 0.4 s each on the project
        machine, ``docs/performance_notes.md``) and kept in memory (~3.5 MB each) and on
        disk; ``pool_size: null`` draws a fresh layout every reset. The observation space is
        the same for every layout (its bounds come from the generator's workspace and camera).

    Starting State:
        A layout, then its start and goal: at least ``layout.min_start_goal_distance``
        (2.5 m) apart, ``layout.clearance`` (0.3 m) outside RNA and ``layout.edge_margin``
        (0.3 m) inside the workspace edges, the straight line between them crossing RNA in
        a share ``layout.cross_share`` (0.5) of the layouts; then the start noise of
        FovNav. All of it comes from ``reset(seed=...)``.

    Args:
        scenario: only ``"random"`` (the default); a scenario raises
            :class:`fovgym.ScenarioError` (use ``fovgym/FovNav-v*`` for one scenario).
        render_mode: as FovNav.
        config: overrides of this id's default config; ``layout`` holds the generator's
            settings.
    """

    variant = EnvVariant(FOVNAV_RANDOM_ID, random_layout=True)

    def __init__(self, scenario: str = "random", render_mode: str | None = None,
                 config: Mapping[str, Any] | None = None) -> None:
        super().__init__(scenario, render_mode, config)


class FovNavV1Env(FovNavEnv):
    """``fovgym/FovNav-v1``: FovNav under the camera model.

    Changes from v0:
        ``visibility.model`` is ``camera``: a feature point is in view only when it is also
        detectable (Description, Version History). Nothing else changes.
    """

    variant = EnvVariant(FOVNAV_V1_ID, version=1)


class FovNavPanTiltV1Env(FovNavPanTiltEnv):
    """``fovgym/FovNavPanTilt-v1``: FovNavPanTilt under the camera model.

    Changes from v0:
        ``visibility.model`` is ``camera``: a feature point is in view only when it is also
        detectable, so the head must keep the plates' fronts in sight as well.
    """

    variant = EnvVariant(FOVNAV_PANTILT_V1_ID, head_actions=True, version=1)


class FovNavRandomV1Env(FovNavRandomEnv):
    """``fovgym/FovNavRandom-v1``: the camera model on random layouts with boxes and plates
    inside the workspace.

    Changes from v0:
        ``visibility.model`` is ``camera``, and the generator draws obstacles:
        ``layout.n_obstacles`` 0-3 box obstacles, ``layout.boundary_offset`` [-1.0, 0.3] (a
        marker's centre may stand up to 1 m inside the workspace, and its plate is an
        obstacle) and ``layout.plate_clearance`` 0.45 m (start and goal keep that far from
        plates and boxes). Boxes and plates hide the points behind them.
    """

    variant = EnvVariant(FOVNAV_RANDOM_V1_ID, random_layout=True, version=1)


class FovNavV2Env(FovNavEnv):
    """``fovgym/FovNav-v2``: FovNav under the camera model, with a range scan and the camera's
    parameters in the observation (the default env of every command).

    Changes from v0:
        The camera model as in v1, plus ``obs["scan"]`` (a range scan of the boxes, plates
        and workspace edge: 32 beams, 3 m, 0.1 m above the ground; ``observation.scan``)
        and ``obs["camera"]`` (the camera's apertures theta and phi, mount height and tilt
        limits; ``observation.camera``). See the Observation Space and Version History.
    """

    variant = EnvVariant(FOVNAV_V2_ID, version=2)


class FovNavPanTiltV2Env(FovNavPanTiltEnv):
    """``fovgym/FovNavPanTilt-v2``: FovNavPanTilt under the camera model, with the range scan
    and the camera's parameters in the observation.

    Changes from v0:
        The camera model as in v1, plus ``obs["scan"]`` and ``obs["camera"]`` (see
        FovNav-v2): the agent drives the head and sees what it can hit.
    """

    variant = EnvVariant(FOVNAV_PANTILT_V2_ID, head_actions=True, version=2)


class FovNavRandomV2Env(FovNavRandomEnv):
    """``fovgym/FovNavRandom-v2``: layouts as varied as real scenes, a camera each, with the
    range scan and the camera's parameters in the observation.

    Changes from v0:
        The camera model, ``obs["scan"]`` and ``obs["camera"]`` (see FovNav-v2), and the
        generator draws a camera per layout (``layout.cameras``: h_fov 0.6-1.3 rad, aspects
        4:3, 16:9 and 1:1, image widths 320, 640 and 1280 px, mount heights 0.3-0.6 m, the
        lowest tilt in [-1.3, -0.6] rad and the highest in [0.6, 1.3] rad), 1-3 markers of 4,
        5 or 9 points (``layout.marker_points``) on one side of the workspace, leaning 45-135 degrees, their
        centres from 0.8 m inside the workspace to 0.3 m outside, 0-6 obstacles
        (``layout.obstacle_kinds``: boxes 0.2-0.8 m wide and 0.15-2 m high, walls 2-3.5 m
        long with a 0.8-1.2 m gap, pillars 0.15-0.3 m wide and 1-2.5 m high) and only start
        and goal pairs that the RNA planner joins around the camera-model region and every
        box and plate (``layout.check_path``). The observation bounds come from the family's
        widest camera.
    """

    variant = EnvVariant(FOVNAV_RANDOM_V2_ID, random_layout=True, version=2)
