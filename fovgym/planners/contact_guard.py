"""A contact guard for the planners' base commands: keep the commanded motion clear of the
obstacles when the path follower alone would touch one.

The RNA planner's paths keep ``robot_radius`` (0.3 m) from every box, but the chassis reaches
0.41 m from the reference point (:attr:`fovgym.envs.contact.RobotFootprint.reach`): a turn on
the spot next to a box, or a corner cut by pure pursuit, can swing the rear or a wheel into
it. The guard predicts each candidate command in the motion model
(:func:`fovgym.sim.motion.step_base`): the command held for ``hold_steps`` control steps, then
braking to rest, the footprint tested against the obstacles grown by ``clearance`` as the env
tests contact (:func:`fovgym.envs.contact.touching`). The follower's command passes unchanged
when its prediction is clear; otherwise the clear candidate that ends nearest the follower's
target point wins (with none clear, the one that touches latest). World frame, m, rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fovgym.envs.contact import RobotFootprint, obstacle_rectangles, touching
from fovgym.layouts.generator import BoxFootprints
from fovgym.sim.motion import MotionConfig, step_base

_SLACK = 0.05
"""m added to the distance beyond which no prediction can touch a box (the motion model's
speeds never exceed the limits)."""

if TYPE_CHECKING:
    from fovgym.geometry.scenario import Scenario
    from fovgym.sim.config import WorldConfig
    from fovgym.sim.world import RobotState


@dataclass(frozen=True)
class ContactGuardConfig:
    """Tuning of :class:`ContactGuard`.

    Attributes:
        clearance: every obstacle is grown by this on each side for the prediction, m. The
            default 0 tests contact as the env does; 1-3 cm made the guard step in on the
            shipped scenes where the follower alone never touches a box.
        hold_steps: control steps a candidate command is held before braking.
        brake_steps: control steps of braking to rest after it (enough to stop from full
            speed).
        check_dt: the prediction is tested for contact every this many s (a whole multiple of
            the physics step).
        speeds: candidate forward speeds, fractions of ``max_linear_speed`` (negative: back).
        yaw_rates: number of candidate yaw rates, evenly spaced over +-``max_yaw_rate``.
    """

    clearance: float = 0.0
    hold_steps: int = 1
    brake_steps: int = 4
    check_dt: float = 0.05
    speeds: tuple[float, ...] = (-0.3, 0.0, 0.25, 0.5, 0.75, 1.0)
    yaw_rates: int = 9

    def __post_init__(self) -> None:
        if not (math.isfinite(self.clearance) and self.clearance >= 0):
            raise ValueError(f"ContactGuardConfig.clearance: expected a finite value >= 0 m, got {self.clearance!r}")
        for name in ("hold_steps", "brake_steps", "yaw_rates"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"ContactGuardConfig.{name}: expected an integer >= 1, got {getattr(self, name)!r}")
        if not all(-1.0 <= s <= 1.0 for s in self.speeds) or not self.speeds:
            raise ValueError(f"ContactGuardConfig.speeds: expected fractions in [-1, 1], got {self.speeds!r}")


class ContactGuard:
    """Contact-free base commands in one scenario.

    Args:
        scenario: the layout (its boxes and the plates that reach the chassis or the mast).
        world: the robot's limits and physics rate.
        settings: see :class:`ContactGuardConfig`.
    """

    def __init__(self, scenario: "Scenario", world: "WorldConfig",
                 settings: ContactGuardConfig = ContactGuardConfig()) -> None:
        self.settings = settings
        self.motion = MotionConfig.from_world_config(world)
        self.robot = RobotFootprint.of(world)
        rects, parts = obstacle_rectangles(scenario, world)
        rects = rects.copy()
        rects[:, 2:4] += settings.clearance
        self._rects, self._parts = rects, parts
        per_step = max(1, round(self.motion.control_dt / settings.check_dt))
        self._dt = self.motion.control_dt / per_step
        self.checks = per_step * (settings.hold_steps + settings.brake_steps)
        """Contact checks per prediction."""
        self._hold_checks = per_step * settings.hold_steps
        v = np.asarray(settings.speeds, dtype=np.float64) * self.motion.max_linear_speed
        w = np.linspace(-1.0, 1.0, settings.yaw_rates) * self.motion.max_yaw_rate
        self._candidates = np.stack(np.meshgrid(v, w, indexing="ij"), axis=-1).reshape(-1, 2)
        # no part of the robot can reach a box within a prediction from farther than this
        horizon = (settings.hold_steps + settings.brake_steps) * self.motion.control_dt
        self._reach = self.motion.max_linear_speed * horizon + self.robot.reach + _SLACK
        self._boxes = BoxFootprints(centres=rects[:, :2].copy(), halves=rects[:, 2:4].copy(),
                                    axes=np.stack([np.cos(rects[:, 4]), np.sin(rects[:, 4])], axis=1))
        self.interventions = 0
        """Commands replaced so far."""

    def clear(self, state: "RobotState", commands: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each (v m/s, omega rad/s) command of ``commands`` (C, 2), held then braked: (C,) int
        the number of contact checks it passes before touching a grown obstacle (the pose
        now is not checked: nothing changes it), ``checks`` when clear throughout; and (C, 2)
        the position where the hold ends, world m."""
        c = len(commands)
        x, y, yaw = np.full(c, state.x), np.full(c, state.y), np.full(c, state.yaw)
        v, omega = np.full(c, state.v), np.full(c, state.omega)
        valid = np.ones((c, len(self._rects)), dtype=bool)
        rects = np.broadcast_to(self._rects, (c, *self._rects.shape))
        parts = np.broadcast_to(self._parts, (c, len(self._parts)))
        passed = np.full(c, self.checks)
        end = np.empty((c, 2))
        for k in range(self.checks):
            if k == self._hold_checks:
                end[:, 0], end[:, 1] = x, y
            held = k < self._hold_checks
            vc, oc = (commands[:, 0], commands[:, 1]) if held else (0.0, 0.0)
            x, y, yaw, v, omega = step_base(self.motion, x, y, yaw, v, omega, vc, oc, dt=self._dt)
            hit = touching(x, y, yaw, self.robot, rects, parts, valid)
            passed[hit & (passed == self.checks)] = k
        return passed, end

    def command(self, state: "RobotState", v: float, omega: float, target: np.ndarray) -> tuple[float, float]:
        """``(v, omega)`` if its prediction is clear; else the clear candidate whose hold ends
        nearest ``target`` (x, y) m (ties: the smaller change of command; standing still only
        when nothing else is clear); with no clear candidate, the one that touches latest."""
        if self._boxes.clear_of(np.array([[state.x, state.y]]), self._reach)[0]:
            return v, omega                                # every box beyond any prediction's reach
        nominal = np.array([[v, omega]])
        passed, _ = self.clear(state, nominal)
        if passed[0] == self.checks:
            return v, omega
        self.interventions += 1
        passed, end = self.clear(state, self._candidates)
        distance = np.hypot(*(end - np.asarray(target, dtype=np.float64)).T)
        change = np.hypot(*((self._candidates - nominal) / [self.motion.max_linear_speed,
                                                               self.motion.max_yaw_rate]).T)
        best_passed = passed == passed.max()
        still = (self._candidates[:, 0] == 0.0) & (self._candidates[:, 1] == 0.0)
        if (best_passed & ~still).any():
            best_passed &= ~still                          # standing still never gets anywhere
        score = np.where(best_passed, distance + 1e-3 * change, np.inf)
        best = self._candidates[int(np.argmin(score))]
        return float(best[0]), float(best[1])
