"""The native batched FovNav env: N robots stepped as numpy arrays, no PyBullet.

``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point", scenario=...,
config=...)`` builds :class:`FovNavVectorEnv` for ``fovgym/FovNav-v0`` (and its subclasses
for the other ids). It has the single env's spaces, observation keys, reward terms,
cost, termination, truncation (the registered time limit), info keys (as arrays) and
config; only the robot's motion comes from the batched model :mod:`fovgym.sim.motion`
(identified against the PyBullet robot, see ``docs/motion_model.md``) and contacts from
:mod:`fovgym.envs.contact`, instead of the physics engine. There is no camera image and no
rendering: ask the PyBullet env for those.

Seeding follows ``SyncVectorEnv``: after ``reset(seed=s)`` sub-env i draws its layout, start
and goal from a generator seeded with ``s + i``, in the order the PyBullet env draws them,
so it starts exactly where ``gym.make(id).reset(seed=s + i)`` starts. Autoreset:
``NEXT_STEP`` by default (a finished sub-env is reset on the next ``step``, whose action for
it is ignored and which returns its first observation with reward 0), or ``SAME_STEP``
(``autoreset_mode=`` argument; the terminal observation and info go to
``info["final_obs"]``/``info["final_info"]``), or ``DISABLED`` (reset with
``options={"reset_mask": ...}``).

The step is array code over all sub-envs: the tracker's best-view field, the RNA grid and
the raster are gathered from per-layout tables (:class:`fovgym.envs.layout_bank.LayoutBank`);
only resets (a new layout, start and goal drawn per sub-env, as the single env draws them)
loop over the sub-envs being reset.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from fovgym.core import progress
from fovgym.core.angles import wrap_angle
from fovgym.core.errors import EnvConfigError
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
    MAX_EPISODE_STEPS,
    common,
)
from fovgym.envs.common import REWARD_TERMS
from fovgym.envs.config import EnvVariant
from fovgym.envs.contact import RobotFootprint, touching
from fovgym.envs.head import AgentHead, HeadControl, TrackerHead, layout_field
from fovgym.envs.layout_bank import CAMERA_FIELDS, LayoutBank
from fovgym.envs.layout_source import RANDOM, LayoutSource, draw_start
from fovgym.envs.scan_kernel import scan
from fovgym.geometry.camera import in_image, project
from fovgym.geometry.camera import margins as camera_margins
from fovgym.geometry.detection import VisibilityModel
from fovgym.geometry.ranging import beam_directions
from fovgym.geometry.rna import raster_offsets
from fovgym.geometry.rna.hidden import detectability_grid
from fovgym.geometry.scenario import Scenario
from fovgym.sim.motion import MotionConfig, advance_bases, step_head

_ALL_TRUE: dict[int, np.ndarray] = {}


class FovNavVectorEnv(VectorEnv):
    """``num_envs`` FovNav-v0 sub-envs stepped together (see the module doc).

    Args:
        num_envs: number of sub-envs (>= 1).
        scenario: a shipped name, YAML path, dict or Scenario, or ``"random"``.
        config: overrides of this id's default config (:mod:`fovgym.envs.config`);
            ``observation.image`` is not available here.
        max_episode_steps: time limit, steps (``gym.make_vec`` passes the registered one).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``.
        render_mode: only None (use the PyBullet env to render).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP, "render_fps": 10}
    variant = EnvVariant(FOVNAV_ID)
    head_control: type[HeadControl] = TrackerHead

    def __init__(self, num_envs: int = 1, scenario: "str | Mapping | Scenario" = "paper_sim",
                 config: Mapping[str, Any] | None = None, max_episode_steps: int | None = MAX_EPISODE_STEPS,
                 autoreset_mode: "AutoresetMode | str" = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None) -> None:
        env_id = type(self).variant.env_id
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: expected an integer >= 1, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: the batched {env_id} does not render (got {render_mode!r}); make the "
                             f"PyBullet env, gym.make({env_id!r}, render_mode=...), to render")
        if max_episode_steps is not None and (isinstance(max_episode_steps, bool) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps: expected an integer >= 1 or None, got {max_episode_steps!r}")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode: expected one of {[m.value for m in AutoresetMode]}, "
                             f"got {autoreset_mode!r}") from None
        parts = common.build_parts(type(self).variant, type(self).head_control, scenario, config)
        self._variant, self.config = parts.variant, parts.config
        if self.config.observation.image:
            raise EnvConfigError(self._variant.source, "observation.image",
                                "camera images are not available in the batched env (it has no renderer); use "
                                f"the PyBullet env: gym.make({env_id!r}, config=...) or gym.make_vec(..., "
                                "vectorization_mode='sync')")
        random_layout = self._variant.random_layout
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        self.render_mode = None
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode,
                         "render_fps": self.config.world.control_hz}
        cfg = self.config
        self._layouts: LayoutSource = parts.layouts
        self._head_kind = parts.head
        self._world_cfg = parts.world
        self._motion = MotionConfig.from_world_config(self._world_cfg)
        self._dt = self._world_cfg.control_dt
        self._limits = parts.limits
        self._workspace = np.array(self._layouts.workspace, dtype=np.float64)
        self.camera = self._layouts.camera
        self._robot = RobotFootprint.of(self._world_cfg)
        self._camera_model = cfg.visibility.model is VisibilityModel.CAMERA

        self.single_observation_space = parts.observation_space
        self.single_action_space = parts.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

        n = self.num_envs
        pool = cfg.layout.pool_size if cfg.layout is not None else None
        capacity = 1 if not random_layout else (min(pool, 2 * n + 8) if pool is not None else 2 * n + 8)
        self._offsets = raster_offsets(cfg.observation.raster_cells, cfg.observation.raster_cell_size)
        scan = cfg.observation.scan
        self._beams = beam_directions(scan.beams) if scan is not None else None
        self._bank = LayoutBank(capacity, self._offsets, self._world_cfg, points=self._layouts.max_points,
                                scan_height=scan.height if scan is not None else None)
        self._cameras_vary = random_layout and cfg.layout.cameras is not None
        """A camera per layout (FovNavRandom-v2): intrinsics, mount heights and tilt limits per sub-env."""
        self._rngs: list[np.random.Generator | None] = [None] * n
        self.scenarios: list[Scenario | None] = [None] * n
        """The current layout (start and goal included) of each sub-env."""
        self._regions: list = [None] * n
        z = np.zeros
        self._x, self._y, self._yaw, self._v, self._omega = z(n), z(n), z(n), z(n), z(n)
        self._pan_joint, self._tilt = z(n), z(n)
        self._slot = np.zeros(n, dtype=np.int64)
        self._goal = z((n, 2))
        self._tolerance = z(n)
        self._distance = z(n)
        self._out_of_view_steps = np.zeros(n, dtype=np.int64)
        self._elapsed = np.zeros(n, dtype=np.int64)
        self._needs_reset = np.zeros(n, dtype=bool)
        self._started = False
        self._start_heads: dict[int, HeadControl] = {}
        if not random_layout:                           # the one layout, ready before the first reset
            with progress.task(f"RNA region and view field of {self._layouts.scenario.name}"):
                scenario0, region0 = self._layouts.first(cfg)
                self._use_layout(0, scenario0, region0)
            self.scenarios = [scenario0] * n
            self._regions = [region0] * n

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Reset every sub-env (or those of ``options["reset_mask"]``); sub-env i uses the
        generator seeded with ``seed + i`` (or ``seed[i]``), like ``SyncVectorEnv``."""
        n = self.num_envs
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"options: the batched env takes only 'reset_mask', got {sorted(options)} (env config "
                             "goes to gym.make_vec(..., config=...))")
        if mask is None:
            mask = np.ones(n, dtype=bool)
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (n,):
            raise ValueError(f"options['reset_mask']: expected a bool array of shape ({n},), got {mask.shape}")
        seeds = self._seeds(seed)
        todo = np.flatnonzero(mask)
        with progress.task(f"layouts of {len(todo)} sub-envs (RNA region and view field of each new layout)",
                           total=len(todo), unit="sub-envs") as bar:
            for i in todo:
                if seeds[i] is not None or self._rngs[i] is None:
                    self._rngs[i], _ = seeding.np_random(seeds[i])
                self._reset_one(int(i))
                bar.advance()
        self._started = True
        obs, view = self._observe()
        return obs, self._info(view, common.zero_rewards(REWARD_TERMS, n), common.Outcome.none(n))

    def step(self, actions: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray,
                                                  dict[str, Any]]:
        """One control step of every sub-env with ``actions`` (num_envs, action size) in [-1, 1]
        (clipped; NaN or inf raise ValueError)."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n, dims = self.num_envs, self.single_action_space.shape[0]
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, dims):
            raise ValueError(f"actions: expected shape ({n}, {dims}) in [-1, 1], got {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1)).tolist()
            raise ValueError(f"actions: expected finite numbers in [-1, 1]; sub-envs {bad} got NaN or inf")
        a = np.clip(a, -1.0, 1.0)
        restart = self._needs_reset.copy() if self.autoreset_mode is AutoresetMode.NEXT_STEP else np.zeros(n, bool)

        v_cmd, omega_cmd = a[:, 0] * self._limits[0], a[:, 1] * self._limits[1]
        pan_rate, tilt_rate = self._move_base(a, v_cmd, omega_cmd)
        self._pan_joint, self._tilt, _, _ = step_head(self._motion, self._pan_joint, self._tilt, pan_rate,
                                                      tilt_rate, self._tilt_limits())
        self._elapsed += 1
        for i in np.flatnonzero(restart):               # NEXT_STEP: this step starts their new episode
            self._reset_one(int(i))

        obs, view = self._observe()
        distance = view["distance"]
        collision = touching(self._x, self._y, self._yaw, self._robot, self._bank.rects[self._slot],
                             self._bank.rect_parts[self._slot], self._bank.rect_valid[self._slot])
        self._out_of_view_steps = common.out_of_view_count(self._out_of_view_steps, view["cost"])
        self._out_of_view_steps[restart] = 0
        outside = ~common.in_workspace(self._x, self._y, self._workspace)
        outcome = common.step_outcome(distance, self._tolerance, collision, outside, self._out_of_view_steps,
                                      self.config.termination.max_consecutive_out_of_view)
        outcome = outcome.only(~restart)
        rewards = common.step_rewards(self.config.reward, self._distance - distance, view["visible_fraction"],
                               view["margins"], view["in_rna"], outcome)
        for term in rewards.values():
            term[restart] = 0.0
        self._distance = distance
        terminated = outcome.terminated
        truncated = common.truncation(terminated | restart, self._elapsed, self.max_episode_steps)
        reward = sum(rewards.values())
        info = self._info(view, rewards, outcome)
        done = terminated | truncated
        if self.autoreset_mode is AutoresetMode.SAME_STEP and done.any():
            obs, info = self._same_step_reset(done, obs, view, info)
        self._needs_reset = done
        return obs, reward.astype(np.float64), terminated, truncated, info

    # ------------------------------------------------------------------ read-only state
    @property
    def robot_poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x m, y m, yaw rad) of every sub-env's robot, (N,) each, world frame (read-only)."""
        return tuple(_read_only(a) for a in (self._x, self._y, self._yaw))

    @property
    def episode_steps(self) -> np.ndarray:
        """(N,) steps since each sub-env's episode began (0 on its first observation; read-only)."""
        return _read_only(self._elapsed)

    @property
    def regions(self) -> tuple:
        """Each sub-env's region (:class:`fovgym.geometry.rna.RNARegion`) of its current layout."""
        return tuple(self._regions)

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: no PyBullet client, no processes."""

    # ------------------------------------------------------------------ resets
    def _seeds(self, seed: int | list[int] | None) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            return [int(seed) + i for i in range(n)]
        seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed: expected an int, None or {n} seeds, got {len(seeds)}")
        return [None if s is None else int(s) for s in seeds]

    def _reset_one(self, i: int) -> None:
        """Sub-env ``i``'s new episode, drawn from its generator as the PyBullet env draws it:
        the layout (random layouts), then the start pose, then the start view."""
        rng = self._rngs[i]
        drawn = self._layouts.draw(rng, self.config)
        if drawn is not None:
            self._use_layout(i, *drawn)
        scenario = self.scenarios[i]
        x, y, yaw = draw_start(rng, scenario, self.config.reset, self._layouts.workspace)
        head = self._start_heads.get(self._slot[i])
        pan, tilt = head.start_view(scenario, x, y)
        self._x[i], self._y[i], self._yaw[i], self._v[i], self._omega[i] = x, y, yaw, 0.0, 0.0
        self._pan_joint[i] = wrap_angle(pan - yaw)
        self._tilt[i] = tilt
        self._goal[i] = scenario.goal
        self._tolerance[i] = scenario.goal_tolerance
        self._distance[i] = math.hypot(scenario.goal[0] - x, scenario.goal[1] - y)
        self._out_of_view_steps[i] = 0
        self._elapsed[i] = 0

    def _use_layout(self, i: int, scenario: Scenario, region) -> None:
        random_layout, pooled = self._layouts.random, self._layouts.pooled
        field = layout_field(scenario, random_layout, pooled)
        def in_use() -> np.ndarray:
            busy = np.zeros(self._bank.capacity, dtype=bool)
            others = [j for j in range(self.num_envs) if j != i and self.scenarios[j] is not None]
            busy[self._slot[others]] = True
            return busy

        detect = (detectability_grid(scenario, use_cache=pooled)
                  if self.config.visibility.model is VisibilityModel.CAMERA else None)
        slot = self._bank.slot_for(scenario, region, field, in_use, detect)
        head = self._head_kind()
        head.bind(scenario, self._world_cfg, random_layout, pooled)
        self._start_heads[slot] = head
        self._slot[i] = slot
        self.scenarios[i] = scenario
        self._regions[i] = region

    def _same_step_reset(self, done: np.ndarray, obs: dict, view: dict, info: dict) -> tuple[dict, dict]:
        """SAME_STEP: keep the terminal observation and info, then reset the finished sub-envs
        and observe those only (the others keep this step's observation and view)."""
        final_obs = {k: v.copy() for k, v in obs.items()}
        final_info = info
        rows = np.flatnonzero(done)
        for i in rows:
            self._reset_one(int(i))
        fresh_obs, fresh_view = self._observe(rows)
        new_obs = obs                                   # this step's arrays: final_obs holds copies
        for k, v in fresh_obs.items():
            new_obs[k][rows] = v
        new_view = {k: v.copy() for k, v in view.items()}
        for k, v in fresh_view.items():
            new_view[k][rows] = v
        kept = common.Outcome(info["is_success"], info["collision"], info["out_of_workspace"],
                              info["lost_view"]).only(~done)
        new_info = self._info(new_view, {k: np.where(done, 0.0, v) for k, v in info["rewards"].items()
                                         if not k.startswith("_")}, kept)
        new_info["final_obs"], new_info["_final_obs"] = final_obs, done.copy()
        new_info["final_info"], new_info["_final_info"] = final_info, done.copy()
        return new_obs, new_info

    # ------------------------------------------------------------------ batched parts
    def _move_base(self, a: np.ndarray, v_cmd: np.ndarray, omega_cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the bases one control step (the motion model) and return the head's
        (pan joint rate, tilt joint rate), rad/s: the agent's scaled actions, or the batched
        tracker, as :meth:`fovgym.control.tracking.PanTiltTracker.step_rates` with the motion model:
        aimed at the best view from the optical centre at the step's end, the base's turn over
        the step cancelled exactly; for a residual head the agent's scaled actions added to the
        tracker's rates and clipped (:class:`fovgym.envs.head.ResidualHead`)."""
        state = (self._x, self._y, self._yaw, self._v, self._omega)
        if self._head_kind is AgentHead:
            advance_bases(self._motion, state, v_cmd, omega_cmd)
            return a[:, 2] * self._limits[2], a[:, 3] * self._limits[3]
        yaw0 = self._yaw.copy()
        pan0 = wrap_angle(yaw0 + self._pan_joint)
        advance_bases(self._motion, state, v_cmd, omega_cmd)
        target_pan, target_tilt = self._bank.best_view(self._slot, self._x, self._y)   # at the step's end
        turn = wrap_angle(self._yaw - yaw0)
        lo, hi = self._tilt_limits()
        pan_rate = (wrap_angle(wrap_angle(target_pan) - pan0) - turn) / self._dt
        tilt_rate = (np.clip(target_tilt, lo, hi) - self._tilt) / self._dt
        pan_rate = np.clip(pan_rate, -self._limits[2], self._limits[2])
        tilt_rate = np.clip(tilt_rate, -self._limits[3], self._limits[3])
        if self._head_kind.action_dim == 4:                 # residual: the agent corrects the tracker
            pan_rate = np.clip(pan_rate + a[:, 2] * self._limits[2], -self._limits[2], self._limits[2])
            tilt_rate = np.clip(tilt_rate + a[:, 3] * self._limits[3], -self._limits[3], self._limits[3])
        return pan_rate, tilt_rate

    def _tilt_limits(self) -> "tuple[float | np.ndarray, float | np.ndarray]":
        """(lo, hi) tilt limits, rad: the one camera's, or each sub-env's layout's (N,)."""
        if not self._cameras_vary:
            return self.camera.tilt_limits
        cams = self._bank.camera[self._slot]
        return cams[:, CAMERA_FIELDS.index("tilt_lo")], cams[:, CAMERA_FIELDS.index("tilt_hi")]

    def _observe(self, rows: np.ndarray | None = None) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """The batched observation and the per-step quantities behind it (as FovNavEnv._observe),
        of every sub-env or of the sub-envs ``rows`` (an index array; each row's values are
        those of the full observation)."""
        sel = slice(None) if rows is None else rows
        slot, x, y, yaw, tilt = self._slot[sel], self._x[sel], self._y[sel], self._yaw[sel], self._tilt[sel]
        n = len(slot)
        if self._cameras_vary:
            cam = self._bank.cameras(slot)
            mount = self._bank.camera[slot, CAMERA_FIELDS.index("mount_height")]
        else:
            cam, mount = self.camera, np.full(n, self.camera.mount_height)
        pan = wrap_angle(yaw + self._pan_joint[sel])
        centre = np.stack([x, y, mount], axis=1)
        uv = project(cam, self._bank.points[slot], centre, pan, tilt)                 # (N, P, 2)
        if self._camera_model:                                  # margins over the detectable points
            seen = self._bank.detectable(slot, x, y)
            margins = np.stack(camera_margins(cam, uv, over=seen), axis=1)
        else:                                                   # padded points repeat a real one
            seen = self._bank.point_valid[slot]
            margins = np.stack(camera_margins(cam, uv), axis=1)
        in_view = in_image(cam, uv) & seen
        visible, cost = common.view_summary(margins, in_view, self._bank.point_count[slot])

        state, distance = common.state_vector(self._goal[sel], x, y, yaw, self._v[sel], self._omega[sel], pan,
                                              tilt, margins, visible, cam, self.single_observation_space["state"])
        obs = {"state": state}
        inside, sdf, ddx, ddy = self._bank.region_at(slot, x, y)
        rna_obs = self.config.observation.rna
        if rna_obs.raster:
            obs["rna"] = self._bank.raster(slot, x, y, yaw,
                                           np.empty((n, self._offsets.shape[0] * self._offsets.shape[1]), np.float32))
        if rna_obs.sdf:
            obs["rna_sdf"] = common.rna_sdf_channel(sdf, ddx, ddy, yaw)
        obs_cfg = self.config.observation
        if obs_cfg.scan is not None:
            obs["scan"] = scan(x, y, yaw, self._bank.segments[slot], self._bank.segment_valid[slot], self._workspace,
                               self._beams, obs_cfg.scan.max_range)
        if obs_cfg.camera:
            columns = [CAMERA_FIELDS.index(k) for k in common.CAMERA_CHANNEL]
            obs["camera"] = common.camera_channel(*self._bank.camera[slot][:, columns].T)
        view = {"margins": margins, "visible_fraction": visible, "visible": in_view, "in_rna": inside,
                "distance": distance, "cost": cost, "pan": pan, "centre": centre}
        return obs, view

    def _info(self, view: Mapping[str, np.ndarray], rewards: Mapping[str, np.ndarray],
              outcome: common.Outcome) -> dict[str, Any]:
        """The single env's info keys as (N, ...) arrays (:func:`fovgym.envs.common.info_dict`),
        each with gymnasium's ``_key`` mask."""
        info = common.info_dict(np.stack([self._x, self._y, self._yaw], axis=1),
                                np.stack([view["pan"], self._tilt], axis=1), view["margins"], view["visible"],
                                view["visible_fraction"], view["in_rna"], view["cost"], rewards, outcome,
                                self._goal.copy(), view["centre"])
        mask = _ALL_TRUE.setdefault(self.num_envs, np.ones(self.num_envs, dtype=bool))
        info["rewards"].update({f"_{k}": mask for k in list(info["rewards"])})
        info.update({f"_{k}": mask for k in list(info)})
        return info


def _read_only(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view


class FovNavPanTiltVectorEnv(FovNavVectorEnv):
    """Batched ``fovgym/FovNavPanTilt-v0``: actions (v, omega, pan rate, tilt rate) per sub-env."""

    variant = EnvVariant(FOVNAV_PANTILT_ID, head_actions=True)
    head_control = AgentHead


class FovNavRandomVectorEnv(FovNavVectorEnv):
    """Batched ``fovgym/FovNavRandom-v0``: a random layout each reset, from the same pool."""

    variant = EnvVariant(FOVNAV_RANDOM_ID, random_layout=True)

    def __init__(self, num_envs: int = 1, scenario: str = RANDOM, config: Mapping[str, Any] | None = None,
                 max_episode_steps: int | None = MAX_EPISODE_STEPS,
                 autoreset_mode: "AutoresetMode | str" = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None) -> None:
        super().__init__(num_envs, scenario, config, max_episode_steps, autoreset_mode, render_mode)


class FovNavV1VectorEnv(FovNavVectorEnv):
    """Batched ``fovgym/FovNav-v1`` (the camera model)."""

    variant = EnvVariant(FOVNAV_V1_ID, version=1)


class FovNavPanTiltV1VectorEnv(FovNavPanTiltVectorEnv):
    """Batched ``fovgym/FovNavPanTilt-v1`` (the camera model)."""

    variant = EnvVariant(FOVNAV_PANTILT_V1_ID, head_actions=True, version=1)


class FovNavRandomV1VectorEnv(FovNavRandomVectorEnv):
    """Batched ``fovgym/FovNavRandom-v1`` (the camera model, boxes and plates inside the workspace)."""

    variant = EnvVariant(FOVNAV_RANDOM_V1_ID, random_layout=True, version=1)


class FovNavV2VectorEnv(FovNavVectorEnv):
    """Batched ``fovgym/FovNav-v2`` (the camera model, the range scan computed exactly)."""

    variant = EnvVariant(FOVNAV_V2_ID, version=2)


class FovNavPanTiltV2VectorEnv(FovNavPanTiltVectorEnv):
    """Batched ``fovgym/FovNavPanTilt-v2``."""

    variant = EnvVariant(FOVNAV_PANTILT_V2_ID, head_actions=True, version=2)


class FovNavRandomV2VectorEnv(FovNavRandomVectorEnv):
    """Batched ``fovgym/FovNavRandom-v2`` (a camera per layout: each sub-env projects with its own)."""

    variant = EnvVariant(FOVNAV_RANDOM_V2_ID, random_layout=True, version=2)
