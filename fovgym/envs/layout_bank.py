"""Per-layout tables of the batched env, stacked in slots so that N sub-envs on different
layouts are looked up with one gather each (pure numpy; no PyBullet).

A slot holds one layout's feature points, its best-view field (the tracker's targets), its
RNA distance grid (occupancy, signed distance, direction to the boundary), the zero-padded
occupancy the egocentric raster reads, the rectangles the robot can hit and, under the
camera model, its detectability grid (which points are detectable above each cell). Every layout
of one env shares the workspace and the grid steps, so all slots have one shape. Sub-env i
reads slot ``slot[i]``; a layout seen again reuses its slot, and when the bank is full the
oldest slot no sub-env uses is given to the new layout.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from typing import Callable

import numpy as np

from fovgym.control.tracking import BestViewField
from fovgym.envs.contact import obstacle_rectangles
from fovgym.envs.raster import HEADING_BINS, offset_table
from fovgym.geometry.camera import CameraBatch
from fovgym.geometry.ranging import scan_segments
from fovgym.geometry.rna import RNARegion
from fovgym.geometry.rna.hidden import DetectabilityGrid
from fovgym.geometry.rna.region import FAR
from fovgym.geometry.scenario import Scenario
from fovgym.sim.config import WorldConfig

CAMERA_FIELDS = ("fx", "fy", "cx", "cy", "width", "height", "h_fov", "v_fov", "mount_height", "tilt_lo", "tilt_hi")
"""The columns of :attr:`LayoutBank.camera` (px, rad, m)."""


class LayoutBank:
    """Slots of per-layout tables (see the module doc).

    Args:
        capacity: number of slots.
        offsets: (cells, cells, 2) robot-frame raster cell centres, m (:func:`fovgym.geometry.rna.raster_offsets`).
        world: the world settings (robot size, for the contact rectangles).
        points: room for this many feature points per layout (the most a layout can have);
            a layout with more widens every slot.
    """

    def __init__(self, capacity: int, offsets: np.ndarray, world: WorldConfig, points: int = 1,
                 scan_height: float | None = None) -> None:
        self.capacity = int(capacity)
        self.scan_height = scan_height
        self.offsets = offsets
        self.world = world
        self._keys: OrderedDict[str, int] = OrderedDict()
        self._free = list(range(self.capacity))
        self._shape_ready = False
        self.points = np.zeros((self.capacity, max(1, int(points)), 3))
        self.point_count = np.ones(self.capacity, dtype=np.int64)
        self.point_valid = np.zeros((self.capacity, max(1, int(points))), dtype=bool)
        self.rects = np.zeros((self.capacity, 0, 5))
        self.rect_parts = np.zeros((self.capacity, 0), dtype=np.int64)
        self.rect_valid = np.zeros((self.capacity, 0), dtype=bool)
        self.detect_bits: np.ndarray | None = None
        self.camera = np.zeros((self.capacity, len(CAMERA_FIELDS)))
        """(capacity, 11) each slot's camera: :data:`CAMERA_FIELDS`."""
        self.segments = np.zeros((self.capacity, 0, 4))
        self.segment_valid = np.zeros((self.capacity, 0), dtype=bool)

    # ------------------------------------------------------------------ slots
    def slot_for(self, scenario: Scenario, region: RNARegion, field: BestViewField,
                 in_use: Callable[[], np.ndarray], detect: DetectabilityGrid | None = None) -> int:
        """The slot holding ``scenario``'s layout (filled on first sight); ``in_use()`` gives the
        (capacity,) bool mask of slots a sub-env still reads (asked only when one must be evicted).
        ``detect``: the layout's detectability grid (camera model), or None (FOV model)."""
        key = scenario.content_hash(("camera", "markers", "workspace", "obstacles"))
        slot = self._keys.get(key)
        if slot is not None:
            self._keys.move_to_end(key)
            return slot
        if self._free:
            slot = self._free.pop(0)
        else:
            busy = in_use()
            old = next((k for k, s in self._keys.items() if not busy[s]), None)
            if old is None:
                raise RuntimeError(f"layout bank: all {self.capacity} slots are in use")
            slot = self._keys.pop(old)
        self._fill(slot, scenario, region, field, detect)
        self._keys[key] = slot
        return slot

    def _fill(self, slot: int, scenario: Scenario, region: RNARegion, field: BestViewField,
              detect: DetectabilityGrid | None) -> None:
        grid = region.grid
        if not self._shape_ready:
            self._allocate(grid, field)
        if grid.inside.shape != self.inside.shape[1:] or field.tilt.shape != self.field_tilt.shape[1:]:
            raise ValueError("layout bank: every layout of one env must share the workspace and grid steps "
                             f"(got grid {grid.inside.shape} and field {field.tilt.shape}, expected "
                             f"{self.inside.shape[1:]} and {self.field_tilt.shape[1:]})")
        self.inside[slot] = grid.inside
        self.sdf[slot] = grid.sdf
        self.direction[slot] = grid.direction
        p = self._pad
        ny, nx = grid.inside.shape
        padded = self.raster_flat[slot].reshape(ny + 2 * p, nx + 2 * p)
        padded[p:p + ny, p:p + nx] = grid.inside
        self.field_cos[slot], self.field_sin[slot], self.field_tilt[slot] = field.cos_pan, field.sin_pan, field.tilt
        self._set_points(slot, scenario.feature_points())
        rects, parts = obstacle_rectangles(scenario, self.world)
        self._set_rects(slot, rects, parts)
        cam = scenario.camera
        self.camera[slot] = [getattr(cam, k) for k in CAMERA_FIELDS[:-2]] + list(cam.tilt_limits)
        if self.scan_height is not None:
            self._set_segments(slot, scan_segments(scenario, self.scan_height))
        if detect is not None:
            self._set_detect(slot, detect)

    def _allocate(self, grid, field: BestViewField) -> None:
        c = self.capacity
        ny, nx = grid.inside.shape
        self.grid_origin = np.asarray(grid.origin, dtype=np.float64)
        self.grid_resolution = float(grid.resolution)
        self.inside = np.zeros((c, ny, nx), dtype=bool)
        self.sdf = np.zeros((c, ny, nx), dtype=np.float32)
        self.direction = np.zeros((c, ny, nx, 2), dtype=np.float32)
        reach = float(np.max(np.hypot(self.offsets[..., 0], self.offsets[..., 1])))
        self._pad = int(math.ceil(reach / self.grid_resolution)) + 2        # as fovgym.envs.raster.EgoRaster
        self.raster_width = nx + 2 * self._pad
        self.raster_flat = np.zeros((c, (ny + 2 * self._pad) * self.raster_width), dtype=np.uint8)
        if self.raster_flat.size >= 2 ** 31:
            raise ValueError(f"layout bank: {c} slots of {self.raster_flat.shape[1]} raster cells overflow int32 "
                             "indices; lower layout.pool_size or num_envs")
        self.raster_table = offset_table(np.asarray(self.offsets, dtype=np.float64), self.grid_resolution,
                                          self.raster_width)
        fy, fx = field.tilt.shape
        self.field_origin = np.asarray(field.origin, dtype=np.float64)
        self.field_resolution = float(field.resolution)
        self.field_cos = np.zeros((c, fy, fx))
        self.field_sin = np.zeros((c, fy, fx))
        self.field_tilt = np.zeros((c, fy, fx))
        self._shape_ready = True

    def _set_points(self, slot: int, points: np.ndarray) -> None:
        n = len(points)
        if n > self.points.shape[1]:                     # grow: pad the others with their first point
            grown = np.repeat(self.points[:, :1, :], n, axis=1)
            grown[:, :self.points.shape[1]] = self.points
            valid = np.zeros((self.capacity, n), dtype=bool)
            valid[:, :self.point_valid.shape[1]] = self.point_valid
            self.points, self.point_valid = grown, valid
        width = self.points.shape[1]
        self.points[slot, :n] = points
        self.points[slot, n:] = points[0]                # duplicates change no margin (min/max)
        self.point_valid[slot] = np.arange(width) < n
        self.point_count[slot] = n

    def _set_detect(self, slot: int, detect: DetectabilityGrid) -> None:
        width = self.points.shape[1]
        if self.detect_bits is None:
            self.detect_origin = np.asarray(detect.origin, dtype=np.float64)
            self.detect_resolution = float(detect.resolution)
            self.detect_bits = np.zeros((self.capacity, *detect.shape, (width + 7) // 8), dtype=np.uint8)
        if detect.shape != self.detect_bits.shape[1:3] or detect.resolution != self.detect_resolution:
            raise ValueError("layout bank: every layout of one env must share the detectability grid "
                             f"(got {detect.shape} cells of {detect.resolution} m, expected "
                             f"{self.detect_bits.shape[1:3]} of {self.detect_resolution} m)")
        need = (width + 7) // 8
        if need > self.detect_bits.shape[3]:                 # more points: widen every slot's bits
            grown = np.zeros((*self.detect_bits.shape[:3], need), dtype=np.uint8)
            grown[..., :self.detect_bits.shape[3]] = self.detect_bits
            self.detect_bits = grown
        self.detect_bits[slot] = 0
        self.detect_bits[slot, ..., :detect.bits.shape[2]] = detect.bits

    def _set_rects(self, slot: int, rects: np.ndarray, parts: np.ndarray) -> None:
        k = len(rects)
        if k > self.rects.shape[1]:
            grow = k - self.rects.shape[1]
            self.rects = np.concatenate([self.rects, np.zeros((self.capacity, grow, 5))], axis=1)
            self.rect_parts = np.concatenate([self.rect_parts, np.zeros((self.capacity, grow), np.int64)], axis=1)
            self.rect_valid = np.concatenate([self.rect_valid, np.zeros((self.capacity, grow), bool)], axis=1)
        self.rects[slot] = 0.0
        self.rects[slot, :k] = rects
        self.rect_parts[slot] = 0
        self.rect_parts[slot, :k] = parts
        self.rect_valid[slot] = np.arange(self.rects.shape[1]) < k

    def _set_segments(self, slot: int, segments: np.ndarray) -> None:
        k = len(segments)
        if k > self.segments.shape[1]:
            grow = k - self.segments.shape[1]
            self.segments = np.concatenate([self.segments, np.zeros((self.capacity, grow, 4))], axis=1)
            self.segment_valid = np.concatenate([self.segment_valid, np.zeros((self.capacity, grow), bool)], axis=1)
        self.segments[slot] = 0.0
        self.segments[slot, :k] = segments
        self.segment_valid[slot] = np.arange(self.segments.shape[1]) < k

    def cameras(self, slots: np.ndarray) -> CameraBatch:
        """The cameras of the layouts in ``slots`` (intrinsics, px)."""
        c = self.camera[slots]
        return CameraBatch(fx=c[:, 0], fy=c[:, 1], cx=c[:, 2], cy=c[:, 3], width=c[:, 4], height=c[:, 5])

    # ------------------------------------------------------------------ batched look-ups
    def best_view(self, slots: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Interpolated best (world pan, tilt), rad, above ground points (x, y) m of each
        sub-env's layout: the batched :meth:`fovgym.control.tracking.BestViewField.target`."""
        fy, fx = self.field_tilt.shape[1:]
        gx = np.clip((x - self.field_origin[0]) / self.field_resolution, 0.0, fx - 1.0)
        gy = np.clip((y - self.field_origin[1]) / self.field_resolution, 0.0, fy - 1.0)
        i = np.minimum(gx.astype(np.int64), fx - 2)
        j = np.minimum(gy.astype(np.int64), fy - 2)
        ax, ay = gx - i, gy - j
        w00, w10, w01, w11 = (1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay

        def lerp(a: np.ndarray) -> np.ndarray:
            return (w00 * a[slots, j, i] + w10 * a[slots, j, i + 1] + w01 * a[slots, j + 1, i]
                    + w11 * a[slots, j + 1, i + 1])

        return np.arctan2(lerp(self.field_sin), lerp(self.field_cos)), lerp(self.field_tilt)

    def detectable(self, slots: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(N, points) bool: which of each sub-env's feature points are detectable from above
        (x, y), m (the batched :meth:`fovgym.geometry.rna.hidden.DetectabilityGrid.lookup`; padding
        points read False)."""
        ny, nx = self.detect_bits.shape[1:3]
        i = np.clip(np.floor((x - self.detect_origin[0]) / self.detect_resolution).astype(np.int64), 0, nx - 1)
        j = np.clip(np.floor((y - self.detect_origin[1]) / self.detect_resolution).astype(np.int64), 0, ny - 1)
        bits = np.unpackbits(self.detect_bits[slots, j, i], axis=-1, count=self.points.shape[1], bitorder="little")
        return bits.astype(bool) & self.point_valid[slots]

    def region_at(self, slots: np.ndarray, x: np.ndarray, y: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(inside RNA, signed distance m, world direction dx, dy to the nearest boundary
        point) at ground points (x, y): the batched :meth:`fovgym.envs.raster.EgoRaster.lookup`
        (outside the grid: outside, FAR, 0, 0)."""
        ny, nx = self.inside.shape[1:]
        i = np.floor((x - self.grid_origin[0]) / self.grid_resolution).astype(np.int64)
        j = np.floor((y - self.grid_origin[1]) / self.grid_resolution).astype(np.int64)
        valid = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        ic, jc = np.clip(i, 0, nx - 1), np.clip(j, 0, ny - 1)
        inside = self.inside[slots, jc, ic] & valid
        sdf = np.where(valid, self.sdf[slots, jc, ic], FAR)
        d = self.direction[slots, jc, ic]
        dx, dy = np.where(valid, d[:, 0], 0.0), np.where(valid, d[:, 1], 0.0)
        return inside, sdf, dx, dy

    def raster(self, slots: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Egocentric RNA occupancy (N, cells * cells) float32 into ``out``: the batched
        :class:`fovgym.envs.raster.EgoRaster` (position rounded to the 2.5 cm grid, heading to
        1 deg; robots beyond the padded grid read its edge)."""
        ny, nx = self.inside.shape[1:]
        p = self._pad
        i = np.clip(np.round((x - self.grid_origin[0]) / self.grid_resolution).astype(np.int64), 0, nx)
        j = np.clip(np.round((y - self.grid_origin[1]) / self.grid_resolution).astype(np.int64), 0, ny)
        k = np.mod(np.round(yaw * (HEADING_BINS / (2.0 * math.pi))).astype(np.int64), HEADING_BINS)
        base = (slots * self.raster_flat.shape[1] + (j + p) * self.raster_width + (i + p)).astype(np.int32)
        index = self.raster_table[k]                       # (N, cells * cells) int32, a fresh gather
        index += base[:, None]
        out[...] = self.raster_flat.reshape(-1).take(index)
        return out
