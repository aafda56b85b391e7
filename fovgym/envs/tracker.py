"""Pan-tilt tracker: drives the head towards the best view of the feature points.

``fovgym.visibility.best_view`` costs ~40 ms for one optical centre, far too slow for
every env step. On level ground the optical centre is always ``mount_height`` above the
robot's reference point, so the best view depends on the ground position (x, y) alone:
:class:`BestViewField` evaluates ``best_view`` once per layout on a grid (one vectorised
call, cached in memory and on disk) and the tracker interpolates it bilinearly (pan as a
unit vector, so the wrap at +-pi is harmless).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fovgym.rna import cache
from fovgym.scenario import Scenario
from fovgym.visibility import best_view

FIELD_RESOLUTION = 0.1
"""Grid step of the best-view field, m."""
FIELD_PADDING = 0.5
"""How far the field reaches beyond the workspace, m."""
_CACHE_VERSION = "bv1"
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
        key = f"{scenario.content_hash()}-{resolution:.6g}-{_CACHE_VERSION}"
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


def wrap(angle: float) -> float:
    """Angle wrapped to [-pi, pi), rad."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class HeadTracker:
    """Rate commands (pan joint rate, tilt joint rate), rad/s, that bring the head to the
    best view within one control step (the world clips them to its joint speed limits)."""

    field: BestViewField
    control_dt: float          # s
    tilt_limits: tuple[float, float]

    def initial(self, x: float, y: float) -> tuple[float, float]:
        """Best (world pan, tilt) at (x, y), the tilt clipped into the tilt limits, rad."""
        pan, tilt = self.field.target(x, y)
        return pan, min(max(tilt, self.tilt_limits[0]), self.tilt_limits[1])

    def command(self, x: float, y: float, yaw: float, v: float, omega: float,
                pan: float, tilt: float) -> tuple[float, float]:
        """Rates for the next step from the pose predicted one step ahead.

        Args:
            x, y, yaw: current pose, m and rad; v, omega: expected base speed (m/s) and
                yaw rate (rad/s) during the step; pan, tilt: current world pan and tilt, rad.
        """
        dt = self.control_dt
        heading = yaw + 0.5 * omega * dt
        target_pan, target_tilt = self.initial(x + v * dt * math.cos(heading), y + v * dt * math.sin(heading))
        # the world pan turns with the base: subtract the base yaw rate
        pan_rate = wrap(target_pan - pan) / dt - omega
        tilt_rate = (target_tilt - tilt) / dt
        return pan_rate, tilt_rate
