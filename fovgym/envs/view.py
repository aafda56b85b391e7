"""Single-pose projection of a fixed point set (the env's hot path).

:func:`fovgym.geometry.camera.project` and :func:`fovgym.geometry.camera.margins` are general (batched over
poses, shape checks) and cost ~40 us per call; the env projects the same N feature points
from one pose per step. :class:`ViewProbe` gives the same numbers (same formulas and
frames as :mod:`fovgym.geometry.camera`: world z up, camera X right, Y down, Z forward; pan psi =
world yaw of the optical axis, tilt tau its elevation) in a few microseconds. Poses with a
point behind the camera fall back to ``camera.project`` so the ``BEHIND_PX`` sentinel
behaves exactly as there.

(The margins agree with ``camera.margins`` to rounding, ~1e-12 relative: the same
formulas in another order of operations.)
"""

from __future__ import annotations

import math

import numpy as np

from fovgym.geometry.camera import BEHIND_PX, in_image, margins, project
from fovgym.geometry.scenario import CameraConfig

_MIN_DEPTH = 1e-9   # as fovgym.geometry.camera


class ViewProbe:
    """Margins of ``points`` (N, 3) world m seen by ``camera``, and which are in the image.

    Call with the optical centre (3,) world m, (pan, tilt) rad and optionally ``seen``, the
    (N,) bool mask of detectable points (the camera model); returns ``(margins (4,)
    float64 px as left, right, top, bottom, visible (N,) bool)``: the margins over the
    ``seen`` points (all points without a mask; ``BEHIND_PX`` in all four when none is
    seen, see :func:`fovgym.geometry.camera.margins`), and per point whether it is seen and inside
    the image. Both arrays are fresh. The projection is a plain Python loop over the points
    (about 6 us for 10 points, three times faster than numpy calls at this size).
    """

    def __init__(self, camera: CameraConfig, points: np.ndarray) -> None:
        self.camera = camera
        self.points = np.array(points, dtype=np.float64, copy=True).reshape(-1, 3)
        self._tuples = [tuple(float(c) for c in p) for p in self.points]
        self._k = (float(camera.fx), float(camera.fy), float(camera.cx), float(camera.cy),
                   float(camera.width), float(camera.height))

    def __call__(self, centre: np.ndarray, pan: float, tilt: float,
                 seen: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        fx, fy, cx, cy, width, height = self._k
        cp, sp, ct, st = math.cos(pan), math.sin(pan), math.cos(tilt), math.sin(tilt)
        ox, oy, oz = centre.tolist() if isinstance(centre, np.ndarray) else centre
        # camera axes in the world (fovgym.geometry.camera.camera_axes): right (sp, -cp, 0),
        # down (st cp, st sp, -ct), forward (ct cp, ct sp, st)
        f0, f1, f2 = ct * cp, ct * sp, st
        d0, d1, d2 = st * cp, st * sp, -ct
        u_min = v_min = math.inf
        u_max = v_max = -math.inf
        flags = seen.tolist() if seen is not None else None
        visible = np.zeros(len(self._tuples), dtype=bool)
        for k, (px, py, pz) in enumerate(self._tuples):
            dx, dy, dz = px - ox, py - oy, pz - oz
            depth = f0 * dx + f1 * dy + f2 * dz
            if depth <= _MIN_DEPTH:
                return self._general(centre, pan, tilt, seen)
            if flags is not None and not flags[k]:
                continue
            u = cx + fx * (sp * dx - cp * dy) / depth
            v = cy + fy * (d0 * dx + d1 * dy + d2 * dz) / depth
            if u < u_min:
                u_min = u
            if u > u_max:
                u_max = u
            if v < v_min:
                v_min = v
            if v > v_max:
                v_max = v
            if 0.0 <= u <= width and 0.0 <= v <= height:
                visible[k] = True
        if u_min == math.inf:                               # no point seen
            return np.full(4, BEHIND_PX), visible
        return np.array((u_min, width - u_max, v_min, height - v_max)), visible

    def _general(self, centre: np.ndarray, pan: float, tilt: float,
                 seen: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        uv = project(self.camera, self.points, centre, pan, tilt)
        left, right, top, bottom = margins(self.camera, uv, over=seen)
        visible = in_image(self.camera, uv)
        if seen is not None:
            visible &= seen
        return np.array([float(left), float(right), float(top), float(bottom)]), visible
