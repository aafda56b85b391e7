"""Top-down map of ``FovNavEnv.render()``: pure numpy drawing, north (+y) up.

Colours: RNA light red with a dark red outline, free floor off-white, workspace border
grey, obstacles slate blue, markers as thick dark blue segments (their footprint seen from
above, with a short tick along the horizontal part of the normal) and their feature
points black, the trail grey, the goal a green disc of ``goal_tolerance`` radius with a
dark ring, the robot a blue disc with a white heading line, and the camera's optical axis
(world pan) an orange line.
"""

from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from fovgym.geometry.rna import RNARegion
from fovgym.geometry.scenario import Scenario
from fovgym.sim.world import RobotState

FLOOR = (246, 244, 238)
RNA_FILL = (244, 170, 165)
RNA_EDGE = (170, 40, 40)
BORDER = (120, 120, 120)
OBSTACLE = (90, 110, 170)
MARKER = (20, 40, 120)
POINT = (0, 0, 0)
TRAIL = (130, 130, 130)
GOAL = (60, 180, 80)
GOAL_RING = (20, 90, 40)
ROBOT = (40, 80, 220)
AXIS = (245, 140, 20)
MARGIN_M = 0.45
"""Frame drawn around the workspace, m (random markers stand up to 0.3 m outside it)."""


class MapPainter:
    """Draws the map of one layout at ``height`` px (the static part is drawn once).

    Args:
        scenario: the layout (workspace, markers, obstacles, goal).
        region: its RNA region (the fine occupancy grid is drawn).
        height: image height, px; the width follows the workspace's aspect ratio.
    """

    def __init__(self, scenario: Scenario, region: RNARegion, height: int) -> None:
        self.scenario = scenario
        self.height = int(height)
        xmin, ymin, xmax, ymax = scenario.workspace
        self.scale = height / (ymax - ymin + 2 * MARGIN_M)               # px per m
        self._margin_px = MARGIN_M * self.scale
        self.width = max(1, round((xmax - xmin + 2 * MARGIN_M) * self.scale))
        self._base = self._draw_base(region)

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        """World (x, y) m -> (column, row) px."""
        xmin, _, _, ymax = self.scenario.workspace
        return (x - xmin) * self.scale + self._margin_px, (ymax - y) * self.scale + self._margin_px

    def draw(self, state: RobotState, trail: Iterable[tuple[float, float]],
             goal: tuple[float, float] | None = None) -> np.ndarray:
        """The map, (height, width, 3) uint8, with the ``goal`` (x, y) m (default: the
        scenario's; random layouts change it per episode), the robot at ``state`` and
        its ``trail``."""
        img = self._base.copy()
        gx, gy = self.scenario.goal if goal is None else goal
        radius = max(3.0, self.scenario.goal_tolerance * self.scale)
        disc(img, *self.to_px(gx, gy), radius + 1.2, GOAL_RING)
        disc(img, *self.to_px(gx, gy), radius, GOAL)
        pts = [self.to_px(x, y) for x, y in trail]
        for a, b in zip(pts, pts[1:]):
            segment(img, a, b, 1.0, TRAIL)
        cx, cy = self.to_px(state.x, state.y)
        reach = 1.2 * self.scale
        segment(img, (cx, cy), (cx + reach * math.cos(state.pan), cy - reach * math.sin(state.pan)), 1.0, AXIS)
        disc(img, cx, cy, max(3.0, 0.2 * self.scale), ROBOT)
        r = max(3.0, 0.2 * self.scale)
        segment(img, (cx, cy), (cx + r * math.cos(state.yaw), cy - r * math.sin(state.yaw)), 0.8, (255, 255, 255))
        return img

    def _draw_base(self, region: RNARegion) -> np.ndarray:
        sc = self.scenario
        xmin, ymin, xmax, ymax = sc.workspace
        h, w = self.height, self.width
        cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
        m = self._margin_px
        xy = np.stack([xmin + (cols - m) / self.scale, ymax - (rows - m) / self.scale], axis=-1)
        img = np.full((h, w, 3), 255, dtype=np.uint8)
        in_ws = (xy[..., 0] >= xmin) & (xy[..., 0] <= xmax) & (xy[..., 1] >= ymin) & (xy[..., 1] <= ymax)
        img[in_ws] = FLOOR
        grid = region.grid
        r, c, valid = grid.cell_index(xy)
        rna = grid.inside[r, c] & valid & in_ws
        img[rna] = RNA_FILL
        edge = rna & ~(np.roll(rna, 1, 0) & np.roll(rna, -1, 0) & np.roll(rna, 1, 1) & np.roll(rna, -1, 1))
        img[edge] = RNA_EDGE
        corners = [self.to_px(xmin, ymin), self.to_px(xmax, ymin), self.to_px(xmax, ymax), self.to_px(xmin, ymax)]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            segment(img, a, b, 0.8, BORDER)
        for o in sc.obstacles:
            cs, sn = math.cos(o.yaw), math.sin(o.yaw)
            d = xy - o.center
            fwd, left = cs * d[..., 0] + sn * d[..., 1], -sn * d[..., 0] + cs * d[..., 1]
            img[(np.abs(fwd) <= o.size[0] / 2) & (np.abs(left) <= o.size[1] / 2)] = OBSTACLE
        for m in sc.markers:
            self._draw_marker(img, m)
        for x, y, _ in sc.feature_points():
            disc(img, *self.to_px(x, y), 1.5, POINT)
        return img

    def _draw_marker(self, img: np.ndarray, marker) -> None:
        """The marker's footprint seen from above: the segment spanned by its horizontal
        edge direction u = normalize(z x n), and a tick along the normal's horizontal part."""
        n = np.asarray(marker.normal, dtype=np.float64)
        n = n / np.linalg.norm(n)
        c = np.asarray(marker.center, dtype=np.float64)
        u = np.cross([0.0, 0.0, 1.0], n)
        if np.linalg.norm(u) < 1e-9:          # horizontal marker: draw it along x
            u = np.array([1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        half = marker.size / 2
        a = self.to_px(c[0] - half * u[0], c[1] - half * u[1])
        b = self.to_px(c[0] + half * u[0], c[1] + half * u[1])
        segment(img, a, b, max(1.5, 0.03 * self.scale), MARKER)
        horiz = np.hypot(n[0], n[1])
        if horiz > 1e-6:
            tick = 0.25 * self.scale
            mid = self.to_px(c[0], c[1])
            segment(img, mid, (mid[0] + tick * n[0] / horiz, mid[1] - tick * n[1] / horiz), 0.8, MARKER)


def disc(img: np.ndarray, cx: float, cy: float, radius: float, colour: tuple[int, int, int]) -> None:
    """Fill a disc of ``radius`` px centred at column ``cx``, row ``cy`` (px) in place."""
    h, w = img.shape[:2]
    r0, r1 = max(int(cy - radius), 0), min(int(cy + radius) + 2, h)
    c0, c1 = max(int(cx - radius), 0), min(int(cx + radius) + 2, w)
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    mask = (rr + 0.5 - cy) ** 2 + (cc + 0.5 - cx) ** 2 <= radius ** 2
    img[r0:r1, c0:c1][mask] = colour


def segment(img: np.ndarray, a: tuple[float, float], b: tuple[float, float], half_width: float,
            colour: tuple[int, int, int]) -> None:
    """Draw the segment from ``a`` to ``b`` ((column, row) px) with ``half_width`` px, in place."""
    h, w = img.shape[:2]
    r0 = max(int(min(a[1], b[1]) - half_width) - 1, 0)
    r1 = min(int(max(a[1], b[1]) + half_width) + 2, h)
    c0 = max(int(min(a[0], b[0]) - half_width) - 1, 0)
    c1 = min(int(max(a[0], b[0]) + half_width) + 2, w)
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    px, py = cc + 0.5 - a[0], rr + 0.5 - a[1]
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = np.clip((px * dx + py * dy) / length2, 0.0, 1.0) if length2 > 0 else np.zeros_like(px)
    mask = (px - t * dx) ** 2 + (py - t * dy) ** 2 <= half_width ** 2
    img[r0:r1, c0:c1][mask] = colour
