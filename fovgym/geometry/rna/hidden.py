"""Where a feature point is undetectable: exact polygons on the plane of optical centres.

Optical centres move on the plane z = h_c (``camera.mount_height``); their ground positions
are the robot's. Feature point p with marker normal n is undetectable from c
(:mod:`fovgym.geometry.detection`) where c lies outside the *view cone* ``{n . (c - p) >= cos(a) |c - p|}``
(behind the plate or beyond the view angle a), outside the *size sphere* (apparent size
below ``min_marker_px``), or in the *shadow* of an occluder. Each piece is computed, not
sampled on a grid:

- **shadow** of a convex occluder P (a box or a plate) seen from p: the centres c whose
  segment to p meets P are K = {p + t (b - p) : b in P, t >= 1}. K is convex, and the part
  with t <= T is the convex hull of P's 8 vertices and their copies p + T (v - p) (scaling a
  convex set about p by every t in [1, T] sweeps exactly that hull). So the shadow on the
  plane is the plane's section of a 16-point hull: the convex hull of the points where the
  segments between those 16 points cross z = h_c. T = sqrt(R^2 + dz^2) / dist(p, P) reaches
  every centre within the radius R that covers the window: exact there, not approximated.
- **view cone** section: a conic (ellipse, parabola or hyperbola branch). The set is
  convex, so from a point inside it each ray leaves it once, where a quadratic in the ray
  parameter has its first root; the boundary is traced by such rays, refined where
  neighbouring exits lie more than ``TRACE_STEP`` apart, and clipped to the window.
- **size sphere**: ``fx s (n . d) / |d|^2 >= m`` with ``d = c - c_marker`` is the ball
  ``|d - (k/2) n| <= k/2``, ``k = fx s / m``; its section is a disk (a 256-gon inside it).

The only approximations are the chords of the conic and the disk (under 0.2 mm off the curve) and, for a
view cone that meets the window only in a sliver thinner than the window / ``_SEEDS``, that
sliver (counted as undetectable: the region only grows).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from fovgym.core import cache
from fovgym.geometry.detection import Box, DetectionModel, VisibilityModel, parse_model
from fovgym.geometry.rna.region import GRID_RESOLUTION, RNARegion, clean_area

if TYPE_CHECKING:
    from fovgym.geometry.scenario import Scenario

TRACE_STEP = 0.01
"""m: largest gap between neighbouring traced boundary points of a view cone."""
_RAYS = 512                   # initial rays per traced cone section
_REFINE_ROUNDS = 14
_SEEDS = 97                   # grid per side searched for a point inside a cone section
_DISK_SEGMENTS = 64            # per quarter circle
_FAR = 1.0e4                   # m: rays that never leave a cone are stopped here


def _window_polygon(window: tuple[float, float, float, float]) -> shapely.Polygon:
    return shapely.box(*window)


def view_cone_section(point: np.ndarray, normal: np.ndarray, cos_angle: float, height: float,
                      window: tuple[float, float, float, float]) -> BaseGeometry:
    """Centres (x, y) on z = ``height`` inside the window from which ``point`` is seen
    within the view angle: ``n . (c - p) >= cos_angle |c - p|`` and ``n . (c - p) > 0``."""
    win = _window_polygon(window)
    dz = height - point[2]
    if cos_angle <= 1e-12:                                  # the front half-plane
        return _front_half_plane(point, normal, dz, win)
    xs = np.linspace(window[0], window[2], _SEEDS)
    ys = np.linspace(window[1], window[3], _SEEDS)
    gx, gy = np.meshgrid(xs, ys)
    slack = _cone_slack(point, normal, cos_angle, dz, gx.ravel(), gy.ravel())
    best = int(np.argmax(slack))
    if slack[best] <= 0.0:
        return shapely.Polygon()
    origin = np.array([gx.ravel()[best], gy.ravel()[best]])
    reach = float(np.max(np.hypot(np.array(window)[[0, 2, 2, 0]] - origin[0],
                                  np.array(window)[[1, 1, 3, 3]] - origin[1]))) + 1.0
    angles = np.linspace(0.0, 2 * np.pi, _RAYS, endpoint=False)
    exits = _cone_exits(point, normal, cos_angle, dz, origin, angles)
    for _ in range(_REFINE_ROUNDS):
        shown = np.minimum(exits, reach)
        ends = origin + shown[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
        gaps = np.linalg.norm(np.roll(ends, -1, axis=0) - ends, axis=1)
        coarse = gaps > TRACE_STEP
        if not coarse.any():
            break
        nxt = np.roll(angles, -1)
        nxt = np.where(nxt <= angles, nxt + 2 * np.pi, nxt)
        new = 0.5 * (angles[coarse] + nxt[coarse])
        angles = np.concatenate([angles, new % (2 * np.pi)])
        exits = np.concatenate([exits, _cone_exits(point, normal, cos_angle, dz, origin, new)])
        order = np.argsort(angles)
        angles, exits = angles[order], exits[order]
    ends = origin + np.minimum(exits, _FAR)[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    return clean_area(shapely.intersection(shapely.make_valid(shapely.Polygon(ends)), win))


def _cone_slack(point, normal, k, dz, x, y) -> np.ndarray:
    d = np.stack([x - point[0], y - point[1], np.full_like(x, dz)], axis=-1)
    dist = np.maximum(np.linalg.norm(d, axis=-1), 1e-300)
    return d @ normal / dist - k


def _cone_exits(point, normal, k, dz, origin, angles) -> np.ndarray:
    """Distance along each ray from ``origin`` (inside the cone section) to where it
    leaves the section; inf for rays that never leave it."""
    ux, uy = np.cos(angles), np.sin(angles)
    d0 = np.array([origin[0] - point[0], origin[1] - point[1], dz])
    a = float(normal @ d0)                                  # n . d at the origin (> 0)
    b = normal[0] * ux + normal[1] * uy                     # its rate along the ray
    c = d0[0] * ux + d0[1] * uy
    e = float(d0 @ d0)
    qa, qb, qc = b * b - k * k, 2.0 * (a * b - k * k * c), a * a - k * k * e
    # (a + b s)^2 = k^2 (e + 2 c s + s^2) where the ray meets the double cone; the exit is
    # the first positive root on the front nappe (a + b s >= 0)
    exits = np.full(angles.shape, np.inf)
    disc = qb * qb - 4.0 * qa * qc
    real = disc >= 0.0
    root = np.sqrt(np.where(real, disc, 0.0))
    linear = np.abs(qa) < 1e-14
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = np.where(linear, -qc / qb, (-qb - root) / (2.0 * qa))
        r2 = np.where(linear, np.inf, (-qb + root) / (2.0 * qa))
    for r in (r1, r2):
        ok = real & np.isfinite(r) & (r > 0.0) & (a + b * r >= -1e-12)
        exits = np.where(ok & (r < exits), r, exits)
    return exits


def _front_half_plane(point, normal, dz, win) -> BaseGeometry:
    """n . (c - p) > 0 on the plane (the view cone for a 90 degree view angle)."""
    nxy = normal[:2]
    norm = float(np.hypot(*nxy))
    if norm < 1e-12:
        return win if normal[2] * dz > 0.0 else shapely.Polygon()
    xmin, ymin, xmax, ymax = win.bounds
    span = 2.0 * math.hypot(xmax - xmin, ymax - ymin) + float(np.hypot(*(point[:2] - [xmin, ymin])))
    # boundary line: nxy . (c - p_xy) + n_z dz = 0
    foot = point[:2] - (normal[2] * dz / norm**2) * nxy
    along = np.array([-nxy[1], nxy[0]]) / norm
    ahead = nxy / norm
    half = shapely.Polygon([foot - span * along, foot + span * along,
                            foot + span * along + span * ahead, foot - span * along + span * ahead])
    return clean_area(shapely.intersection(half, win))


def size_disk(model: DetectionModel, marker: int, height: float,
              window: tuple[float, float, float, float]) -> BaseGeometry:
    """Centres on z = ``height`` from which marker ``marker`` appears at least
    ``min_marker_px`` large (the whole window when there is no size limit)."""
    win = _window_polygon(window)
    if model.spec.min_marker_px <= 0.0:
        return win
    k = model.fx * model.marker_sizes[marker] / model.spec.min_marker_px
    centre = model.marker_centres[marker] + 0.5 * k * model.marker_normals[marker]
    dz = height - centre[2]
    if abs(dz) >= 0.5 * k:
        return shapely.Polygon()
    radius = math.sqrt(0.25 * k * k - dz * dz)
    return clean_area(shapely.intersection(shapely.Point(centre[:2]).buffer(radius, quad_segs=_DISK_SEGMENTS), win))


def shadow(point: np.ndarray, box: Box, height: float, reach: float) -> BaseGeometry:
    """Centres on z = ``height`` whose segment to ``point`` meets the convex solid ``box``,
    exact within ``reach`` m (horizontally) of the point."""
    vertices = box.vertices()
    nearest = float(box.distance(point[None])[0])
    scale = max(2.0, 1.01 * math.hypot(reach, height - point[2]) / max(nearest, 1e-9))
    cloud = np.concatenate([vertices, point + scale * (vertices - point)])     # (16, 3)
    side = cloud[:, 2] - height
    ia, ib = np.triu_indices(len(cloud), k=1)
    cross = side[ia] * side[ib] < 0.0
    t = side[ia[cross]] / (side[ia[cross]] - side[ib[cross]])
    hits = cloud[ia[cross], :2] + t[:, None] * (cloud[ib[cross], :2] - cloud[ia[cross], :2])
    pts = np.concatenate([hits, cloud[np.abs(side) <= 1e-12, :2]])
    if len(pts) < 3:
        return shapely.Polygon()
    return clean_area(shapely.convex_hull(shapely.multipoints(pts)))


def hidden_polygons(model: DetectionModel, height: float,
                    window: tuple[float, float, float, float]) -> list[BaseGeometry]:
    """Per feature point: the centres (x, y) on z = ``height`` inside the window from which
    it is undetectable (shapely geometries, world frame, m)."""
    win = _window_polygon(window)
    corners = np.array(window)[[0, 2, 2, 0]], np.array(window)[[1, 1, 3, 3]]
    cos_angle = math.cos(model.spec.max_view_angle)
    disks = [size_disk(model, m, height, window) for m in range(len(model.marker_sizes))]
    out = []
    for j, p in enumerate(model.points):
        seen = view_cone_section(p, model.normals[j], cos_angle, height, window)
        seen = shapely.intersection(seen, disks[model.marker_of[j]])
        parts = [shapely.difference(win, seen)]
        reach = float(np.max(np.hypot(corners[0] - p[0], corners[1] - p[1]))) + 1.0
        for k, box in enumerate(model.boxes):
            if model.hides[j, k]:
                parts.append(shadow(p, box, height, reach))
        out.append(clean_area(shapely.intersection(shapely.union_all(parts), win)))
    return out


HIDDEN_VERSION = 1
"""Bump when the hidden region's answers change (its disk cache keys on it)."""
_MEMORY: dict[str, BaseGeometry] = {}


def hidden_region(scenario: "Scenario", use_cache: bool = True) -> BaseGeometry:
    """Robot positions (x, y) in the workspace from which some feature point of
    ``scenario`` is undetectable, whatever the pan/tilt (shapely geometry, world frame, m).

    Cached in memory and on disk by a hash of the camera, markers, obstacles, detection
    limits and workspace."""
    key = (scenario.content_hash(("camera", "markers", "workspace", "obstacles", "detection"))
           + f"-hidden-v{HIDDEN_VERSION}")
    if use_cache:
        hit = _MEMORY.get(key)
        if hit is None:
            stored = cache.load("hidden", key)
            if stored is not None and "wkb" in stored:
                try:
                    hit = shapely.from_wkb(stored["wkb"].tobytes())
                except shapely.errors.GEOSException:
                    hit = None
        if hit is not None:
            _MEMORY[key] = hit
            return hit
    model = DetectionModel.from_scenario(scenario)
    region = clean_area(shapely.union_all(hidden_polygons(model, scenario.camera.mount_height, scenario.workspace)))
    if use_cache:
        cache.store("hidden", key, {"wkb": np.frombuffer(shapely.to_wkb(region), dtype=np.uint8)})
        _MEMORY[key] = region
    return region


def with_camera_model(region: RNARegion, scenario: "Scenario", model: "VisibilityModel | str",
                      use_cache: bool = True) -> RNARegion:
    """``region`` (a FOV-only region of ``scenario``) under the visibility ``model``: itself
    for "fov"; for "camera", its RNA united with :func:`hidden_region`."""
    model = parse_model(model)
    if model is VisibilityModel.FOV:
        return region
    start = time.perf_counter()
    hidden = hidden_region(scenario, use_cache=use_cache)
    rna = clean_area(shapely.union(region.rna, hidden))
    timings = dict(region.timings, hidden_s=time.perf_counter() - start)
    return replace(region, rna=rna, hidden=hidden, model=model.value, timings=timings, _shared={})


@dataclass(frozen=True)
class DetectabilityGrid:
    """Which feature points are detectable from the optical centre above each cell of a
    grid over the workspace (the envs' per-step look-up: no geometry per step).

    Cell (row j, column i) covers ``origin + resolution * ([i, i + 1), [j, j + 1))`` (world
    x, y, m); its verdict is the exact one at the cell's centre (the hidden polygons, so
    within one cell of a shadow's edge it can differ from :func:`fovgym.geometry.detection.detectable`
    at the robot's true position). ``bits`` packs the (ny, nx, points) booleans along the
    last axis (``numpy.packbits``, little bit order). Positions outside the grid read the
    nearest cell (the robot leaves the workspace only when its episode ends)."""

    origin: np.ndarray
    resolution: float
    points: int
    bits: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.bits.shape[0], self.bits.shape[1]

    def cells(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) of the cells holding world points (x, y), m, clipped to the grid."""
        ny, nx = self.shape
        i = np.clip(np.floor((np.asarray(x) - self.origin[0]) / self.resolution).astype(np.intp), 0, nx - 1)
        j = np.clip(np.floor((np.asarray(y) - self.origin[1]) / self.resolution).astype(np.intp), 0, ny - 1)
        return j, i

    def lookup(self, x: "np.ndarray | float", y: "np.ndarray | float") -> np.ndarray:
        """(..., points) bool: detectable from above world points (x, y), m."""
        j, i = self.cells(x, y)
        return np.unpackbits(self.bits[j, i], axis=-1, count=self.points, bitorder="little").astype(bool)


GRID_VERSION = 1
"""Bump when the detectability grid's answers change (its disk cache keys on it)."""


def detectability_grid(scenario: "Scenario", resolution: float = GRID_RESOLUTION,
                       use_cache: bool = True) -> DetectabilityGrid:
    """The :class:`DetectabilityGrid` of ``scenario`` over its workspace at ``resolution`` m
    (default the region grid's 2.5 cm), from the exact hidden polygons. Cached in memory and
    on disk like :func:`hidden_region`."""
    key = (scenario.content_hash(("camera", "markers", "workspace", "obstacles", "detection"))
           + f"-{resolution:.6g}-detect-v{GRID_VERSION}-hidden-v{HIDDEN_VERSION}")
    xmin, ymin, xmax, ymax = scenario.workspace
    origin = np.array([xmin, ymin], dtype=np.float64)
    points = len(scenario.feature_points())
    if use_cache:
        hit = _GRIDS.get(key)
        if hit is None:
            stored = cache.load("detect", key)
            if stored is not None and "bits" in stored and stored["bits"].ndim == 3:
                hit = DetectabilityGrid(origin, float(resolution), points, stored["bits"])
        if hit is not None:
            _GRIDS[key] = hit
            return hit
    nx = int(math.ceil((xmax - xmin) / resolution - 1e-9))
    ny = int(math.ceil((ymax - ymin) / resolution - 1e-9))
    cx = xmin + resolution * (np.arange(nx) + 0.5)
    cy = ymin + resolution * (np.arange(ny) + 0.5)
    gx, gy = np.meshgrid(cx, cy)
    model = DetectionModel.from_scenario(scenario)
    seen = np.ones((ny, nx, points), dtype=bool)
    for k, polygon in enumerate(hidden_polygons(model, scenario.camera.mount_height, scenario.workspace)):
        if not polygon.is_empty:
            shapely.prepare(polygon)
            seen[..., k] = ~shapely.contains_xy(polygon, gx, gy)
    grid = DetectabilityGrid(origin, float(resolution), points, np.packbits(seen, axis=-1, bitorder="little"))
    if use_cache:
        cache.store("detect", key, {"bits": grid.bits})
        _GRIDS[key] = grid
    return grid


_GRIDS: dict[str, DetectabilityGrid] = {}
