"""Pure pursuit for N robots at once: :class:`fovgym.control.follower.PurePursuit`'s rules on
padded paths, with no loop over robots (numpy).

World frame, metres, radians, seconds. Each robot follows its own polyline; its progress,
turn-on-the-spot state and goal flag are per robot, and a robot's path can be replaced
(:meth:`BatchedPursuit.set_path`) while the others keep theirs. The commands are those of
:class:`~fovgym.control.follower.PurePursuit` on the same path and poses (tested).
"""

from __future__ import annotations

import numpy as np

from fovgym.control.follower import PursuitConfig
from fovgym.core.angles import wrap_angle

_TINY = 1e-18


class BatchedPursuit:
    """Follows N polylines with N unicycles.

    Args:
        n: number of robots.
        max_points: the longest path (waypoints) any robot will get; longer ones raise.
        max_speed: forward speed limit, m/s.
        max_yaw_rate: yaw-rate limit, rad/s.
        lookahead: distance along the path from the robot's projection to the pursued point, m.
        goal_tolerance: a robot is done once this close to its goal, m.
        settings: see :class:`~fovgym.control.follower.PursuitConfig` (default: its defaults).
    """

    def __init__(self, n: int, max_points: int, max_speed: float, max_yaw_rate: float, lookahead: float = 0.3,
                 goal_tolerance: float = 0.1, settings: PursuitConfig | None = None) -> None:
        if n < 1 or max_points < 1:
            raise ValueError(f"n and max_points: expected integers >= 1, got {n} and {max_points}")
        self.max_speed, self.max_yaw_rate = float(max_speed), float(max_yaw_rate)
        self.lookahead, self.settings = float(lookahead), settings or PursuitConfig()
        self.goal_tolerance = np.full(n, float(goal_tolerance))
        """(N,) m: each robot is done once this close to its goal."""
        k = int(max_points)
        self.points = np.zeros((n, k, 2))                 # padded by repeating the goal
        self.cum = np.zeros((n, k))                       # arc length at each waypoint, m
        self.count = np.ones(n, dtype=np.int64)           # waypoints of each path
        self.corner = np.zeros((n, max(k - 2, 0)))        # turning angle at interior waypoints, rad
        self.progress = np.zeros(n)
        self.segment = np.zeros(n, dtype=np.int64)
        self.turning = np.zeros(n, dtype=bool)
        self.done = np.ones(n, dtype=bool)
        self.target = np.zeros((n, 2))
        """The point each robot pursued at the last :meth:`command`, world m."""

    def set_path(self, i: int, path: np.ndarray, goal_tolerance: float | None = None) -> None:
        """Robot ``i`` follows ``path`` (K, 2) world m from its start (repeated waypoints dropped),
        done within ``goal_tolerance`` m of its end (default: as before)."""
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if len(path) == 0 or not np.all(np.isfinite(path)):
            raise ValueError("path: expected at least one finite (x, y) waypoint")
        keep = np.ones(len(path), dtype=bool)
        keep[1:] = np.hypot(*np.diff(path, axis=0).T) > 1e-9
        path = path[keep]
        k = len(path)
        if k > self.points.shape[1]:
            raise ValueError(f"path: {k} waypoints, more than max_points={self.points.shape[1]}")
        self.points[i, :k], self.points[i, k:] = path, path[-1]
        seg = np.diff(path, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        self.cum[i, :k] = np.concatenate([[0.0], np.cumsum(length)])
        self.cum[i, k:] = self.cum[i, k - 1]
        self.corner[i] = 0.0
        if k >= 3:
            heading = np.arctan2(seg[:, 1], seg[:, 0])
            self.corner[i, :k - 2] = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
        self.count[i] = k
        self.progress[i], self.segment[i], self.turning[i], self.done[i] = 0.0, 0, False, False
        self.target[i] = path[0]
        if goal_tolerance is not None:
            self.goal_tolerance[i] = float(goal_tolerance)

    def command(self, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(v m/s, omega rad/s), each (N,), for the robots at (x, y) m with headings ``yaw`` rad;
        (0, 0) for a robot that is done."""
        n = len(x)
        rows = np.arange(n)
        goal = self.points[rows, self.count - 1]
        d_goal = np.hypot(goal[:, 0] - x, goal[:, 1] - y)
        self.done |= d_goal <= self.goal_tolerance
        s = self._project(x, y)
        ahead = self._point_at(s + self.lookahead)
        target = np.where((d_goal > self.lookahead)[:, None], ahead, goal)
        self.target = target
        dx, dy = target[:, 0] - x, target[:, 1] - y
        dist = np.maximum(np.hypot(dx, dy), 1e-9)
        alpha = wrap_angle(np.arctan2(dy, dx) - yaw)
        st = self.settings
        self.turning = np.where(self.turning, np.abs(alpha) >= st.resume_angle, np.abs(alpha) > st.turn_in_place_angle)

        curvature = 2.0 * np.sin(alpha) / dist
        v = np.minimum(self.max_speed, np.maximum(st.min_speed, self.max_speed * d_goal / st.slow_radius))
        v = np.minimum(v, self._corner_speed(s))
        v = v * np.cos(alpha)
        turn_limited = np.abs(curvature) * v > self.max_yaw_rate
        v = np.where(turn_limited, self.max_yaw_rate / np.maximum(np.abs(curvature), _TINY), v)
        v = np.clip(v, 0.0, self.max_speed)
        omega = np.clip(v * curvature, -self.max_yaw_rate, self.max_yaw_rate)
        spin = np.clip(st.turn_gain * alpha, -self.max_yaw_rate, self.max_yaw_rate)
        v = np.where(self.turning, 0.0, v)
        omega = np.where(self.turning, spin, omega)
        v[self.done], omega[self.done] = 0.0, 0.0
        return v, omega

    # ------------------------------------------------------------------------- helpers
    def _project(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Advance and return each robot's progress: the closest point of the segments from its
        current one to those starting within ``lookahead + search_window`` ahead."""
        n, k = self.cum.shape
        if k < 2:
            return self.progress
        a, b = self.points[:, :-1], self.points[:, 1:]                       # (N, K-1, 2)
        d = b - a
        seg_len = np.hypot(d[..., 0], d[..., 1])
        t = ((x[:, None] - a[..., 0]) * d[..., 0] + (y[:, None] - a[..., 1]) * d[..., 1]) / np.maximum(
            seg_len ** 2, _TINY)
        t = np.clip(t, 0.0, 1.0)
        px = a[..., 0] + t * d[..., 0] - x[:, None]
        py = a[..., 1] + t * d[..., 1] - y[:, None]
        horizon = self.progress + self.lookahead + self.settings.search_window
        index = np.arange(k - 1)[None, :]
        last = np.maximum(np.sum(self.cum <= horizon[:, None], axis=1), self.segment + 1)   # searchsorted, right
        last = np.minimum(last, self.count - 1)
        window = (index >= self.segment[:, None]) & (index < np.maximum(last, self.segment + 1)[:, None])
        window &= index < np.maximum(self.count - 1, 1)[:, None]
        dist2 = np.where(window, px * px + py * py, np.inf)
        best = np.argmin(dist2, axis=1)
        rows = np.arange(n)
        s = self.cum[rows, best] + t[rows, best] * seg_len[rows, best]
        moved = (s > self.progress) & (self.count >= 2)
        self.progress = np.where(moved, s, self.progress)
        self.segment = np.where(moved, best, self.segment)
        return self.progress

    def _point_at(self, s: np.ndarray) -> np.ndarray:
        """(N, 2) path points at arc lengths ``s`` (N,) m, clamped to the ends."""
        n, k = self.cum.shape
        rows = np.arange(n)
        end = self.cum[rows, self.count - 1]
        seg = np.clip(np.sum(self.cum <= s[:, None], axis=1) - 1, 0, np.maximum(self.count - 2, 0))
        nxt = np.minimum(seg + 1, k - 1)
        length = np.hypot(*(self.points[rows, nxt] - self.points[rows, seg]).T)
        t = (s - self.cum[rows, seg]) / np.maximum(length, _TINY)
        point = self.points[rows, seg] + t[:, None] * (self.points[rows, nxt] - self.points[rows, seg])
        return np.where((s >= end)[:, None], self.points[rows, self.count - 1], point)

    def _corner_speed(self, s: np.ndarray) -> np.ndarray:
        """(N,) speed limits, m/s, from the corners ahead (as PurePursuit._corner_speed)."""
        st = self.settings
        limit = np.full(len(s), self.max_speed)
        if self.corner.shape[1] == 0:
            return limit
        d = self.cum[:, 1:-1] - s[:, None]                                   # to each interior waypoint
        index = np.arange(self.corner.shape[1])[None, :]
        ahead = (self.cum[:, 1:-1] > s[:, None]) & (index < (self.count - 2)[:, None])
        # the loop of PurePursuit stops at the first corner too far to bind
        binds = 2.0 * st.max_decel * d < self.max_speed ** 2
        reach = np.cumprod(np.where(ahead, binds, True), axis=1).astype(bool)
        use = ahead & reach & (self.corner >= 1e-3)
        v_c = self.max_yaw_rate * self.lookahead / (2.0 * np.maximum(np.sin(0.5 * self.corner), _TINY))
        bound = np.sqrt(v_c * v_c + 2.0 * st.max_decel * np.maximum(d, 0.0))
        return np.minimum(limit, np.where(use, bound, np.inf).min(axis=1))
