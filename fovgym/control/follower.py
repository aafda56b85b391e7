"""Unicycle path follower: pure pursuit with speed limits, corner and goal slow-down.

World frame, metres, radians, seconds. The robot is a unicycle: forward speed ``v`` (m/s,
never negative) and yaw rate ``omega`` (rad/s, positive counter-clockwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.core.deprecation import renamed


@dataclass(frozen=True)
class PursuitConfig:
    """Tuning of :class:`PurePursuit`.

    Attributes:
        turn_in_place_angle: heading error to the lookahead point above which the robot
            stops and turns in place, rad.
        resume_angle: while turning in place, drive again once the error is below this,
            rad (hysteresis against chattering).
        turn_gain: yaw rate per rad of heading error when turning in place, 1/s.
        slow_radius: distance to the goal over which the speed ramps down linearly, m.
        min_speed: floor of the goal slow-down, m/s (so the goal is reached in finite time).
        max_decel: deceleration assumed when slowing down for the next corner, m/s^2.
        search_window: how far ahead of the current progress the projection looks, m
            (beyond ``lookahead``); keeps the follower from jumping to a later part of a
            path that doubles back.
    """

    turn_in_place_angle: float = 1.0
    resume_angle: float = 0.35
    turn_gain: float = 2.5
    slow_radius: float = 0.6
    min_speed: float = 0.08
    max_decel: float = 1.0
    search_window: float = 1.0

    def __post_init__(self) -> None:
        for name in ("turn_in_place_angle", "resume_angle", "turn_gain", "slow_radius", "min_speed",
                     "max_decel", "search_window"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"PursuitConfig.{name}: expected a finite value > 0, got {value!r}")
        if self.resume_angle > self.turn_in_place_angle:
            raise ValueError(f"PursuitConfig.resume_angle ({self.resume_angle}) must not exceed "
                             f"turn_in_place_angle ({self.turn_in_place_angle})")


class PurePursuit:
    """Follows a polyline with a unicycle.

    Args:
        path: (K, 2) waypoints, world frame, m (K >= 1; the last one is the goal).
        max_speed: forward speed limit, m/s.
        max_yaw_rate: yaw-rate limit, rad/s.
        lookahead: distance along the path from the robot's projection to the pursued
            point, m.
        goal_tolerance: :attr:`done` once the robot is this close to the goal, m.
        settings: see :class:`PursuitConfig`.
    """

    def __init__(self, path: np.ndarray, max_speed: float, max_yaw_rate: float, lookahead: float = 0.3,
                 goal_tolerance: float = 0.1, settings: PursuitConfig = PursuitConfig()):
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if len(path) == 0 or not np.all(np.isfinite(path)):
            raise ValueError("path: expected at least one finite (x, y) waypoint")
        for name, value in (("max_speed", max_speed), ("max_yaw_rate", max_yaw_rate),
                            ("lookahead", lookahead), ("goal_tolerance", goal_tolerance)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a finite value > 0, got {value!r}")
        keep = np.ones(len(path), dtype=bool)
        keep[1:] = np.hypot(*np.diff(path, axis=0).T) > 1e-9
        self.path = path[keep]
        self.max_speed = float(max_speed)
        self.max_yaw_rate = float(max_yaw_rate)
        self.lookahead = float(lookahead)
        self.goal_tolerance = float(goal_tolerance)
        self.settings = settings
        seg = np.diff(self.path, axis=0)
        self._seg = seg
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._cum = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        # turning angle at each interior vertex (rad in [0, pi]), for the corner slow-down
        if len(seg) >= 2:
            heading = np.arctan2(seg[:, 1], seg[:, 0])
            self._corner = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
        else:
            self._corner = np.zeros(0)
        self.reset()

    @property
    def length(self) -> float:
        """Path length, m."""
        return float(self._cum[-1])

    @property
    def progress(self) -> float:
        """Arc length of the robot's projection onto the path, m (never decreases)."""
        return self._s

    def reset(self) -> None:
        """Start again from the beginning of the path."""
        self._s = 0.0
        self._k = 0
        self._turning = False
        self.done = False
        self.target = self.path[0].copy()
        """The point pursued by the last :meth:`command`, world m (the goal near the end)."""

    # ------------------------------------------------------------------------------ API
    def command(self, x: float, y: float, yaw: float) -> tuple[float, float]:
        """(v m/s, omega rad/s) for the robot at (x, y) m with heading ``yaw`` rad.

        ``0 <= v <= max_speed`` and ``|omega| <= max_yaw_rate``; (0, 0) once :attr:`done`.
        """
        goal = self.path[-1]
        d_goal = math.hypot(goal[0] - x, goal[1] - y)
        if self.done or d_goal <= self.goal_tolerance:
            self.done = True
            return 0.0, 0.0
        s = self._project(x, y)
        target = self._point_at(s + self.lookahead) if d_goal > self.lookahead else goal
        self.target = target
        dx, dy = target[0] - x, target[1] - y
        dist = max(math.hypot(dx, dy), 1e-9)
        alpha = wrap_angle(math.atan2(dy, dx) - yaw)
        st = self.settings

        if self._turning and abs(alpha) < st.resume_angle:
            self._turning = False
        elif not self._turning and abs(alpha) > st.turn_in_place_angle:
            self._turning = True
        if self._turning:
            omega = max(-self.max_yaw_rate, min(self.max_yaw_rate, st.turn_gain * alpha))
            return 0.0, omega

        curvature = 2.0 * math.sin(alpha) / dist                     # 1/m, pure pursuit arc
        v = self.max_speed
        v = min(v, max(st.min_speed, self.max_speed * d_goal / st.slow_radius))
        v = min(v, self._corner_speed(s))
        v *= math.cos(alpha)                                         # > 0: |alpha| <= turn angle < pi/2
        if abs(curvature) * v > self.max_yaw_rate:                   # slow down for the turn
            v = self.max_yaw_rate / abs(curvature)
        v = max(0.0, min(self.max_speed, v))
        omega = max(-self.max_yaw_rate, min(self.max_yaw_rate, v * curvature))
        return v, omega

    # -------------------------------------------------------------------------- helpers
    def _project(self, x: float, y: float) -> float:
        """Advance and return the progress: the closest path point within the window ahead."""
        if len(self._seg) == 0:
            return 0.0
        horizon = self._s + self.lookahead + self.settings.search_window
        last = int(np.searchsorted(self._cum, horizon, side="right"))
        ks = np.arange(self._k, min(max(last, self._k + 1), len(self._seg)))
        a = self.path[ks]
        d = self._seg[ks]
        t = ((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / np.maximum(self._seg_len[ks] ** 2, 1e-18)
        t = np.clip(t, 0.0, 1.0)
        px = a[:, 0] + t * d[:, 0] - x
        py = a[:, 1] + t * d[:, 1] - y
        best = int(np.argmin(px * px + py * py))
        s = float(self._cum[ks[best]] + t[best] * self._seg_len[ks[best]])
        if s > self._s:
            self._s = s
            self._k = int(ks[best])
        return self._s

    def _point_at(self, s: float) -> np.ndarray:
        """Path point at arc length ``s`` m (clamped to the ends)."""
        if s >= self._cum[-1]:
            return self.path[-1]
        k = max(0, min(int(np.searchsorted(self._cum, s, side="right")) - 1, len(self._seg) - 1))
        t = (s - self._cum[k]) / max(self._seg_len[k], 1e-18)
        return self.path[k] + t * self._seg[k]

    def _corner_speed(self, s: float) -> float:
        """Speed limit from the next corner ahead, m/s: at a corner turning by beta, pure
        pursuit needs curvature ~ 2 sin(beta/2) / lookahead, hence v_c = max_yaw_rate *
        lookahead / (2 sin(beta/2)); before it, v <= sqrt(v_c^2 + 2 a d)."""
        limit = self.max_speed
        first = int(np.searchsorted(self._cum[1:-1], s, side="right"))
        for k in range(first, len(self._corner)):
            d = self._cum[k + 1] - s
            if 2.0 * self.settings.max_decel * d >= self.max_speed ** 2:
                break                                  # this and later corners cannot bind
            beta = self._corner[k]
            if beta < 1e-3:
                continue
            v_c = self.max_yaw_rate * self.lookahead / (2.0 * math.sin(0.5 * beta))
            limit = min(limit, math.sqrt(v_c * v_c + 2.0 * self.settings.max_decel * max(d, 0.0)))
        return limit

__getattr__ = renamed(__name__, {'PursuitSettings': 'PursuitConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
