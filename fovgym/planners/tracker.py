"""Pan-tilt head tracker: rate commands that move the head towards the best view.

Angles in rad, rates in rad/s, world frame. Pan psi is the world yaw of the optical axis;
the pan *joint* angle is psi minus the robot yaw, so the pan joint rate is the world pan
rate minus the base yaw rate. Tilt is the elevation of the optical axis (positive up) and
equals the tilt joint angle.

The target comes from :func:`fovgym.visibility.best_view` (about 40 ms for one optical
centre). For per-step use, ``refresh_distance`` reuses the last target while the centre
has moved less than that, and ``view`` lets a caller plug in a faster look-up (for
instance a precomputed best-view grid) with the same meaning.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from fovgym.scenario import CameraSpec
from fovgym.visibility import best_view

ViewFunction = Callable[[np.ndarray], "tuple[float, float]"]
"""Optical centre (3,) world m -> best (world pan, tilt), rad."""


def _wrap(angle: float) -> float:
    """Angle wrapped to [-pi, pi), rad."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class PanTiltTracker:
    """Drives the head towards the best view of ``points`` within the joint speed limits.

    Args:
        camera: the camera (apertures, image size, tilt limits).
        points: (N, 3) feature points, world frame, m (copied once).
        max_pan_speed: pan joint speed limit, rad/s.
        max_tilt_speed: tilt joint speed limit, rad/s.
        refresh_distance: recompute the best view only when the optical centre has moved
            more than this since the last computation, m (0: every call).
        view: optional replacement for ``best_view``: centre (3,) -> (world pan, tilt).
    """

    def __init__(self, camera: CameraSpec, points: np.ndarray, max_pan_speed: float, max_tilt_speed: float,
                 *, refresh_distance: float = 0.005, view: ViewFunction | None = None):
        pts = np.array(points, dtype=np.float64, copy=True).reshape(-1, 3)
        if len(pts) == 0 or not np.all(np.isfinite(pts)):
            raise ValueError("points: expected at least one finite (x, y, z) feature point")
        for name, value in (("max_pan_speed", max_pan_speed), ("max_tilt_speed", max_tilt_speed)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a finite value > 0 rad/s, got {value!r}")
        if not (math.isfinite(refresh_distance) and refresh_distance >= 0):
            raise ValueError(f"refresh_distance: expected a finite value >= 0 m, got {refresh_distance!r}")
        pts.setflags(write=False)
        self.camera = camera
        self.points = pts
        self.max_pan_speed = float(max_pan_speed)
        self.max_tilt_speed = float(max_tilt_speed)
        self.refresh_distance = float(refresh_distance)
        self._view = view
        self._tilt_lo, self._tilt_hi = (float(t) for t in camera.tilt_limits)
        self._centre = np.zeros((1, 3))           # reused input buffer for best_view
        self._last_centre = np.full(3, np.nan)
        self._last = (0.0, 0.0)
        self.last_margin: float = float("nan")
        """Smallest pixel margin of the last computed best view (NaN with a custom ``view``)."""

    def reset(self) -> None:
        """Forget the cached target (call when the layout or the robot jumps)."""
        self._last_centre[:] = np.nan

    def target(self, centre: np.ndarray) -> tuple[float, float]:
        """Best (world pan in [-pi, pi), tilt within the tilt limits), rad, for the optical
        centre ``centre`` (3,) world m."""
        c = self._centre[0]
        c[:] = centre
        last = self._last_centre
        if self.refresh_distance > 0 and not np.isnan(last[0]) and \
                math.dist((c[0], c[1], c[2]), (last[0], last[1], last[2])) <= self.refresh_distance:
            return self._last
        if self._view is not None:
            pan, tilt = self._view(c.copy())
        else:
            bv = best_view(self.camera, self.points, self._centre)
            pan, tilt = float(bv.pan[0]), float(bv.tilt[0])
            self.last_margin = float(bv.margin[0])
        self._last = (_wrap(float(pan)), min(max(float(tilt), self._tilt_lo), self._tilt_hi))
        last[:] = c
        return self._last

    def rates(self, centre: np.ndarray, pan: float, tilt: float, base_yaw_rate: float,
              dt: float) -> tuple[float, float]:
        """(pan joint rate, tilt joint rate), rad/s, for one control step of ``dt`` s.

        Args:
            centre: (3,) optical centre, world m (pass the one expected during the step
                for lead).
            pan, tilt: current world pan and tilt, rad.
            base_yaw_rate: robot yaw rate during the step, rad/s.
            dt: control step, s.

        The rates reach the target within the step when the limits allow, else move
        towards it at the limit (pan by the shorter way round).
        """
        if not dt > 0:
            raise ValueError(f"dt: expected a control step > 0 s, got {dt!r}")
        target_pan, target_tilt = self.target(centre)
        pan_rate = _wrap(target_pan - pan) / dt - base_yaw_rate
        tilt_rate = (target_tilt - tilt) / dt
        limit_p, limit_t = self.max_pan_speed, self.max_tilt_speed
        return (min(max(pan_rate, -limit_p), limit_p), min(max(tilt_rate, -limit_t), limit_t))
