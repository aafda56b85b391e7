"""RNARegion: the ground-plane regions RNA, RNH and RNV and fast queries on them.

Exact queries (``contains``, ``signed_distance``) go through shapely and are meant for
batches. The env's per-step queries (``lookup``, ``raster``) read a precomputed fine
occupancy grid and signed-distance transform instead: a few array look-ups, no shapely.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable, Hashable

import numpy as np
import shapely
from scipy import ndimage
from shapely.geometry.base import BaseGeometry

GRID_RESOLUTION = 0.025
"""Cell size of the fine occupancy / distance grid, m."""
GRID_PADDING = 3.0
"""How far the grid reaches beyond the workspace, m (the egocentric raster looks out)."""
FAR = 10.0
"""Signed distance reported far from any region (and everywhere when RNA is empty), m."""
GRID_DECIDES = 0.1
"""m: :meth:`RNARegion.clear_of` trusts the grid's signed distance this far from the
threshold. The grid's own error is half a cell (its distance transform) plus up to a cell's
diagonal between a point and its cell's centre, under 0.06 m at the 0.025 m grid; the rest
is margin."""
MIN_AREA = 1e-12
"""Area below which a region counts as empty, m^2."""


@dataclass
class DistanceGrid:
    """RNA occupancy and signed distance (m, negative inside) on a regular grid.

    Cell (row j, column i) has its centre at ``origin + resolution * (i + 0.5, j + 0.5)``.
    ``direction`` holds the unit vector (world frame) from each cell towards the nearest
    point of the RNA boundary.
    """

    origin: np.ndarray
    resolution: float
    inside: np.ndarray          # (ny, nx) bool
    sdf: np.ndarray             # (ny, nx) float32, m
    direction: np.ndarray       # (ny, nx, 2) float32

    @classmethod
    def build(cls, geom: BaseGeometry, bounds: tuple[float, float, float, float],
              resolution: float = GRID_RESOLUTION) -> "DistanceGrid":
        xmin, ymin, xmax, ymax = bounds
        nx = int(np.ceil((xmax - xmin) / resolution))
        ny = int(np.ceil((ymax - ymin) / resolution))
        origin = np.array([xmin, ymin])
        cx = xmin + resolution * (np.arange(nx) + 0.5)
        cy = ymin + resolution * (np.arange(ny) + 0.5)
        gx, gy = np.meshgrid(cx, cy)
        if geom.is_empty:
            inside = np.zeros((ny, nx), dtype=bool)
            sdf = np.full((ny, nx), FAR, dtype=np.float32)
            return cls(origin, resolution, inside, sdf, np.zeros((ny, nx, 2), np.float32))
        shapely.prepare(geom)
        inside = shapely.contains_xy(geom, gx, gy)
        outside_dist = ndimage.distance_transform_edt(~inside) if inside.any() else np.full(inside.shape, FAR)
        inside_dist = ndimage.distance_transform_edt(inside) if (~inside).any() else np.full(inside.shape, FAR)
        # distance from a cell centre to the boundary is about half a cell less than the
        # centre-to-centre distance to the nearest cell of the other kind
        sdf = np.where(inside, -(inside_dist - 0.5), outside_dist - 0.5) * resolution
        sdf = np.clip(sdf, -FAR, FAR).astype(np.float32)
        grad_y, grad_x = np.gradient(sdf.astype(np.float64), resolution)
        norm = np.maximum(np.hypot(grad_x, grad_y), 1e-9)
        sign = np.where(inside, 1.0, -1.0)      # outside: downhill; inside: uphill
        direction = np.stack([sign * grad_x / norm, sign * grad_y / norm], axis=-1).astype(np.float32)
        return cls(origin, resolution, inside, sdf, direction)

    def cell_index(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(row, column, valid) of the cells holding world points ``xy`` (..., 2)."""
        ij = np.floor((xy - self.origin) / self.resolution).astype(np.intp)
        ny, nx = self.inside.shape
        valid = (ij[..., 0] >= 0) & (ij[..., 0] < nx) & (ij[..., 1] >= 0) & (ij[..., 1] < ny)
        return np.clip(ij[..., 1], 0, ny - 1), np.clip(ij[..., 0], 0, nx - 1), valid


@dataclass(frozen=True)
class RNARegion:
    """Regions on the ground plane (world x, y in m) where the camera cannot keep all
    feature points in view: ``rnh`` (horizontal constraint), ``rnv`` (vertical) and ``rna``
    (both together). ``method`` says how they were built ("analytic", "exact" or
    "conservative"); ``margin_grid`` optionally holds the best-view margin grid (xs, ys,
    margin px).

    ``model`` is the visibility model (:class:`fovgym.geometry.detection.VisibilityModel` value):
    "fov", the paper's (a point is in view when it projects inside the image), or
    "camera", where ``hidden`` holds the positions from which some feature point is
    undetectable (behind its plate, beyond the view angle, too small, or occluded) and
    ``rna`` is the FOV region united with it. ``rnh`` and ``rnv`` stay the FOV ones."""

    rna: BaseGeometry
    rnh: BaseGeometry
    rnv: BaseGeometry
    workspace: tuple[float, float, float, float]
    method: str
    margin_grid: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    timings: dict[str, float] = field(default_factory=dict)
    model: str = "fov"
    hidden: BaseGeometry = field(default_factory=shapely.Polygon)
    _shared: dict = field(default_factory=dict, compare=False, repr=False)
    """Lazily built data shared by the copies of one region (the distance grid)."""

    def with_timings(self, **timings: float) -> "RNARegion":
        """A copy reporting other timings; it shares this region's grid."""
        return replace(self, timings=dict(timings))

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """(K, 2) world points, m -> (K,) bool: inside RNA (exact, shapely)."""
        xy = as_points_2d(xy)
        return shapely.contains_xy(self.rna, xy[:, 0], xy[:, 1])

    def signed_distance(self, xy: np.ndarray) -> np.ndarray:
        """(K, 2) world points -> (K,) distance to the RNA boundary, m, negative inside.
        Empty RNA gives ``FAR`` everywhere."""
        xy = as_points_2d(xy)
        if self.rna.is_empty:
            return np.full(len(xy), FAR)
        d = shapely.distance(self.rna.boundary, shapely.points(xy))
        return np.where(self.contains(xy), -d, d)

    def clear_of(self, xy: np.ndarray, clearance: float) -> np.ndarray:
        """(K, 2) world points -> (K,) bool: ``signed_distance(xy) > clearance``, decided on
        the distance grid where it is far from the threshold (its error is within a cell,
        :data:`GRID_DECIDES`) and exactly (shapely) only for the points near it: the same
        answer as the exact test, at a fraction of its cost."""
        xy = as_points_2d(xy)
        if self.rna.is_empty:
            return np.full(len(xy), FAR > clearance)
        g = self.grid
        rows, cols, valid = g.cell_index(xy)
        coarse = np.where(valid, g.sdf[rows, cols], np.nan)
        sure = valid & (np.abs(coarse - clearance) > GRID_DECIDES)
        out = np.where(sure, coarse > clearance, False)
        unsure = np.flatnonzero(~sure)
        if unsure.size:
            out[unsure] = self.signed_distance(xy[unsure]) > clearance
        return out

    def memo(self, key: Hashable, make: Callable[[], Any]) -> Any:
        """A value computed once per region (shared by its copies), e.g. a planner's free
        space: ``make()`` the first time ``key`` is asked for."""
        store = self._shared.setdefault("memo", {})
        if key not in store:
            store[key] = make()
        return store[key]

    # ------------------------------------------------------------------ fast grid queries
    @property
    def grid(self) -> DistanceGrid:
        """The fine occupancy / signed-distance grid (built once, on first use)."""
        if "grid" not in self._shared:
            xmin, ymin, xmax, ymax = self.workspace
            pad = GRID_PADDING
            self._shared["grid"] = DistanceGrid.build(self.rna, (xmin - pad, ymin - pad, xmax + pad, ymax + pad))
        return self._shared["grid"]

    def lookup(self, x: float, y: float) -> tuple[bool, float, np.ndarray]:
        """Grid look-up at one world point: (inside RNA, signed distance m, unit world
        direction towards the nearest boundary point). Outside the grid: (False, FAR, 0)."""
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ValueError(f"x, y: expected finite coordinates, got ({x}, {y})")
        g = self.grid
        i = int((x - g.origin[0]) // g.resolution)
        j = int((y - g.origin[1]) // g.resolution)
        ny, nx = g.inside.shape
        if not (0 <= i < nx and 0 <= j < ny):
            return False, FAR, np.zeros(2, np.float32)
        return bool(g.inside[j, i]), float(g.sdf[j, i]), g.direction[j, i]

    def raster(self, x: float, y: float, yaw: float, offsets: np.ndarray,
               out: np.ndarray | None = None) -> np.ndarray:
        """Egocentric RNA occupancy (1.0 inside) sampled at robot-frame cell centres.

        Args:
            x, y, yaw: robot pose in the world, m and rad.
            offsets: (..., 2) cell centres in the robot frame (forward, left), m; see
                :func:`raster_offsets`.
            out: optional float32 array of shape offsets.shape[:-1] to fill.
        """
        c, s = np.cos(yaw), np.sin(yaw)
        world = np.empty(offsets.shape, dtype=np.float64)
        world[..., 0] = x + c * offsets[..., 0] - s * offsets[..., 1]
        world[..., 1] = y + s * offsets[..., 0] + c * offsets[..., 1]
        rows, cols, valid = self.grid.cell_index(world)
        if out is None:
            out = np.empty(offsets.shape[:-1], dtype=np.float32)
        np.logical_and(self.grid.inside[rows, cols], valid, out=out, casting="unsafe")
        return out


def as_points_2d(xy) -> np.ndarray:
    """(K, 2) float64 world points from (K, 2) or (2,) input; anything else is an error."""
    try:
        xy = np.asarray(xy, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"xy: expected a (K, 2) array of ground points in m, got {type(xy).__name__} "
                         f"that is not a numeric array ({exc})") from None
    if xy.ndim == 1 and xy.shape == (2,):
        xy = xy[None, :]
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy: expected a (K, 2) array of ground points, got shape {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise ValueError("xy: expected finite coordinates, got NaN or inf")
    return xy


def raster_offsets(cells: int, cell_size: float) -> np.ndarray:
    """Robot-frame centres (forward, left), m, of a ``cells`` x ``cells`` heading-aligned
    raster: row 0 is the farthest ahead, column 0 the farthest to the left."""
    half = cells / 2
    forward = (half - np.arange(cells) - 0.5) * cell_size
    left = (half - np.arange(cells) - 0.5) * cell_size
    grid_forward, grid_left = np.meshgrid(forward, left, indexing="ij")
    return np.stack([grid_forward, grid_left], axis=-1)


def clean_area(geom: BaseGeometry) -> BaseGeometry:
    """Valid areal geometry (polygonal parts only), or an empty Polygon when no area is left."""
    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    parts = [g for g in shapely.get_parts(geom) if g.geom_type in ("Polygon", "MultiPolygon")]
    if not parts or sum(g.area for g in parts) <= MIN_AREA:
        return shapely.Polygon()
    return parts[0] if len(parts) == 1 else shapely.union_all(parts)
