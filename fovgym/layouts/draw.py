"""Drawing one layout: its camera (v2 families), its markers near the workspace boundary
facing inwards, and its obstacles (boxes, walls with a gap, pillars). World frame: z up,
ground z = 0, yaw from +x towards +y; m, rad. Every draw comes from the generator given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import shapely

from fovgym.geometry.scenario import Marker, Obstacle, plate_footprint
from fovgym.layouts.config import CameraRangesConfig, LayoutConfig, square_pixel_v_fov

_EDGES = ("xmin", "ymin", "xmax", "ymax")
_MARKER_TRIES = 200       # whole marker sets (or one obstacle) drawn before giving up


@dataclass(frozen=True)
class Layout:
    """What a layout draws before its start and goal: marker dicts and box-obstacle dicts
    of the scenario schema (world frame, m, rad) and, in a camera family, its camera dict
    (None: the family's one camera)."""

    markers: tuple[dict[str, Any], ...]
    obstacles: tuple[dict[str, Any], ...] = ()
    camera: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "markers", tuple(self.markers))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))


def _side_frame(side: str, ws: tuple[float, float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(start corner, unit direction along the side, unit inward normal, side length), 2-D, m."""
    xmin, ymin, xmax, ymax = ws
    if side == "xmin":
        return np.array([xmin, ymin]), np.array([0.0, 1.0]), np.array([1.0, 0.0]), ymax - ymin
    if side == "xmax":
        return np.array([xmax, ymin]), np.array([0.0, 1.0]), np.array([-1.0, 0.0]), ymax - ymin
    if side == "ymin":
        return np.array([xmin, ymin]), np.array([1.0, 0.0]), np.array([0.0, 1.0]), xmax - xmin
    return np.array([xmin, ymax]), np.array([1.0, 0.0]), np.array([0.0, -1.0]), xmax - xmin


def marker_normal(inward: np.ndarray, yaw_offset: float, inclination: float) -> np.ndarray:
    """Unit normal (3,) whose horizontal part is ``inward`` (2-D unit vector) turned by
    ``yaw_offset`` rad (counter-clockwise seen from above) and whose angle to +z is
    ``inclination`` rad (alpha = acos(n_z))."""
    c, s = math.cos(yaw_offset), math.sin(yaw_offset)
    horizontal = np.array([c * inward[0] - s * inward[1], s * inward[0] + c * inward[1]])
    return np.array([math.sin(inclination) * horizontal[0], math.sin(inclination) * horizontal[1],
                     math.cos(inclination)])


def _draw_marker(rng: np.random.Generator, settings: LayoutConfig, side: str,
                 window: tuple[float, float]) -> dict[str, Any]:
    """One marker dict on ``side``, its position along the side uniform in ``window``
    (m from the side's start corner)."""
    origin, along, inward, _ = _side_frame(side, settings.workspace)
    t = rng.uniform(*window)
    offset = rng.uniform(*settings.boundary_offset)
    height = rng.uniform(*settings.marker_height)
    size = rng.uniform(*settings.marker_size)
    alpha = rng.uniform(*settings.inclination)
    yaw = rng.uniform(-settings.yaw_jitter, settings.yaw_jitter)
    xy = origin + t * along - offset * inward
    layouts = settings.marker_points
    points = layouts[0] if len(layouts) == 1 else int(layouts[int(rng.integers(len(layouts)))])
    return {"center": [float(xy[0]), float(xy[1]), float(height)],
            "normal": marker_normal(inward, yaw, alpha).tolist(),
            "size": float(size), "points": points}


def _separated(markers: list[dict[str, Any]], min_distance: float) -> bool:
    centres = np.array([m["center"] for m in markers])
    gaps = np.linalg.norm(centres[:, None] - centres[None, :], axis=-1)
    return bool(np.all(gaps[np.triu_indices(len(markers), 1)] >= min_distance))


def draw_markers(rng: np.random.Generator, settings: LayoutConfig) -> list[dict[str, Any]]:
    """Marker dicts of the scenario schema (centre m, unit normal, size m, points).

    The count is uniform in ``n_markers``. With ``sides="same"`` one side is picked and a
    window of ``marker_spread`` m along it (inside ``corner_margin`` of the corners); each
    marker's position along the side is uniform in the window. Centres lie
    ``boundary_offset`` m outside the boundary line at ``marker_height`` m; normals point
    into the workspace (see :func:`marker_normal`). Marker sets are redrawn until all
    centres are ``min_marker_separation`` apart.

    Raises:
        RuntimeError: when no separated set is found in a bounded number of draws.
    """
    count = int(rng.integers(settings.n_markers[0], settings.n_markers[1] + 1))
    for _ in range(_MARKER_TRIES):
        if settings.sides == "same":
            side = _EDGES[int(rng.integers(4))]
            length = _side_frame(side, settings.workspace)[3]
            lo, hi = settings.corner_margin, length - settings.corner_margin
            width = min(settings.marker_spread, hi - lo)
            start = rng.uniform(lo, hi - width)
            markers = [_draw_marker(rng, settings, side, (start, start + width)) for _ in range(count)]
        else:
            markers = []
            for _ in range(count):
                side = _EDGES[int(rng.integers(4))]
                length = _side_frame(side, settings.workspace)[3]
                markers.append(_draw_marker(rng, settings, side,
                                            (settings.corner_margin, length - settings.corner_margin)))
        if count == 1 or _separated(markers, settings.min_marker_separation):
            return markers
    raise RuntimeError(
        f"could not place {count} markers {settings.min_marker_separation} m apart "
        f"(min_marker_separation) in {_MARKER_TRIES} draws with sides={settings.sides!r}, "
        f"marker_spread={settings.marker_spread} m, marker_height={list(settings.marker_height)} m; "
        "lower min_marker_separation or n_markers, or widen marker_spread")


def draw_obstacles(rng: np.random.Generator, settings: LayoutConfig,
                   markers: "list[dict[str, Any]] | tuple[dict[str, Any], ...]") -> list[dict[str, Any]]:
    """Box-obstacle dicts: a count uniform in ``n_obstacles``, each of a kind drawn from
    ``obstacle_kinds`` (no draw with one kind; :func:`draw_box`, :func:`draw_wall`,
    :func:`draw_pillar`). An obstacle whose footprint comes within ``obstacle_gap`` of a plate
    footprint or of an earlier obstacle is drawn again, up to ``_MARKER_TRIES`` times; one
    that finds no place is left out (the layout has fewer). A wall is two boxes."""
    count = int(rng.integers(settings.n_obstacles[0], settings.n_obstacles[1] + 1))
    taken = [shapely.Polygon(plate_footprint(_marker_of(d)).footprint()) for d in markers]
    boxes: list[dict[str, Any]] = []
    kinds = settings.obstacle_kinds
    for _ in range(count):
        for _ in range(_MARKER_TRIES):
            kind = kinds[0] if len(kinds) == 1 else kinds[int(rng.integers(len(kinds)))]
            parts = OBSTACLE_DRAWS[kind](rng, settings)
            footprints = [shapely.Polygon(_obstacle_of(b).footprint()) for b in parts]
            if all(f.distance(other) >= settings.obstacle_gap for f in footprints for other in taken):
                taken.extend(footprints)
                boxes.extend(parts)
                break
    return boxes


def _centre(rng: np.random.Generator, settings: LayoutConfig) -> list[float]:
    xmin, ymin, xmax, ymax = settings.workspace
    m = settings.edge_margin
    return [float(rng.uniform(xmin + m, xmax - m)), float(rng.uniform(ymin + m, ymax - m))]


def draw_box(rng: np.random.Generator, settings: LayoutConfig) -> list[dict[str, Any]]:
    """One box: centre uniform in the workspace less ``edge_margin``, sides uniform in
    ``obstacle_size``, yaw in [0, pi/2), height in ``obstacle_height``."""
    return [{"center": _centre(rng, settings),
             "size": [float(rng.uniform(*settings.obstacle_size)), float(rng.uniform(*settings.obstacle_size))],
             "yaw": float(rng.uniform(0.0, math.pi / 2)), "height": float(rng.uniform(*settings.obstacle_height))}]


WALL_MIN_PART = 0.3
"""m: each part of a wall beside its gap is at least this long."""


def draw_wall(rng: np.random.Generator, settings: LayoutConfig) -> list[dict[str, Any]]:
    """A thin wall with a gap: its centre as a box's, its direction in [0, pi), its length in
    ``wall_length``, the gap's width in ``wall_gap`` at a uniform place along it (each part
    at least WALL_MIN_PART long); two boxes ``wall_thickness`` thick, ``wall_height`` high."""
    cx, cy = _centre(rng, settings)
    yaw = float(rng.uniform(0.0, math.pi))
    length = float(rng.uniform(*settings.wall_length))
    gap = float(rng.uniform(*settings.wall_gap))
    room = max(0.0, length / 2 - gap / 2 - WALL_MIN_PART)
    middle = float(rng.uniform(-room, room))
    height = float(rng.uniform(*settings.wall_height))
    c, s = math.cos(yaw), math.sin(yaw)
    parts = []
    for lo, hi in ((-length / 2, middle - gap / 2), (middle + gap / 2, length / 2)):
        mid = (lo + hi) / 2
        parts.append({"center": [cx + c * mid, cy + s * mid], "size": [hi - lo, settings.wall_thickness],
                      "yaw": yaw, "height": height})
    return parts


def draw_pillar(rng: np.random.Generator, settings: LayoutConfig) -> list[dict[str, Any]]:
    """A pillar: a small square box (side in ``pillar_size``) of ``pillar_height``."""
    side = float(rng.uniform(*settings.pillar_size))
    return [{"center": _centre(rng, settings), "size": [side, side], "yaw": float(rng.uniform(0.0, math.pi / 2)),
             "height": float(rng.uniform(*settings.pillar_height))}]


OBSTACLE_DRAWS: dict[str, Callable[[np.random.Generator, LayoutConfig], list[dict[str, Any]]]] = {
    "box": draw_box, "wall": draw_wall, "pillar": draw_pillar}
"""How each of :data:`fovgym.layouts.config.OBSTACLE_KINDS` is drawn (obstacle dicts of the scenario schema)."""


def _obstacle_of(d: dict[str, Any]) -> Obstacle:
    return Obstacle(center=np.array(d["center"], dtype=np.float64), size=np.array(d["size"], dtype=np.float64),
                    yaw=float(d["yaw"]), height=float(d["height"]))


def draw_camera(rng: np.random.Generator, ranges: CameraRangesConfig) -> dict[str, Any]:
    """A camera dict of the scenario schema from a camera family: theta uniform in ``h_fov``,
    an aspect and a width from the lists (square pixels), the mount height and the tilt
    limits uniform in their ranges."""
    h_fov = float(rng.uniform(*ranges.h_fov))
    aspect = float(ranges.aspects[int(rng.integers(len(ranges.aspects)))])
    width = int(ranges.widths[int(rng.integers(len(ranges.widths)))])
    height = max(1, int(round(width / aspect)))
    return {"h_fov": h_fov, "v_fov": square_pixel_v_fov(h_fov, width, height), "width": width, "height": height,
            "mount_height": float(rng.uniform(*ranges.mount_height)),
            "tilt_limits": [float(rng.uniform(*ranges.tilt_down)), float(rng.uniform(*ranges.tilt_up))]}


def _marker_of(d: dict[str, Any]) -> Marker:
    return Marker(center=np.asarray(d["center"], dtype=np.float64), normal=np.asarray(d["normal"], dtype=np.float64),
                  size=float(d["size"]), points=d["points"])


def draw_layout(rng: np.random.Generator, settings: LayoutConfig) -> Layout:
    """One layout: with a camera family its camera (:func:`draw_camera`), then the markers
    (:func:`draw_markers`) and, when ``n_obstacles`` allows any, the obstacles
    (:func:`draw_obstacles`); nothing else is drawn from ``rng`` (a family without cameras
    or obstacles draws exactly as before they existed)."""
    camera = draw_camera(rng, settings.cameras) if settings.cameras is not None else None
    markers = draw_markers(rng, settings)
    obstacles = draw_obstacles(rng, settings, markers) if settings.n_obstacles[1] > 0 else []
    return Layout(markers=markers, obstacles=obstacles, camera=camera)


