"""Who drives the pan-tilt head: the best-view tracker or the agent.

A :class:`HeadControl` fixes the env's action size, the head rates of each step and the
head pose at the start of an episode. ``fovgym/FovNav-v0`` and ``FovNavRandom-v0`` use
:class:`TrackerHead`, ``fovgym/FovNavPanTilt-v0`` uses :class:`AgentHead`; a new way of
driving the head is one more small subclass. Angles in rad (world pan psi, tilt tau),
rates in rad/s (pan joint rate relative to the base, tilt joint rate).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from fovgym.control.tracking import BestViewField, PanTiltTracker
from fovgym.core.angles import wrap_angle
from fovgym.geometry.scenario import Scenario
from fovgym.geometry.visibility import best_view
from fovgym.sim.config import WorldConfig
from fovgym.sim.motion import MotionConfig

if TYPE_CHECKING:                                   # a type only: no PyBullet import here
    from fovgym.sim.world import RobotState

RANDOM_FIELD_RESOLUTION = 0.2
"""Grid step of the best-view field on random layouts, m (0.1 m on fixed scenarios): a
6 m x 6 m layout costs ~0.3 s instead of ~1.2 s."""


def layout_field(scenario: Scenario, random_layout: bool, pooled: bool) -> BestViewField:
    """The layout's best-view field: cached for fixed scenarios and pooled random layouts,
    computed afresh (not cached) for one-off random layouts."""
    if not random_layout:
        return BestViewField.for_scenario(scenario)
    if pooled:
        return BestViewField.for_scenario(scenario, RANDOM_FIELD_RESOLUTION)
    return BestViewField.compute(scenario, RANDOM_FIELD_RESOLUTION)


class HeadControl:
    """Base: the head part of an env. ``bind`` is called whenever the layout changes."""

    action_dim = 2
    """Actions the agent gives: (v, omega), plus whatever the head part adds."""

    def bind(self, scenario: Scenario, world: WorldConfig, random_layout: bool, pooled: bool) -> None:
        raise NotImplementedError

    @property
    def tracker(self) -> PanTiltTracker | None:
        """The best-view tracker driving the head (None when the agent drives it)."""
        return None

    def start_view(self, scenario: Scenario, x: float, y: float) -> tuple[float, float]:
        """(world pan in (-pi, pi], tilt within the tilt limits) at the episode's start (x, y) m."""
        raise NotImplementedError

    def rates(self, before: "RobotState", action: Sequence[float], v: float, omega: float,
              dt: float) -> tuple[float, float]:
        """(pan joint rate, tilt joint rate) for the step about to start from ``before``
        under the base command (v m/s, omega rad/s); ``action`` is the clipped env action."""
        raise NotImplementedError


class TrackerHead(HeadControl):
    """The head follows the best-view tracker (the paper's premise) within its speed limits."""

    def __init__(self) -> None:
        self._tracker: PanTiltTracker | None = None
        self._centre = np.zeros(3)

    def bind(self, scenario: Scenario, world: WorldConfig, random_layout: bool, pooled: bool) -> None:
        field = layout_field(scenario, random_layout, pooled)
        self._tracker = PanTiltTracker(scenario.camera, scenario.feature_points(), world.max_pan_rate,
                                       world.max_tilt_rate, refresh_distance=0.0,
                                       view=lambda c: field.target(c[0], c[1]),
                                       motion=MotionConfig.from_world_config(world))
        self._centre[2] = scenario.camera.mount_height

    @property
    def tracker(self) -> PanTiltTracker | None:
        return self._tracker

    def start_view(self, scenario: Scenario, x: float, y: float) -> tuple[float, float]:
        self._tracker.reset()
        self._centre[0], self._centre[1] = x, y
        return self._tracker.target(self._centre)

    def rates(self, before: "RobotState", action: Sequence[float], v: float, omega: float,
              dt: float) -> tuple[float, float]:
        return self._tracker.step_rates(before, v, omega, dt)


class AgentHead(HeadControl):
    """The agent drives the head: action[2], action[3] in [-1, 1] times the joint speed
    limits (the config's ``action`` section); the head starts at the best view."""

    action_dim = 4

    def __init__(self) -> None:
        self._start_field: BestViewField | None = None
        self._limits = (0.0, 0.0)

    def bind(self, scenario: Scenario, world: WorldConfig, random_layout: bool, pooled: bool) -> None:
        # the start view needs one best view per episode: the scenario's cached field, or one
        # best_view call on a random layout
        self._start_field = None if random_layout else BestViewField.for_scenario(scenario)
        self._limits = (world.max_pan_rate, world.max_tilt_rate)

    def start_view(self, scenario: Scenario, x: float, y: float) -> tuple[float, float]:
        if self._start_field is not None:
            pan, tilt = self._start_field.target(x, y)
        else:
            centre = np.array([[x, y, scenario.camera.mount_height]])
            bv = best_view(scenario.camera, scenario.feature_points(), centre)
            pan, tilt = float(bv.pan[0]), float(bv.tilt[0])
        lo, hi = scenario.camera.tilt_limits
        return wrap_angle(pan), min(max(tilt, lo), hi)

    def rates(self, before: "RobotState", action: Sequence[float], v: float, omega: float,
              dt: float) -> tuple[float, float]:
        return action[2] * self._limits[0], action[3] * self._limits[1]


class ResidualHead(TrackerHead):
    """The agent corrects the tracker: action[2], action[3] in [-1, 1] times the joint speed
    limits are added to the tracker's (pan joint rate, tilt rate), and the sum is clipped to
    the limits. A zero head action is the tracker's behaviour, so a policy starts from it and
    learns only where the tracker falls short (config ``action.head: residual``)."""

    action_dim = 4

    def bind(self, scenario: Scenario, world: WorldConfig, random_layout: bool, pooled: bool) -> None:
        super().bind(scenario, world, random_layout, pooled)
        self._limits = (world.max_pan_rate, world.max_tilt_rate)

    def rates(self, before: "RobotState", action: Sequence[float], v: float, omega: float,
              dt: float) -> tuple[float, float]:
        pan, tilt = super().rates(before, action, v, omega, dt)
        lp, lt = self._limits
        return (min(max(pan + action[2] * lp, -lp), lp), min(max(tilt + action[3] * lt, -lt), lt))


HEAD_CONTROLS: dict[str, type[HeadControl]] = {"agent": AgentHead, "residual": ResidualHead}
"""The ``action.head`` choices of the envs whose agent commands the head (FovNavPanTilt-v*)."""


def head_control_for(default: type[HeadControl], mode: "str | None") -> type[HeadControl]:
    """The head part of an env: ``default`` (its id's), or the ``action.head`` choice ``mode``
    of an env whose agent commands the head."""
    return default if mode is None else HEAD_CONTROLS[mode]
