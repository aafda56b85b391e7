"""Batched contact test of the robot against box obstacles and marker plates (pure numpy).

The batched env has no physics engine, so it decides "collision" geometrically on the
ground plane, from the robot's and the obstacles' footprints (world frame, m, rad):

- the robot is two rectangles in its body frame (x forward, y left, origin at the axle
  midpoint): the chassis, x in [-CHASSIS_REAR, CHASSIS_LENGTH - CHASSIS_REAR] and |y| <= half
  the chassis width, and the wheels, |x| <= wheel_radius and |y| <= track/2 + wheel_radius
  (their collision shapes are spheres of the wheel radius);
- a box obstacle is its footprint (it stands on the ground, so it meets the chassis);
- a marker plate is the ground footprint of its box (:func:`fovgym.geometry.scenario.plate_footprint`):
  a plate whose lowest point is below the chassis top meets the chassis footprint; a higher one
  below the head (mount height + MAST_MARGIN) meets only the mast, a MAST_HALF square at the
  axle midpoint; higher plates are passed under.

Two rectangles touch when no axis of either separates them (separating-axis test). This is
a model of the PyBullet contacts, not the same thing: the body's true shapes are boxes,
spheres and cylinders in 3-D, and a tilted plate's box is narrower near its top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fovgym.geometry.scenario import Obstacle, Scenario, plate_footprint
from fovgym.sim import robot as rb
from fovgym.sim.config import WorldConfig

MAST_HALF = 0.05
"""Half side of the square standing for the mast and the head, m."""
MAST_MARGIN = 0.08
"""How far above the optical centre the head reaches, m."""


@dataclass(frozen=True)
class RobotFootprint:
    """The robot's rectangles in its body frame: centres (R, 2) and half extents (R, 2), m."""

    centres: np.ndarray
    halves: np.ndarray

    @property
    def reach(self) -> float:
        """The farthest any part reaches from the reference point, m (a bounding circle)."""
        return float(np.max(np.hypot(*self.centres.T) + np.hypot(*self.halves.T)))

    @classmethod
    def of(cls, config: WorldConfig) -> "RobotFootprint":
        r, half_track = config.wheel_radius, config.track / 2
        chassis_half_width = (config.track - rb.WHEEL_WIDTH - 0.02) / 2
        chassis_x = rb.CHASSIS_LENGTH / 2 - rb.CHASSIS_REAR
        return cls(centres=np.array([[chassis_x, 0.0], [0.0, 0.0], [0.0, 0.0]]),
                   halves=np.array([[rb.CHASSIS_LENGTH / 2, chassis_half_width], [r, half_track + r],
                                    [MAST_HALF, MAST_HALF]]))


CHASSIS_PARTS = (0, 1)
"""Rectangles of :class:`RobotFootprint` that meet low obstacles (chassis and wheels)."""
MAST_PART = 2
"""The rectangle standing for the mast and head."""


def obstacle_rectangles(scenario: Scenario, config: WorldConfig) -> tuple[np.ndarray, np.ndarray]:
    """(K, 5) rectangles (centre x, y, half x, half y, yaw) of what the robot can hit, and
    (K,) int which robot parts each meets: 0 chassis and wheels and mast, 1 the mast only."""
    rects, parts = [], []

    def add(o: Obstacle, part: int) -> None:
        rects.append([o.center[0], o.center[1], o.size[0] / 2, o.size[1] / 2, o.yaw])
        parts.append(part)

    chassis_top = rb.GROUND_CLEARANCE + rb.CHASSIS_HEIGHT
    for o in scenario.obstacles:
        add(o, 0)
    for m in scenario.markers:
        lowest = float(m.corners()[:, 2].min())
        if lowest < chassis_top:
            add(plate_footprint(m), 0)
        elif lowest < scenario.camera.mount_height + MAST_MARGIN:
            add(plate_footprint(m), 1)
    return np.array(rects, dtype=np.float64).reshape(-1, 5), np.array(parts, dtype=np.int64)


def touching(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, robot: RobotFootprint, rects: np.ndarray,
             parts: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(N,) bool: robot n at (x, y, yaw) touches one of its obstacles.

    Args:
        x, y, yaw: (N,) robot poses, world m and rad.
        robot: the robot's rectangles.
        rects: (N, K, 5) obstacle rectangles per robot (its layout's), padded.
        parts: (N, K) 0 (meets every robot part) or 1 (meets the mast only).
        valid: (N, K) bool, False for padding.

    Only the (robot, obstacle) pairs whose bounding circles meet are tested (separating
    axes); the others cannot touch.
    """
    out = np.zeros(x.shape, dtype=bool)
    if rects.shape[1] == 0:
        return out
    dx, dy = rects[..., 0] - x[:, None], rects[..., 1] - y[:, None]
    bound = robot.reach + np.hypot(rects[..., 2], rects[..., 3])
    rows, cols = np.nonzero(valid & (dx * dx + dy * dy <= bound * bound))
    if rows.size == 0:
        return out
    # all robot parts (P) and all four separating axes (A) of each pair (M) at once
    c, s = np.cos(yaw)[rows][:, None], np.sin(yaw)[rows][:, None]           # (M, 1)
    pair = rects[rows, cols]
    ox, oy, ohx, ohy, oyaw = (pair[:, k, None] for k in range(5))            # (M, 1)
    oc, os_ = np.cos(oyaw), np.sin(oyaw)
    rc, rs = np.broadcast_to(c, oc.shape), np.broadcast_to(s, oc.shape)
    # axes: the robot's (c, s), (-s, c) and the obstacle's (oc, os), (-os, oc)
    ax = np.concatenate((rc, -rs, oc, -os_), axis=-1)                       # (M, A)
    ay = np.concatenate((rs, rc, os_, oc), axis=-1)
    robot_along = np.abs(c * ax + s * ay)[:, None, :]                       # (M, 1, A)
    robot_across = np.abs(-s * ax + c * ay)[:, None, :]
    obstacle_reach = (ohx * np.abs(oc * ax + os_ * ay) + ohy * np.abs(-os_ * ax + oc * ay))[:, None, :]
    cx, cy = robot.centres[:, 0], robot.centres[:, 1]                       # (P,)
    rx = (x[rows][:, None] + c * cx - s * cy)[:, :, None]                    # (M, P, 1)
    ry = (y[rows][:, None] + s * cx + c * cy)[:, :, None]
    tx, ty = ox[:, None, :] - rx, oy[:, None, :] - ry
    projection = np.abs(tx * ax[:, None, :] + ty * ay[:, None, :])
    robot_reach = (robot.halves[:, 0, None] * robot_along + robot.halves[:, 1, None] * robot_across)
    separated = (projection > robot_reach + obstacle_reach).any(axis=-1)    # (M, P)
    low = np.array([k in CHASSIS_PARTS for k in range(len(robot.centres))])
    meets = (parts[rows, cols] == 0)[:, None] | ~low[None, :]               # (M, P)
    out[rows[(meets & ~separated).any(axis=1)]] = True
    return out
