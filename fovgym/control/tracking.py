"""The pan-tilt head tracker (one implementation for the env and the planners).

Angles in rad, rates in rad/s, world frame. Pan psi is the world yaw of the optical axis;
the pan *joint* angle is psi minus the robot yaw, so the pan joint rate is the world pan
rate minus the base yaw rate. Tilt is the elevation of the optical axis (positive up) and
equals the tilt joint angle.

The target is the best view of the feature points. :func:`fovgym.geometry.visibility.best_view`
costs a few ms for a single optical centre, too slow for every env step. On level
ground the optical centre is always ``mount_height`` above the robot's reference point,
so the best view depends on the ground position (x, y) alone: :class:`BestViewField`
evaluates ``best_view`` once per layout on a grid (one vectorised call, cached in memory
and on disk) and interpolates it bilinearly (pan as a unit vector, so the wrap at +-pi is
harmless). :meth:`PanTiltTracker.for_scenario` builds a tracker on that field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from fovgym.core import cache
from fovgym.core.angles import wrap_angle
from fovgym.geometry.scenario import CameraConfig, Scenario
from fovgym.geometry.visibility import BEST_VIEW_VERSION, best_view
from fovgym.sim.motion import MotionConfig, predict_one

ViewFunction = Callable[[np.ndarray], "tuple[float, float]"]
"""Optical centre (3,) world m -> best (world pan, tilt), rad."""

FIELD_RESOLUTION = 0.1
"""Grid step of the best-view field, m."""
FIELD_PADDING = 0.5
"""How far the field reaches beyond the workspace, m."""
_CACHE_VERSION = "bv1"  # bump when the field's format changes (best_view changes: BEST_VIEW_VERSION)
_MEMORY: dict[str, "BestViewField"] = {}


@dataclass
class BestViewField:
    """Best-view pan psi and tilt tau (rad, world) for optical centres above a ground grid.

    Node (row j, column i) lies at ``origin + resolution * (i, j)``.
    """

    origin: np.ndarray          # (2,) m
    resolution: float           # m
    cos_pan: np.ndarray         # (ny, nx)
    sin_pan: np.ndarray         # (ny, nx)
    tilt: np.ndarray            # (ny, nx) rad

    @classmethod
    def for_scenario(cls, scenario: Scenario, resolution: float = FIELD_RESOLUTION) -> "BestViewField":
        """The field of ``scenario`` (camera and markers), cached by their content hash."""
        key = f"{scenario.content_hash()}-{resolution:.6g}-{_CACHE_VERSION}-best_view{BEST_VIEW_VERSION}"
        hit = _MEMORY.get(key)
        if hit is None:
            stored = cache.load("bestview", key)
            hit = cls(**stored, resolution=resolution) if stored is not None else None
        if hit is None:
            hit = cls.compute(scenario, resolution)
            cache.store("bestview", key, {"origin": hit.origin, "cos_pan": hit.cos_pan,
                                          "sin_pan": hit.sin_pan, "tilt": hit.tilt})
        _MEMORY[key] = hit
        return hit

    @classmethod
    def compute(cls, scenario: Scenario, resolution: float) -> "BestViewField":
        xmin, ymin, xmax, ymax = scenario.workspace
        pad = FIELD_PADDING
        xs = np.arange(xmin - pad, xmax + pad + 0.5 * resolution, resolution)
        ys = np.arange(ymin - pad, ymax + pad + 0.5 * resolution, resolution)
        gx, gy = np.meshgrid(xs, ys)
        centres = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, scenario.camera.mount_height)], axis=1)
        bv = best_view(scenario.camera, scenario.feature_points(), centres)
        shape = gx.shape
        return cls(origin=np.array([xs[0], ys[0]]), resolution=float(resolution),
                   cos_pan=np.cos(bv.pan).reshape(shape), sin_pan=np.sin(bv.pan).reshape(shape),
                   tilt=bv.tilt.reshape(shape))

    def target(self, x: float, y: float) -> tuple[float, float]:
        """Interpolated best (pan, tilt), rad, for the optical centre above ground point (x, y), m.
        Points outside the grid take the nearest edge value."""
        ny, nx = self.tilt.shape
        fx = min(max((x - self.origin[0]) / self.resolution, 0.0), nx - 1.0)
        fy = min(max((y - self.origin[1]) / self.resolution, 0.0), ny - 1.0)
        i, j = min(int(fx), nx - 2), min(int(fy), ny - 2)
        ax, ay = fx - i, fy - j
        w = ((1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay)

        def lerp(a: np.ndarray) -> float:
            return w[0] * a[j, i] + w[1] * a[j, i + 1] + w[2] * a[j + 1, i] + w[3] * a[j + 1, i + 1]

        return math.atan2(lerp(self.sin_pan), lerp(self.cos_pan)), float(lerp(self.tilt))




class PanTiltTracker:
    """Drives the head towards the best view of ``points`` within the joint speed limits.

    Args:
        camera: the camera (apertures, image size, tilt limits).
        points: (N, 3) feature points, world frame, m (copied once).
        max_pan_rate: pan joint speed limit, rad/s.
        max_tilt_rate: tilt joint speed limit, rad/s.
        refresh_distance: recompute the best view only when the optical centre has moved
            more than this since the last computation, m (0: every call).
        view: optional replacement for ``best_view``: centre (3,) -> (world pan, tilt).
    """

    def __init__(self, camera: CameraConfig, points: np.ndarray, max_pan_rate: float, max_tilt_rate: float,
                 *, refresh_distance: float = 0.005, view: ViewFunction | None = None,
                 motion: MotionConfig | None = None):
        pts = np.array(points, dtype=np.float64, copy=True).reshape(-1, 3)
        if len(pts) == 0 or not np.all(np.isfinite(pts)):
            raise ValueError("points: expected at least one finite (x, y, z) feature point")
        for name, value in (("max_pan_rate", max_pan_rate), ("max_tilt_rate", max_tilt_rate)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a finite value > 0 rad/s, got {value!r}")
        if not (math.isfinite(refresh_distance) and refresh_distance >= 0):
            raise ValueError(f"refresh_distance: expected a finite value >= 0 m, got {refresh_distance!r}")
        pts.setflags(write=False)
        self.camera = camera
        self.points = pts
        self.max_pan_rate = float(max_pan_rate)
        self.max_tilt_rate = float(max_tilt_rate)
        self.refresh_distance = float(refresh_distance)
        self._view = view
        self.motion = motion
        """The robot's motion model, for :meth:`step_rates` (None: feed the command forward)."""
        self._tilt_lo, self._tilt_hi = (float(t) for t in camera.tilt_limits)
        self._centre = np.zeros((1, 3))           # reused input buffer for best_view
        self._lead = np.array([0.0, 0.0, float(camera.mount_height)])   # reused by step_rates
        self._last_centre = np.full(3, np.nan)
        self._last = (0.0, 0.0)
        self.last_margin: float = float("nan")
        """Smallest pixel margin of the last computed best view (NaN with a custom ``view``)."""

    @classmethod
    def for_scenario(cls, scenario: Scenario, max_pan_rate: float, max_tilt_rate: float,
                     resolution: float = FIELD_RESOLUTION, motion: MotionConfig | None = None) -> "PanTiltTracker":
        """A tracker whose targets come from the scenario's cached :class:`BestViewField`
        (a few microseconds per call)."""
        field = BestViewField.for_scenario(scenario, resolution)
        return cls(scenario.camera, scenario.feature_points(), max_pan_rate, max_tilt_rate,
                   refresh_distance=0.0, view=lambda c: field.target(c[0], c[1]), motion=motion)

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
            pan, tilt = self._view(c)
        else:
            bv = best_view(self.camera, self.points, self._centre)
            pan, tilt = float(bv.pan[0]), float(bv.tilt[0])
            self.last_margin = float(bv.margin[0])
        self._last = (wrap_angle(float(pan)), min(max(float(tilt), self._tilt_lo), self._tilt_hi))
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
        pan_rate = wrap_angle(target_pan - pan) / dt - base_yaw_rate
        tilt_rate = (target_tilt - tilt) / dt
        limit_p, limit_t = self.max_pan_rate, self.max_tilt_rate
        return (min(max(pan_rate, -limit_p), limit_p), min(max(tilt_rate, -limit_t), limit_t))

    def step_rates(self, state: Any, v: float, omega: float, dt: float) -> tuple[float, float]:
        """(pan joint rate, tilt joint rate), rad/s, for the control step about to start from
        ``state`` (x, y m; yaw rad; v m/s; omega rad/s; pan, tilt_joint rad: a RobotState)
        under the base command ``(v m/s, omega rad/s)``, aimed at the best view from the optical
        centre expected at the end of the step, where the step's margins are measured (lead).
        The one place the env's tracker head and the planners' head commands are computed.

        With the robot's motion model (``motion``), the end pose is predicted by it
        (:func:`fovgym.sim.motion.predict_one`) and the pan joint rate cancels the base's predicted
        turn exactly: from standstill the base turns far less than the commanded rate (its
        wheels are torque-limited), so feeding the command forward overturned the head and
        lost points on the first step. Without it, the base is assumed to reach the commanded
        speed at once (the average of the current and commanded speed over the step) and the
        commanded yaw rate is fed forward."""
        lead = self._lead
        if self.motion is None:
            heading = state.yaw + 0.5 * omega * dt
            travel = 0.5 * (state.v + v) * dt
            lead[0] = state.x + travel * math.cos(heading)
            lead[1] = state.y + travel * math.sin(heading)
            return self.rates(lead, state.pan, state.tilt_joint, omega, dt)
        dx, dy, turn = predict_one(self.motion, state.yaw, state.v, state.omega, v, omega)
        lead[0], lead[1] = state.x + dx, state.y + dy
        return self.rates(lead, state.pan, state.tilt_joint, turn / dt, dt)
