"""Single-pose projection of a fixed point set with preallocated buffers (the env's hot path).

:func:`fovgym.camera.project` and :func:`fovgym.camera.margins` are general (batched over
poses, shape checks) and cost ~40 us per call; the env projects the same N feature points
from one pose per step. :class:`ViewProbe` gives the same numbers (same formulas and
frames as :mod:`fovgym.camera`: world z up, camera X right, Y down, Z forward; pan psi =
world yaw of the optical axis, tilt tau its elevation) in a few microseconds. Poses with a
point behind the camera fall back to ``camera.project`` so the ``BEHIND_PX`` sentinel
behaves exactly as there.
"""

from __future__ import annotations

import math

import numpy as np

from fovgym.camera import margins, project, visible_fraction
from fovgym.scenario import CameraSpec

_MIN_DEPTH = 1e-9   # as fovgym.camera


class ViewProbe:
    """Margins and visible fraction of ``points`` (N, 3) world m seen by ``camera``.

    Call with the optical centre (3,) world m and (pan, tilt) rad; returns
    ``(margins (4,) float64 px as left, right, top, bottom, visible fraction in [0, 1])``.
    The margins array is a fresh copy.
    """

    def __init__(self, camera: CameraSpec, points: np.ndarray) -> None:
        self.camera = camera
        self.points = np.array(points, dtype=np.float64, copy=True).reshape(-1, 3)
        n = len(self.points)
        self._rel = np.empty((n, 3))
        self._cam = np.empty((n, 3))
        self._rot_t = np.empty((3, 3))      # columns: right, down, forward (world)
        self._u = np.empty(n)
        self._v = np.empty(n)
        self._n = n

    def __call__(self, centre: np.ndarray, pan: float, tilt: float) -> tuple[np.ndarray, float]:
        cam = self.camera
        cp, sp, ct, st = math.cos(pan), math.sin(pan), math.cos(tilt), math.sin(tilt)
        r = self._rot_t
        r[0, 0], r[1, 0], r[2, 0] = sp, -cp, 0.0                 # right
        r[0, 1], r[1, 1], r[2, 1] = st * cp, st * sp, -ct        # down
        r[0, 2], r[1, 2], r[2, 2] = ct * cp, ct * sp, st         # forward
        np.subtract(self.points, centre, out=self._rel)
        np.matmul(self._rel, r, out=self._cam)
        c = self._cam
        depth = c[:, 2]
        if depth.min() <= _MIN_DEPTH:
            return self._general(centre, pan, tilt)
        u, v = self._u, self._v
        np.divide(c[:, 0], depth, out=u)
        u *= cam.fx
        u += cam.cx
        np.divide(c[:, 1], depth, out=v)
        v *= cam.fy
        v += cam.cy
        u_min, u_max, v_min, v_max = u.min(), u.max(), v.min(), v.max()
        m = np.array((u_min, cam.width - u_max, v_min, cam.height - v_max))
        if u_min >= 0.0 and v_min >= 0.0 and u_max <= cam.width and v_max <= cam.height:
            return m, 1.0
        inside = int(np.count_nonzero((u >= 0) & (u <= cam.width) & (v >= 0) & (v <= cam.height)))
        return m, inside / self._n

    def _general(self, centre: np.ndarray, pan: float, tilt: float) -> tuple[np.ndarray, float]:
        uv = project(self.camera, self.points, centre, pan, tilt)
        left, right, top, bottom = margins(self.camera, uv)
        return (np.array([float(left), float(right), float(top), float(bottom)]),
                float(visible_fraction(self.camera, uv)))
