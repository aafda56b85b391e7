"""The batched env's range scan as one compiled loop (numba, ``cache=True``): the same rays and
the same arithmetic as :func:`fovgym.geometry.ranging.scan`, the pure-numpy reference, which
it matches to 1e-9 m (tested); without the numpy version's temporary arrays it is several
times faster at 256 sub-envs (``fovgym bench vector``).

Frames and units as in :mod:`fovgym.geometry.ranging`: world m and rad; beam k of B points at
robot yaw + 2 pi k / B; a range is the distance to the first edge of a box footprint or plate
section that faces the robot, or to the workspace edge, capped at ``max_range``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_EPS = 1e-12


@numba.njit(cache=True, nogil=True)
def _scan(x, y, yaw, segments, valid, workspace, beams, max_range, out):  # pragma: no cover - compiled
    n, n_seg = valid.shape
    n_beams = beams.shape[0]
    r2 = max_range * max_range
    edges = np.empty((n_seg, 4))          # the kept edges of one robot in its frame: ax, ay, ex, ey
    for i in range(n):
        c, s = math.cos(yaw[i]), math.sin(yaw[i])
        # the edges that face the robot and come within range (tested in the world frame, as
        # the reference), then turned into the robot's frame
        m = 0
        for j in range(n_seg):
            if not valid[i, j]:
                continue
            sx, sy = segments[i, j, 0], segments[i, j, 1]
            wx, wy = segments[i, j, 2] - sx, segments[i, j, 3] - sy
            rx, ry = sx - x[i], sy - y[i]
            along = -(rx * wx + ry * wy) / max(wx * wx + wy * wy, _EPS)
            along = min(max(along, 0.0), 1.0)
            gx, gy = rx + along * wx, ry + along * wy
            if rx * wy - ry * wx < 0.0 and gx * gx + gy * gy < r2:
                edges[m, 0], edges[m, 1] = c * rx + s * ry, -s * rx + c * ry
                edges[m, 2], edges[m, 3] = c * wx + s * wy, -s * wx + c * wy
                m += 1
        for k in range(n_beams):
            bx, by = beams[k, 0], beams[k, 1]
            best = max_range
            for j in range(m):
                ax, ay, ex, ey = edges[j, 0], edges[j, 1], edges[j, 2], edges[j, 3]
                denom = bx * ey - by * ex
                if abs(denom) <= _EPS:
                    continue
                t = (ax * ey - ay * ex) / denom
                u = (ax * by - ay * bx) / denom
                if t >= 0.0 and -1e-9 <= u <= 1.0 + 1e-9 and t < best:
                    best = t
            # the workspace edge along the world direction of the beam
            dx, dy = c * bx - s * by, s * bx + c * by
            tx = math.inf
            if dx > _EPS:
                tx = (workspace[2] - x[i]) / dx
            elif dx < -_EPS:
                tx = (workspace[0] - x[i]) / dx
            ty = math.inf
            if dy > _EPS:
                ty = (workspace[3] - y[i]) / dy
            elif dy < -_EPS:
                ty = (workspace[1] - y[i]) / dy
            out[i, k] = min(best, max(min(tx, ty), 0.0))


def scan(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, segments: np.ndarray, valid: np.ndarray,
         workspace: np.ndarray, beams: np.ndarray, max_range: float) -> np.ndarray:
    """(N, B) float32 ``obs["scan"]``, m: as :func:`fovgym.geometry.ranging.scan` (same arguments:
    (N,) poses, (N, S, 4) padded segments with their (N, S) mask, the workspace (xmin, ymin,
    xmax, ymax), (B, 2) robot-frame beam directions, the maximum range)."""
    out = np.empty((len(x), len(beams)), dtype=np.float32)
    _scan(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64),
          np.ascontiguousarray(yaw, dtype=np.float64), np.ascontiguousarray(segments, dtype=np.float64),
          np.ascontiguousarray(valid, dtype=np.bool_), np.asarray(workspace, dtype=np.float64),
          np.ascontiguousarray(beams, dtype=np.float64), float(max_range), out)
    return out
