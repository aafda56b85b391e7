"""A planar range scan, computed exactly: rays from the robot's reference point at one height
against what they can hit there (pure numpy; the PyBullet world casts the same rays with
``rayTestBatch``, :meth:`fovgym.sim.World.scan`).

What a horizontal ray at height h can hit, as segments on the ground plane (world frame, m):

- an obstacle box taller than h: the four edges of its footprint (it stands on the ground);
- a marker plate whose solid (:meth:`fovgym.geometry.scenario.Marker.plate_box`) the plane
  z = h cuts: the edges of that cross-section, a convex polygon;
- the workspace boundary, which is not a body: :func:`boundary_ranges` gives the distance to
  it in closed form.

Beam k of n points at robot yaw + 2 pi k / n (beam 0 straight ahead, counter-clockwise); a
range is the distance to the first hit, capped at the scan's maximum range.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from fovgym.geometry.detection import Box
    from fovgym.geometry.scenario import Scenario

_EPS = 1e-12


def beam_directions(beams: int) -> np.ndarray:
    """(beams, 2) unit directions in the robot frame (forward, left): beam k at 2 pi k / beams."""
    angles = np.arange(beams) * (2.0 * math.pi / beams)
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def box_section(box: "Box", height: float) -> np.ndarray:
    """(K, 2) corners, counter-clockwise seen from above, of the cross-section of an oriented
    box with the plane z = ``height`` (K = 0 when the plane misses it)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    corners = box.vertices()                                              # (8, 3) world, in signs order
    points = []
    for i in range(8):
        for j in range(i + 1, 8):
            if np.count_nonzero(signs[i] != signs[j]) != 1:               # the 12 edges only
                continue
            a, b = corners[i], corners[j]
            da, db = a[2] - height, b[2] - height
            if da == 0.0:
                points.append(a[:2])
            if db == 0.0:
                points.append(b[:2])
            if da * db < 0.0:
                t = da / (da - db)
                points.append(a[:2] + t * (b[:2] - a[:2]))
    if len(points) < 3:
        return np.zeros((0, 2))
    pts = np.unique(np.round(np.array(points), 12), axis=0)
    if len(pts) < 3:
        return np.zeros((0, 2))
    middle = pts.mean(axis=0)
    order = np.argsort(np.arctan2(pts[:, 1] - middle[1], pts[:, 0] - middle[0]))
    return pts[order]


def polygon_edges(corners: np.ndarray) -> np.ndarray:
    """(K, 4) edges (x1, y1, x2, y2) of a closed polygon with corners (K, 2)."""
    if len(corners) == 0:
        return np.zeros((0, 4))
    return np.concatenate([corners, np.roll(corners, -1, axis=0)], axis=1)


def scan_segments(scenario: "Scenario", height: float) -> np.ndarray:
    """(S, 4) segments (x1, y1, x2, y2), world m, that a horizontal ray at ``height`` m can
    hit in ``scenario``: the footprint edges of every box taller than ``height`` and the
    cross-section edges of every marker plate the plane z = ``height`` cuts."""
    parts = [polygon_edges(o.footprint()) for o in scenario.obstacles if o.height > height]
    parts += [polygon_edges(box_section(m.plate_box(), height)) for m in scenario.markers]
    return np.concatenate(parts, axis=0) if parts else np.zeros((0, 4))


def boundary_ranges(x: np.ndarray, y: np.ndarray, directions: np.ndarray, workspace: np.ndarray) -> np.ndarray:
    """(N, B) distance, m, from the points (x, y) (N,) along world directions (N, B, 2) to the
    edge of the workspace (xmin, ymin, xmax, ymax); 0 from a point outside it."""
    dx, dy = directions[..., 0], directions[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > _EPS, (workspace[2] - x[:, None]) / dx,
                      np.where(dx < -_EPS, (workspace[0] - x[:, None]) / dx, np.inf))
        ty = np.where(dy > _EPS, (workspace[3] - y[:, None]) / dy,
                      np.where(dy < -_EPS, (workspace[1] - y[:, None]) / dy, np.inf))
    return np.maximum(np.minimum(tx, ty), 0.0)


def segment_ranges(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, segments: np.ndarray, valid: np.ndarray,
                   beams: np.ndarray, max_range: float) -> np.ndarray:
    """(N, B) distance, m, from each robot's reference point (x, y) along its beams to the
    first segment, ``max_range`` where none is nearer.

    Args:
        x, y, yaw: (N,) robot poses, world m and rad.
        segments: (N, S, 4) each robot's segments (x1, y1, x2, y2), world m, padded; the
            edges of counter-clockwise polygons (:func:`scan_segments`).
        valid: (N, S) bool, False for padding.
        beams: (B, 2) unit beam directions in the robot frame, beam k at 2 pi k / B
            (:func:`beam_directions`).
        max_range: m.

    Exact and without a loop over robots: in each robot's frame, only the edges that face
    it (the first hit on a convex polygon is on one) and come within ``max_range`` are kept;
    each is solved (ray against segment) for the beams inside the angle it subtends only, and
    the hits are reduced per (robot, beam).
    """
    n, b = len(x), len(beams)
    out = np.full(n * b, float(max_range))
    if segments.shape[1] == 0:
        return out.reshape(n, b)
    # the real (unpadded) edges, then those that face the robot and come within range:
    # rotation-free tests, world frame (M,)
    rows, cols = np.nonzero(valid)
    seg = segments[rows, cols]
    sx, sy = seg[:, 0], seg[:, 1]
    wx, wy = seg[:, 2] - sx, seg[:, 3] - sy
    rx, ry = sx - x[rows], sy - y[rows]
    along = np.clip(-(rx * wx + ry * wy) / np.maximum(wx * wx + wy * wy, _EPS), 0.0, 1.0)
    gx, gy = rx + along * wx, ry + along * wy
    keep = np.flatnonzero((rx * wy - ry * wx < 0.0) & (gx * gx + gy * gy < max_range * max_range))
    if keep.size == 0:
        return out.reshape(n, b)
    # the kept edges in their robot's frame (M,)
    rows = rows[keep]
    c, s = np.cos(yaw)[rows], np.sin(yaw)[rows]
    rx, ry, wx, wy = rx[keep], ry[keep], wx[keep], wy[keep]
    ax, ay = c * rx + s * ry, -s * rx + c * ry
    ex, ey = c * wx + s * wy, -s * wx + c * wy
    # the beams inside the angle the edge subtends (an edge of a counter-clockwise polygon
    # that faces the robot runs clockwise around it: the angle opens at its end), with a
    # hair of slack for a beam through an endpoint
    step = 2.0 * math.pi / b
    first = np.arctan2(ay + ey, ax + ex)
    span = np.mod(np.arctan2(ay, ax) - first, 2.0 * math.pi)
    k0 = np.ceil(first / step - 1e-9).astype(np.int64)
    count = np.maximum(np.floor((first + span) / step + 1e-9).astype(np.int64) - k0 + 1, 0)
    total = int(count.sum())
    if total == 0:
        return out.reshape(n, b)
    pair = np.repeat(np.arange(rows.size), count)
    k = np.mod(k0[pair] + np.arange(total) - np.repeat(np.cumsum(count) - count, count), b)
    ux, uy = beams[k, 0], beams[k, 1]
    ax, ay, ex, ey = ax[pair], ay[pair], ex[pair], ey[pair]
    denom = ux * ey - uy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ax * ey - ay * ex) / denom
        u = (ax * uy - ay * ux) / denom
    hit = (np.abs(denom) > _EPS) & (t >= 0.0) & (u >= -1e-9) & (u <= 1.0 + 1e-9)
    np.minimum.at(out, rows[pair[hit]] * b + k[hit], t[hit])
    return out.reshape(n, b)


def scan(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, segments: np.ndarray, valid: np.ndarray,
         workspace: np.ndarray, beams: np.ndarray, max_range: float) -> np.ndarray:
    """(N, B) float32 ``obs["scan"]``: the first of a segment, the workspace edge and
    ``max_range`` along each beam, m (see :func:`segment_ranges`, :func:`boundary_ranges`)."""
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    world = np.stack([c * beams[None, :, 0] - s * beams[None, :, 1], s * beams[None, :, 0] + c * beams[None, :, 1]],
                     axis=-1)
    ranges = segment_ranges(x, y, yaw, segments, valid, beams, max_range)
    np.minimum(ranges, boundary_ranges(x, y, world, workspace), out=ranges)
    return ranges.astype(np.float32)
