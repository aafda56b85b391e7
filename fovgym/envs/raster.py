"""Fast egocentric RNA raster: precomputed flat grid offsets per quantised heading.

:meth:`fovgym.geometry.rna.RNARegion.raster` rotates every raster cell centre into the world and
looks up the region's fine grid (about 80 us for 32 x 32 cells). The env calls it every
step, so :class:`EgoRaster` precomputes, once per region and raster layout, the flat
index offsets into a zero-padded copy of the occupancy grid for ``HEADING_BINS`` headings.
A look-up is then one integer add and one gather (a few us).

Approximation (documented, tested against ``RNARegion.raster``):

- the robot position is rounded to the nearest grid node (the grid step is
  ``fovgym.geometry.rna.region.GRID_RESOLUTION`` = 2.5 cm, so the error is at most 1.25 cm per
  axis), and
- the heading is rounded to the nearest of ``HEADING_BINS`` = 360 bins (at most 0.5 deg,
  i.e. at most 2 cm at the corner of the default 3.2 m x 3.2 m raster).

Cells therefore move by at most ~3 cm against the exact sampling, a third of a default
0.1 m raster cell; only cells that straddle the RNA boundary can differ.
Poses whose raster would leave the padded grid fall back to the exact method.
"""

from __future__ import annotations

import math

import numpy as np

from fovgym.geometry.rna import RNARegion
from fovgym.geometry.rna.region import FAR

HEADING_BINS = 360
"""Quantised headings of the precomputed offsets (1 deg apart)."""


class EgoRaster:
    """Heading-aligned RNA occupancy around the robot, float32 (cells * cells,).

    Args:
        region: the RNA region (its fine distance grid is used).
        offsets: (cells, cells, 2) robot-frame cell centres (forward, left), m, from
            :func:`fovgym.geometry.rna.raster_offsets`.
    """

    def __init__(self, region: RNARegion, offsets: np.ndarray) -> None:
        self.region = region
        self.offsets = np.asarray(offsets, dtype=np.float64)
        grid = region.grid
        res = float(grid.resolution)
        reach = float(np.max(np.hypot(self.offsets[..., 0], self.offsets[..., 1])))
        pad = int(math.ceil(reach / res)) + 2                     # cells of zero padding per side
        ny, nx = grid.inside.shape
        padded = np.zeros((ny + 2 * pad, nx + 2 * pad), dtype=np.float32)
        padded[pad:pad + ny, pad:pad + nx] = grid.inside
        self._flat = padded.reshape(-1)
        self._width = nx + 2 * pad
        self._pad = pad
        self._shape = (ny, nx)
        self._origin = (float(grid.origin[0]), float(grid.origin[1]))
        self._res = res
        self._table = offset_table(self.offsets, res, self._width)
        self._inside, self._sdf, self._direction = grid.inside, grid.sdf, grid.direction
        self._index = np.empty(self._table.shape[1], dtype=np.intp)

    def __call__(self, x: float, y: float, yaw: float, out: np.ndarray) -> np.ndarray:
        """Fill ``out`` (cells * cells,) float32 with the occupancy (1.0 inside RNA) around
        the robot at (x, y) m, heading ``yaw`` rad (world frame)."""
        i = int(round((x - self._origin[0]) / self._res))
        j = int(round((y - self._origin[1]) / self._res))
        ny, nx = self._shape
        if not (0 <= i <= nx and 0 <= j <= ny):
            return self._exact(x, y, yaw, out)
        k = int(round(yaw * (HEADING_BINS / (2.0 * math.pi)))) % HEADING_BINS
        base = (j + self._pad) * self._width + (i + self._pad)
        np.add(self._table[k], base, out=self._index)
        return self._flat.take(self._index, out=out)

    def lookup(self, x: float, y: float) -> tuple[bool, float, float, float]:
        """Grid look-up at the world point (x, y) m, as :meth:`RNARegion.lookup` but with
        plain floats: (inside RNA, signed distance m, unit world direction (dx, dy)
        towards the nearest boundary point). Outside the grid: (False, FAR, 0, 0)."""
        i = int((x - self._origin[0]) // self._res)       # as RNARegion.lookup
        j = int((y - self._origin[1]) // self._res)
        ny, nx = self._shape
        if not (0 <= i < nx and 0 <= j < ny):
            return False, FAR, 0.0, 0.0
        d = self._direction[j, i]
        return bool(self._inside[j, i]), float(self._sdf[j, i]), float(d[0]), float(d[1])

    def _exact(self, x: float, y: float, yaw: float, out: np.ndarray) -> np.ndarray:
        out[:] = self.region.raster(x, y, yaw, self.offsets).reshape(-1)
        return out


_TABLES: dict[tuple, np.ndarray] = {}
_TABLES_KEPT = 8


def offset_table(offsets: np.ndarray, res: float, width: int) -> np.ndarray:
    """(HEADING_BINS, cells * cells) int32 flat offsets into a padded grid ``width`` cells
    wide, shared by all regions with the same grid step and width (random layouts over
    one workspace).

    Cell (row r, col c) of the grid holds the points origin + res * ([c, c + 1), [r, r + 1)).
    A robot at grid node (i, j) (the point origin + res * (i, j)) sees the robot-frame
    offset o at world offset w = R(yaw) o, whose cell is (floor(j + w_y / res),
    floor(i + w_x / res)) = (j, i) + (floor(w_y / res), floor(w_x / res)).
    """
    key = (offsets.shape, offsets.tobytes(), res, width)
    table = _TABLES.get(key)
    if table is None:
        angles = np.arange(HEADING_BINS) * (2.0 * math.pi / HEADING_BINS)
        c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
        fwd, left = offsets[..., 0].reshape(1, -1), offsets[..., 1].reshape(1, -1)
        di = np.floor((c * fwd - s * left) / res).astype(np.int64)
        dj = np.floor((s * fwd + c * left) / res).astype(np.int64)
        table = (dj * width + di).astype(np.int32)
        if len(_TABLES) >= _TABLES_KEPT:
            _TABLES.pop(next(iter(_TABLES)))
        _TABLES[key] = table
    return table
