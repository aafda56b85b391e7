"""Env adapters: the RNA-guided planner and the straight-line baseline as env policies.

Both take the *unwrapped* FovNav env (``env.unwrapped``) and turn an observation into an
env action with :meth:`act`. They read the robot pose from the env's PyBullet world
(``env.world.state()``, world frame, m and rad), not from the observation, so they work
with every observation setting (``observation.rna: none`` included).

Actions are the env's normalised ones: ``(v / max_linear_speed, omega / max_yaw_rate)``
in [-1, 1], the limits taken from the env's world config. When the env's action space
has shape (4,) (``FovNavPanTilt-v0``: the head is commanded by the agent) the planners
append ``(pan joint rate / max_pan_rate, tilt rate / max_tilt_rate)`` from a
:class:`~fovgym.control.tracking.PanTiltTracker` aimed at the best view.

Episode detection. The planners plan on every new episode without a call from the user:
before each action they compare the world's clock (``RobotState.time``, s since the last
``World.reset``) and the robot pose with what they saw on the previous call. A new
episode has begun when the world object changed (the env rebuilt it), when its clock went
backwards (a reset after some steps), or when the clock did not advance but the pose
moved (a reset without any step in between). A reset that lands exactly on the last
pose without a step in between goes unnoticed, which is harmless: the plan from that
pose is the same. :meth:`reset` forces a new plan explicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping

import numpy as np
import shapely

from fovgym.control.follower import PurePursuit, PursuitConfig
from fovgym.control.paths import FreeSpace, NoPathError, PathConfig, PathPlan
from fovgym.control.tracking import PanTiltTracker
from fovgym.core.deprecation import renamed
from fovgym.core.errors import ConfigError
from fovgym.core.schema import Section, read_dataclass
from fovgym.geometry.detection import VisibilityModel, detectable, parse_model
from fovgym.geometry.rna.region import RNARegion
from fovgym.geometry.scenario import Marker, Obstacle, Scenario
from fovgym.geometry.scenario import plate_footprint as marker_footprint
from fovgym.geometry.visibility import best_view
from fovgym.planners.contact_guard import ContactGuard, ContactGuardConfig
from fovgym.sim.motion import MotionConfig
from fovgym.sim.world import RobotState

HEAD_ACTION_DIM = 4
"""Action size of envs whose head is commanded by the agent: (v, omega, pan rate, tilt rate)."""


@dataclass(frozen=True)
class RNAPlannerConfig:
    """Tuning of :class:`RNAPlanner`.

    Attributes:
        safety_margin: RNA is inflated by this much before planning, m.
        robot_radius: obstacles are inflated and the workspace shrunk by this much, m.
        robot_height: a marker plate whose lowest point is below this height (m above
            the ground) blocks the robot (the world gives plates collision boxes), so its
            ground footprint is planned around as an obstacle; higher ones are passed under.
        lookahead: pure-pursuit lookahead distance along the path, m.
        avoid_behind_markers: plan in front of the (near-vertical) markers: the half-plane
            behind each marker plane is added to RNA for planning (see :func:`behind_marker`);
            only for a FOV-model region (v0 ids): the camera model's region holds the back of
            every plate already.
        goal_fraction: the follower stops within this fraction of the scenario's goal
            tolerance (the env counts success at the full tolerance), in (0, 1].
        path: technical settings of the visibility-graph planner.
        pursuit: technical settings of the path follower.
        guard: the contact guard on the follower's commands (:mod:`fovgym.planners.contact_guard`).
    """

    safety_margin: float = 0.15
    robot_radius: float = 0.3
    robot_height: float = 0.5
    lookahead: float = 0.3
    goal_fraction: float = 0.5
    avoid_behind_markers: bool = True
    path: PathConfig = field(default_factory=PathConfig)
    pursuit: PursuitConfig = field(default_factory=PursuitConfig)
    guard: ContactGuardConfig = field(default_factory=ContactGuardConfig)

    def __post_init__(self) -> None:
        def fail(name: str, problem: str) -> None:
            raise ConfigError("RNAPlannerConfig", name, problem)

        for name in ("safety_margin", "robot_radius", "robot_height"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                fail(name, f"expected a finite value >= 0 m, got {value!r}")
        if not (math.isfinite(self.lookahead) and self.lookahead > 0):
            fail("lookahead", f"expected a finite value > 0 m, got {self.lookahead!r}")
        if not 0 < self.goal_fraction <= 1:
            fail("goal_fraction", f"expected a value in (0, 1], got {self.goal_fraction!r}")

    def with_overrides(self, values: Mapping[str, Any] | None,
                       source: str = "RNAPlannerConfig") -> "RNAPlannerConfig":
        """A copy with the keys of ``values`` (a plain dict, e.g. from YAML) read by the one
        config reader (:func:`fovgym.core.schema.read_dataclass`); an unknown key is a
        :class:`~fovgym.core.errors.ConfigError` naming the allowed ones."""
        return read_dataclass(Section(dict(values or {}), source, error=ConfigError), self)


def _has(obj: Any, attr: str) -> bool:
    """Whether ``obj`` has ``attr`` (a property that is not ready yet, such as the world of a
    random-layout env before its first reset, counts)."""
    if hasattr(type(obj), attr):
        return True
    try:
        getattr(obj, attr)
    except AttributeError:
        return False
    except RuntimeError:
        return True
    return True


class EnvPlanner:
    """Base of the env adapters: episode detection, action scaling and the head command.

    Args:
        env: the unwrapped FovNav env (a wrapped env is unwrapped here).

    Subclasses implement :meth:`_plan` (called on each new episode with the start state)
    and :meth:`_drive` (``(v m/s, omega rad/s)`` for the current state).
    """

    name = "planner"

    def __init__(self, env: Any) -> None:
        self.env = getattr(env, "unwrapped", env)
        for attr in ("world", "scenario", "region", "config", "action_space"):
            if not _has(self.env, attr):
                raise TypeError(f"{type(self).__name__}: expected a FovNav env (with .{attr}), "
                                f"got {type(self.env).__name__}")
        shape = tuple(self.env.action_space.shape)
        if shape not in ((2,), (HEAD_ACTION_DIM,)):
            raise ValueError(f"{type(self).__name__}: expected an action space of shape (2,) or "
                             f"({HEAD_ACTION_DIM},), got {shape}")
        self.commands_head = shape == (HEAD_ACTION_DIM,)
        self._planned = False
        self._tracker: PanTiltTracker | None = None
        self._tracker_scenario: Any = None
        self.episodes = 0
        """Number of episodes planned so far."""

    # ------------------------------------------------------------------ API
    def reset(self) -> None:
        """Start a new episode: call after each ``env.reset()``; the next :meth:`act` plans
        from the robot's start (a new planner plans on its first :meth:`act`)."""
        self._planned = False

    def act(self, obs: Any = None) -> np.ndarray:
        """The env action (float32 in [-1, 1]) for the current state; ``obs`` is not needed
        (the pose comes from the env's world) and accepted for the usual policy signature."""
        state = self.env.world.state()
        if not self._planned:
            self._start_episode(state)
            self._planned = True
        v, omega = self._drive(state)
        limits = self._limits
        action = [v / limits.max_linear_speed, omega / limits.max_yaw_rate]
        if self.commands_head:
            action.extend(self._head(state, v, omega))
        return np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0)

    __call__ = act

    # ------------------------------------------------------------------ helpers
    @property
    def _limits(self):
        return self.env.config.world_config()

    def _start_episode(self, state: RobotState) -> None:
        self.episodes += 1
        scenario = self.env.scenario
        if self.commands_head and self._tracker_scenario is not scenario:
            limits = self._limits
            self._tracker = PanTiltTracker.for_scenario(scenario, limits.max_pan_rate, limits.max_tilt_rate,
                                                        motion=MotionConfig.from_world_config(limits))
            self._tracker_scenario = scenario
        if self._tracker is not None:
            self._tracker.reset()
        self._plan(state)

    def _head(self, state: RobotState, v: float, omega: float) -> list[float]:
        """Normalised (pan joint rate, tilt rate) towards the best view from the optical centre
        expected half-way through the next step (the env's auto mode does the same)."""
        limits = self._limits
        pan_rate, tilt_rate = self._tracker.step_rates(state, v, omega, limits.control_dt)
        return [pan_rate / limits.max_pan_rate, tilt_rate / limits.max_tilt_rate]

    def _plan(self, state: RobotState) -> None:
        raise NotImplementedError

    def _drive(self, state: RobotState) -> tuple[float, float]:
        raise NotImplementedError


class RNAPlanner(EnvPlanner):
    """Shortest path around the env's RNA (inflated by ``safety_margin``) tracked by pure pursuit.

    On each new episode it plans from the robot's actual start (x, y) to the scenario's
    goal on the env's own region (``env.region``: exact or analytic, whatever the env's
    ``rna.method`` says), inside the workspace and around the obstacles, then follows the
    path within the robot's speed limits. A start or goal in the inflation zone is joined
    to the free space by its shortest way out (see :mod:`fovgym.control.paths`). A contact
    guard (:mod:`fovgym.planners.contact_guard`) replaces a follower command that would swing
    the chassis into a box; from then on the episode's follower tracks the path tightly.

    Args:
        env: the FovNav env (wrapped or not).
        settings: see :class:`RNAPlannerConfig`; keyword overrides of its scalar
            fields (``safety_margin=0.2``) are accepted too.
        region: plan on this region instead of the env's (e.g. the analytic one while
            the env measures the exact one).

    Raises (from :meth:`act`, at the start of an episode):
        NoPathError: when no path exists; the message says why (start or goal enclosed,
            inside an obstacle, start and goal disconnected).
    """

    name = "rna_planner"

    def __init__(self, env: Any, settings: RNAPlannerConfig | None = None, *,
                 region: RNARegion | None = None, **overrides: float) -> None:
        super().__init__(env)
        base = settings if settings is not None else RNAPlannerConfig()
        self.settings = base.with_overrides(overrides) if overrides else base
        self._fixed_region = region
        self._space: FreeSpace | None = None
        self._space_key: tuple[int, int] | None = None
        self.plan: PathPlan | None = None
        """The current episode's plan (waypoints, length, connectors, notes)."""
        self.follower: PurePursuit | None = None
        self.guard: ContactGuard | None = None
        """The current layout's contact guard (rebuilt when the scenario changes)."""
        self._guard_scenario: Scenario | None = None

    @property
    def region(self) -> RNARegion:
        """The region planned around."""
        return self._fixed_region if self._fixed_region is not None else self.env.region

    @property
    def path(self) -> np.ndarray | None:
        """(K, 2) waypoints of the current plan, world m (None before the first action)."""
        return None if self.plan is None else self.plan.points

    def free_space(self) -> FreeSpace:
        """The free space of the current layout (rebuilt when the scenario or region changes)."""
        region, scenario = self.region, self.env.scenario
        key = (id(region), id(scenario))
        if self._space is None or key != self._space_key:
            self._space = planner_free_space(scenario, region, self.settings)
            self._space_key = key
            self._space_refs = (region, scenario)       # keep them alive so ids stay unique
        return self._space

    @staticmethod
    def plan_for(scenario: Scenario, region: RNARegion, settings: "RNAPlannerConfig | None" = None) -> PathPlan:
        """The plan this planner makes from ``scenario``'s start to its goal around ``region``
        (no env needed: for figures and layout checks). Raises :class:`NoPathError`."""
        check_goal_in_view(scenario, region.model)
        return planner_free_space(scenario, region, settings or RNAPlannerConfig()).plan(
            scenario.start[:2], scenario.goal)

    def _plan(self, state: RobotState) -> None:
        scenario = self.env.scenario
        check_goal_in_view(scenario, self.region.model)
        self.plan = self.free_space().plan((state.x, state.y), scenario.goal)
        limits = self._limits
        self.follower = PurePursuit(self.plan.points, limits.max_linear_speed, limits.max_yaw_rate,
                                    lookahead=self.settings.lookahead,
                                    goal_tolerance=self.settings.goal_fraction * scenario.goal_tolerance,
                                    settings=self.settings.pursuit)
        if self.guard is None or self._guard_scenario is not scenario:
            self.guard = ContactGuard(scenario, limits, self.settings.guard)
            self._guard_scenario = scenario

    def _drive(self, state: RobotState) -> tuple[float, float]:
        v, omega = self.follower.command(state.x, state.y, state.yaw)
        if self.follower.done:
            return v, omega
        before = self.guard.interventions
        v, omega = self.guard.command(state, v, omega, self.follower.target)
        if self.guard.interventions > before and self.follower.settings is not CAREFUL_PURSUIT:
            # close to a box: from now on track the path tightly (turn on the spot, short lookahead)
            self.follower.settings, self.follower.lookahead = CAREFUL_PURSUIT, CAREFUL_LOOKAHEAD
        return v, omega


def planner_free_space(scenario: Scenario, region: RNARegion, settings: RNAPlannerConfig) -> FreeSpace:
    """The free space the RNA planner plans in: ``region`` inflated (plus, for a FOV-model
    region, the half-planes behind the markers), the obstacles and the low marker plates."""
    blocked = with_marker_obstacles(scenario, settings.robot_height)
    # the camera model's region already holds the back of every plate (and more)
    behind = settings.avoid_behind_markers and region.model == VisibilityModel.FOV.value
    planned = with_behind_markers(region, scenario) if behind else region
    return FreeSpace.build(blocked, planned, settings.safety_margin, settings.robot_radius, settings.path)


def check_goal_in_view(scenario: Scenario, model: "VisibilityModel | str" = VisibilityModel.FOV) -> None:
    """Raise NoPathError when the goal lies inside the true RNA (no pan/tilt keeps every
    feature point in view there; decided by one exact best-view evaluation, whatever region
    the planner plans with) or, under the camera model, where a feature point is
    undetectable. A goal inside the planner's safety inflation, or inside the paper's
    analytic region only, is fine: paper_sim's goal is 0.139 m from the exact RNA and 0.2 m
    inside the analytic one, and every step there stays in view."""
    gx, gy = scenario.goal
    centre = np.array([[gx, gy, scenario.camera.mount_height]])
    bv = best_view(scenario.camera, scenario.feature_points(), centre)
    if not bv.feasible[0]:
        raise NoPathError(f"the goal ({gx:.3f}, {gy:.3f}) lies inside RNA: the best pan/tilt there leaves a "
                          f"feature point {-bv.margin[0]:.1f} px outside the image, so the episode cannot end "
                          "with every point in view; move the goal out of RNA")
    if parse_model(model) is VisibilityModel.CAMERA:
        seen = detectable(scenario, centre)[0]
        if not seen.all():
            raise NoPathError(f"the goal ({gx:.3f}, {gy:.3f}) lies inside RNA under the camera model: feature "
                              f"points {np.flatnonzero(~seen).tolist()} cannot be detected from there; move the goal")


def behind_marker(marker: Marker, reach: float) -> Obstacle | None:
    """A box covering the ground half-plane behind ``marker``'s plane (out to ``reach`` m), or
    None for a marker whose normal is closer to vertical than to horizontal.

    From behind, a marker's face cannot be seen, although the pinhole geometry (and so the
    exact region) would count its points as in view; the paper's analytic region does not
    cover that side at all.
    """
    n_xy = np.asarray(marker.normal[:2], dtype=np.float64) / np.linalg.norm(marker.normal)
    if np.linalg.norm(n_xy) < math.sqrt(0.5):
        return None
    n_xy = n_xy / np.linalg.norm(n_xy)
    centre = marker.center[:2] - 0.5 * reach * n_xy
    return Obstacle(center=np.asarray(centre, dtype=np.float64), size=np.array([reach, 2.0 * reach]),
                    yaw=math.atan2(n_xy[1], n_xy[0]), height=1.0)


def with_marker_obstacles(scenario: Scenario, robot_height: float) -> Scenario:
    """``scenario`` with the footprints of the marker plates that reach below
    ``robot_height`` (m) added to its obstacles (for planning only)."""
    extra = [marker_footprint(m) for m in scenario.markers if float(m.corners()[:, 2].min()) < robot_height]
    if not extra:
        return scenario
    return replace(scenario, obstacles=tuple(scenario.obstacles) + tuple(extra))


def with_behind_markers(region: RNARegion, scenario: Scenario) -> RNARegion:
    """``region`` with the half-planes behind the scenario's markers added to its RNA (for
    planning only). They are a soft region like RNA, not obstacles: a random start or goal
    may lie there, and the planner then leaves (enters) it by the shortest way."""
    xmin, ymin, xmax, ymax = scenario.workspace
    reach = 2.0 * math.hypot(xmax - xmin, ymax - ymin) + 2.0
    boxes = [shapely.Polygon(b.footprint()) for b in (behind_marker(m, reach) for m in scenario.markers)
             if b is not None]
    if not boxes:
        return region
    ws = shapely.box(xmin, ymin, xmax, ymax)
    rna = shapely.union_all([region.rna, *boxes]).intersection(ws)
    return RNARegion(rna=rna, rnh=region.rnh, rnv=region.rnv, workspace=region.workspace,
                     method=f"{region.method}+behind_markers")


CAREFUL_PURSUIT = PursuitConfig(turn_in_place_angle=0.3, resume_angle=0.1)
"""The follower's tuning after the contact guard stepped in once in an episode."""
CAREFUL_LOOKAHEAD = 0.15
"""m, the follower's lookahead after the contact guard stepped in once in an episode."""
STRAIGHT_PURSUIT = PursuitConfig(turn_in_place_angle=0.15, resume_angle=0.05)
"""Follower settings of the straight line: turn in place until facing the goal, then drive."""


class StraightLinePlanner(EnvPlanner):
    """The paper's comparison: turn in place towards the goal, then drive straight to it.

    Args:
        env: the FovNav env (wrapped or not).
        goal_fraction: stop within this fraction of the scenario's goal tolerance.
    """

    name = "straight"

    def __init__(self, env: Any, goal_fraction: float = 0.5) -> None:
        super().__init__(env)
        if not 0 < goal_fraction <= 1:
            raise ValueError(f"goal_fraction: expected a value in (0, 1], got {goal_fraction!r}")
        self.goal_fraction = float(goal_fraction)
        self.path: np.ndarray | None = None
        """(2, 2) start and goal of the current episode, world m."""
        self.follower: PurePursuit | None = None

    def _plan(self, state: RobotState) -> None:
        scenario = self.env.scenario
        self.path = np.array([[state.x, state.y], list(scenario.goal)], dtype=np.float64)
        limits = self._limits
        self.follower = PurePursuit(self.path, limits.max_linear_speed, limits.max_yaw_rate, lookahead=0.3,
                                    goal_tolerance=self.goal_fraction * scenario.goal_tolerance,
                                    settings=STRAIGHT_PURSUIT)

    def _drive(self, state: RobotState) -> tuple[float, float]:
        return self.follower.command(state.x, state.y, state.yaw)


PLANNERS: dict[str, Callable[..., EnvPlanner]] = {
    RNAPlanner.name: RNAPlanner,
    StraightLinePlanner.name: StraightLinePlanner,
}
"""Planner policies by name (the names ``fovgym eval`` accepts)."""


def make_planner(name: str, env: Any, **kwargs: Any) -> EnvPlanner:
    """The planner called ``name`` (see :data:`PLANNERS`) for ``env``."""
    try:
        factory = PLANNERS[name]
    except KeyError:
        raise ValueError(f"unknown planner {name!r}; expected one of {sorted(PLANNERS)}") from None
    return factory(env, **kwargs)


__all__ = ["EnvPlanner", "NoPathError", "PLANNERS", "RNAPlanner", "RNAPlannerConfig", "StraightLinePlanner",
           "make_planner"]

__getattr__ = renamed(__name__, {'RNAPlannerSettings': 'RNAPlannerConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
