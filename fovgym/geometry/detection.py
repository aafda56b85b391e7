"""Which feature points the camera can detect from an optical centre (pure numpy).

The camera model of the v1 env ids (docs/environments/index.md, "Versions"): a feature point counts as seen when
it is *detectable* from the optical centre and its projection lies inside the image. The
detectability of point j from centre c depends on the position c only, never on pan or
tilt. All of these must hold:

- **one-sided plates, view angle**: c lies in front of the point's marker plane and the
  angle between the marker normal n and the direction from the point to c is at most
  ``DetectionConfig.max_view_angle`` (``n . (c - p) >= cos(max_view_angle) |c - p|``, and > 0);
- **occlusion**: the open segment from the point to c enters no occluder: the obstacle
  boxes (footprint rectangle with yaw, z from 0 to ``height``) and the marker plates (the
  square with its quiet zone, ``Marker.plate_box()``, as the PyBullet world builds them).
  An occluder that touches the point (closer than ``TOUCH_DISTANCE``) is not taken to hide
  it: that is the point's own plate, or a box the marker is mounted flush on, both behind
  the point, where the view-angle test already decides;
- **apparent size** (off by default): fx * size * cos(angle) / distance >= ``min_marker_px``,
  with the angle and the distance of c to the *marker's centre* (a detector sees a
  marker whole, so every point of one marker shares this verdict).

Frames and units: world frame, z up, m and rad; fx in px (:class:`fovgym.geometry.camera.CameraConfig`).
The exact ground-plane regions where a point is undetectable are in :mod:`fovgym.geometry.rna.hidden`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import numpy as np

from fovgym.core.deprecation import renamed

if TYPE_CHECKING:
    from fovgym.geometry.scenario import Scenario

DEFAULT_MAX_VIEW_ANGLE = 1.309
"""rad (75 deg): fiducial detectors lose tags beyond roughly 60-80 degrees off-axis."""
TOUCH_DISTANCE = 1e-3
"""m: an occluder this close to a feature point is not taken to hide it (see module notes)."""
_CHUNK = 4096                  # centres per block of the batched segment-box test


class VisibilityModel(str, Enum):
    """What "in view" means. ``FOV``: the paper's model, a point is in view when it projects
    inside the image (v0 ids). ``CAMERA``: it must also be detectable (v1 ids)."""

    FOV = "fov"
    CAMERA = "camera"


def parse_model(value: "VisibilityModel | str", name: str = "model") -> VisibilityModel:
    """``value`` as a :class:`VisibilityModel`; ValueError naming ``name`` and the choices."""
    try:
        return VisibilityModel(value)
    except ValueError:
        allowed = ", ".join(repr(m.value) for m in VisibilityModel)
        raise ValueError(f"{name}: expected one of {allowed}, got {value!r}") from None


@dataclass(frozen=True)
class DetectionConfig:
    """Detector limits of the camera model (scenario section ``detection:``).

    Attributes:
        max_view_angle: largest angle between a marker's normal and the direction from a
            feature point to the optical centre, rad, in (0, pi/2].
        min_marker_px: smallest apparent marker size fx * size * cos(angle) / distance, px,
            >= 0 (0: no size limit).
    """

    max_view_angle: float = DEFAULT_MAX_VIEW_ANGLE
    min_marker_px: float = 0.0


V2_DETECTION = DetectionConfig(max_view_angle=1.5533, min_marker_px=18.0)
"""The detector limits of the v2 random family (``layout.detection`` of FovNavRandom-v2),
calibrated against OpenCV's AprilTag 36h11 detector on PyBullet renders
(``nice -n 10 python scripts/calibrate_detection.py``; docs/detection.md and
docs/detection_calibration_tables.md): of the pairs (max_view_angle 50-89 deg, min_marker_px 0-60
px), the one agreeing best with OpenCV on 600 (frame, marker) pairs of random v2 views among
those under which OpenCV decodes at least 97% of the markers the model calls detectable.
89 deg (1.5533 rad) and 18 px: the size limit, whose apparent size already carries the
cos(angle), does the work; the sweep alone picks 86 deg and 20 px. On held-out views the model
agrees with OpenCV on 93.4% of the pairs (random v2 layouts; 96.3% on the shipped scenarios)
and OpenCV decodes 95.6% (97.2%) of what it calls detectable; the rest is the 320 px cameras'
10-20 px tags and quiet zones cut by the image edge (docs/detection.md)."""


@dataclass(frozen=True)
class Box:
    """An oriented box: ``centre`` (3,) m, ``axes`` (3, 3) whose rows are its unit axes in
    the world frame, ``half`` (3,) half extents along them, m."""

    centre: np.ndarray
    axes: np.ndarray
    half: np.ndarray

    def vertices(self) -> np.ndarray:
        """(8, 3) corners, world frame, m."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        return self.centre + (signs * self.half) @ self.axes

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(K,) Euclidean distance of world points (K, 3) to the closed box, m (0 inside)."""
        local = (np.asarray(points, dtype=np.float64) - self.centre) @ self.axes.T
        return np.linalg.norm(np.maximum(np.abs(local) - self.half, 0.0), axis=-1)


@dataclass(frozen=True)
class DetectionModel:
    """The arrays :func:`detectable` needs, gathered once from a scenario.

    Attributes:
        points: (N, 3) feature points, world frame, m.
        normals: (N, 3) unit normal of each point's marker.
        marker_of: (N,) index of each point's marker.
        marker_centres, marker_normals, marker_sizes: (K, 3), (K, 3), (K,) per marker.
        boxes: the occluders (obstacle boxes first, then marker plates).
        hides: (N, len(boxes)) bool, False where an occluder touches the point.
        spec: the detector limits; fx: the camera's focal length, px.
    """

    points: np.ndarray
    normals: np.ndarray
    marker_of: np.ndarray
    marker_centres: np.ndarray
    marker_normals: np.ndarray
    marker_sizes: np.ndarray
    boxes: tuple[Box, ...]
    hides: np.ndarray
    spec: DetectionConfig
    fx: float

    @classmethod
    def from_scenario(cls, scenario: "Scenario") -> "DetectionModel":
        markers = scenario.markers
        per_marker = [m.feature_points() for m in markers]
        points = np.concatenate(per_marker, axis=0)
        marker_of = np.concatenate([np.full(len(p), i) for i, p in enumerate(per_marker)])
        marker_normals = np.array([m.normal for m in markers], dtype=np.float64)
        boxes = tuple(o.box() for o in scenario.obstacles) + tuple(m.plate_box() for m in markers)
        hides = np.ones((len(points), len(boxes)), dtype=bool)
        for k, box in enumerate(boxes):
            hides[:, k] = box.distance(points) >= TOUCH_DISTANCE
        return cls(points=points, normals=marker_normals[marker_of], marker_of=marker_of,
                   marker_centres=np.array([m.center for m in markers], dtype=np.float64),
                   marker_normals=marker_normals,
                   marker_sizes=np.array([m.size for m in markers], dtype=np.float64),
                   boxes=boxes, hides=hides, spec=scenario.detection, fx=float(scenario.camera.fx))

    # ------------------------------------------------------------------ the three tests
    def facing(self, centres: np.ndarray) -> np.ndarray:
        """(M, N) bool: in front of the point's plate within the view angle."""
        d = centres[:, None, :] - self.points[None, :, :]
        along = np.einsum("mnk,nk->mn", d, self.normals)
        dist = np.linalg.norm(d, axis=-1)
        return (along > 0.0) & (along >= math.cos(self.spec.max_view_angle) * dist - 1e-12)

    def large_enough(self, centres: np.ndarray) -> np.ndarray:
        """(M, N) bool: the point's marker appears at least ``min_marker_px`` large."""
        if self.spec.min_marker_px <= 0.0:
            return np.ones((len(centres), len(self.points)), dtype=bool)
        d = centres[:, None, :] - self.marker_centres[None, :, :]
        along = np.einsum("mkc,kc->mk", d, self.marker_normals)
        dist2 = np.maximum(np.einsum("mkc,mkc->mk", d, d), 1e-300)
        apparent = self.fx * self.marker_sizes * along / dist2          # fx s cos(angle) / dist
        return (apparent >= self.spec.min_marker_px)[:, self.marker_of]

    def unoccluded(self, centres: np.ndarray) -> np.ndarray:
        """(M, N) bool: the segment from each point to each centre enters no occluder."""
        clear = np.ones((len(centres), len(self.points)), dtype=bool)
        for k, box in enumerate(self.boxes):
            rows = self.hides[:, k]
            if not rows.any():
                continue
            pts = (self.points[rows] - box.centre) @ box.axes.T                  # (n, 3) box frame
            for start in range(0, len(centres), _CHUNK):
                cen = (centres[start:start + _CHUNK] - box.centre) @ box.axes.T   # (m, 3)
                clear[start:start + _CHUNK, rows] &= ~_segment_enters_box(pts, cen, box.half)
        return clear

    def detectable(self, centres: np.ndarray) -> np.ndarray:
        """(M, N) bool for optical centres (M, 3), world frame, m."""
        centres = _as_centres(centres)
        return self.facing(centres) & self.large_enough(centres) & self.unoccluded(centres)


def _segment_enters_box(points: np.ndarray, centres: np.ndarray, half: np.ndarray) -> np.ndarray:
    """(m, n) bool: the segment from ``points[j]`` to ``centres[i]`` (box frame) passes
    through the open box ``|x_k| < half_k`` (slab test; a touch of the boundary does not count)."""
    d = centres[:, None, :] - points[None, :, :]                        # (m, n, 3)
    b = np.broadcast_to(points[None, :, :], d.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - b) / d
        t2 = (half - b) / d
    parallel = d == 0.0
    inside_slab = np.abs(b) < half
    lo = np.where(parallel, np.where(inside_slab, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(parallel, np.where(inside_slab, np.inf, -np.inf), np.maximum(t1, t2))
    enter = np.maximum(lo.max(axis=-1), 0.0)
    leave = np.minimum(hi.min(axis=-1), 1.0)
    return leave - enter > 1e-12


def _as_centres(centres) -> np.ndarray:
    arr = np.asarray(centres, dtype=np.float64)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"centres: expected optical centres of shape (M, 3), m, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("centres: expected finite coordinates, got NaN or inf")
    return arr


def detectable(scenario: "Scenario", centres: np.ndarray) -> np.ndarray:
    """(M, N) bool: which of the scenario's N feature points the camera can detect from
    each optical centre (M, 3), world frame, m (see the module notes for the three tests).

    A point is *visible* when it is detectable and projects inside the image."""
    return DetectionModel.from_scenario(scenario).detectable(centres)

__getattr__ = renamed(__name__, {'DetectionSpec': 'DetectionConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
