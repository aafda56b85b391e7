"""Random layouts for ``FovNavRandom-v*``: markers near the workspace boundary facing
inwards, optional box obstacles, and a start and goal outside RNA.

World frame as everywhere in fovgym: z up, ground z = 0, yaw from +x towards +y;
metres and radians. One call of :func:`random_scenario` draws, from the generator it is
given and nothing else,

1. the markers (:func:`draw_markers`): 1-3 squares on one side of the workspace (or on
   any sides), their centres a little outside the boundary, their normals pointing into
   the workspace with a random inclination alpha = acos(n_z);
   Then, only when ``n_obstacles`` allows boxes (FovNavRandom-v1), the boxes
   (:func:`draw_obstacles`): standing on the ground, ``obstacle_gap`` away from every plate
   and from each other;
2. the region, computed by ``region_fn(scenario)`` (the exact RNA by default);
3. the start pose and the goal (:func:`draw_start_goal`): outside RNA by a clearance,
   inside the workspace, far enough apart, and with the straight start-goal segment
   crossing RNA in a share ``cross_share`` of the calls. With boxes, the RNA planner's
   graph (:func:`fovgym.control.paths.plan_path`) must find a path between them, around the
   region and every box and plate.

When the layout cannot give the pair asked for (say a crossing when RNA is empty), the
layout is redrawn; after ``max_layout_tries`` layouts a :class:`RuntimeError` names the
settings that make it impossible. Nothing loops without a bound.

With ``pool_size`` set, the markers of a layout come from a pool of ``pool_size``
layouts: the episode's generator picks an index and the layout is drawn from a generator
seeded by ``(pool_seed, index)``, so the same few layouts (and their cached regions)
come back, while start and goal still vary per call.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, fields, replace
from typing import Any, Callable, Mapping

import numpy as np
import shapely

from fovgym.control.paths import NoPathError, plan_path
from fovgym.core.errors import ScenarioError
from fovgym.core.schema import Section, option, read_dataclass
from fovgym.geometry.rna import RNARegion, exact_rna
from fovgym.geometry.scenario import (
    CameraSpec,
    Marker,
    Obstacle,
    Scenario,
    _parse_camera,
    load_scenario,
    plate_footprint,
)

RegionFn = Callable[[Scenario], RNARegion]

SIDES = ("same", "any")
"""``sides`` choices: all markers of a layout on one side of the workspace, or each on its own."""

_EDGES = ("xmin", "ymin", "xmax", "ymax")
_POOL_SALT = 0x5EED_F0F
_PAIR_ROUNDS = 8          # batches of candidate points per layout
_PAIR_BATCH = 256         # candidate points per batch (half as many start-goal pairs)
_MARKER_TRIES = 200       # whole marker sets drawn before giving up on the separation
_POOL_CACHE_SIZE = 1024   # (settings, index, region_fn) entries kept in memory


def _square_pixel_v_fov(h_fov: float, width: int, height: int) -> float:
    """Vertical aperture, rad, that gives square pixels (fx = fy) for ``h_fov``."""
    return 2.0 * math.atan(math.tan(h_fov / 2) * height / width)


DEFAULT_CAMERA = CameraSpec(h_fov=1.13, v_fov=round(_square_pixel_v_fov(1.13, 640, 480), 4),
                            width=640, height=480, mount_height=0.4, tilt_limits=(-1.2, 1.2))
"""paper_sim's camera (theta = 1.13 rad, h_c = 0.4 m, tilt within +-1.2 rad) at 640x480 px
with square pixels (phi = 0.8873 rad)."""


@dataclass(frozen=True)
class LayoutSettings:
    """How :func:`random_scenario` draws layouts. Lengths in m, angles in rad.

    Attributes:
        workspace: (xmin, ymin, xmax, ymax) of the ground region the robot may use, m.
        camera: the robot's pan-tilt camera.
        goal_tolerance: the scenario's goal tolerance, m.
        n_markers: (min, max) number of markers per layout, inclusive, within 1..3.
        marker_size: (min, max) side of a square marker, m.
        marker_height: (min, max) height of a marker's centre above the ground, m. Every
            feature point must stay at z >= 0, so min >= max size / 2 is required.
        inclination: (min, max) alpha = acos(n_z), rad, within (0, pi): pi/2 is a vertical
            marker, acute leans back (normal up), obtuse leans forward (normal down).
        marker_points: feature-point layout of every marker: 4, 5 or 9.
        sides: "same": all markers of a layout on one side of the workspace, picked at
            random; "any": each marker on a side of its own.
        marker_spread: with sides "same", the markers' positions along their side lie in
            a window of this length, m (so that a layout is one group, as in the paper).
        corner_margin: markers keep this distance from the corners along their side, m.
        boundary_offset: (min, max) distance of a marker's centre outside the boundary
            line of its side, m (0 = on the boundary, negative = inside the workspace,
            where its plate is an obstacle the robot can hit).
        plate_clearance: start and goal keep this distance from the ground footprint of
            every marker plate and box obstacle, m; must be > 0 when ``boundary_offset``
            lets markers stand inside the workspace or ``n_obstacles`` allows boxes (0 = no
            such check, the default for markers outside and no boxes).
        n_obstacles: (min, max) box obstacles per layout, inclusive, within 0..6
            (default (0, 0): none, and nothing drawn for them).
        obstacle_size: (min, max) side of a box's footprint, m (each side drawn apart).
        obstacle_height: (min, max) height of a box, m.
        obstacle_gap: boxes keep this distance from every plate footprint and from each
            other, m.
        yaw_jitter: largest angle between the horizontal part of a marker's normal and the
            inward normal of its side, rad, in [0, pi/2).
        min_marker_separation: smallest distance between two marker centres, m.
        cross_share: probability that the straight start-goal segment crosses RNA.
        min_start_goal_distance: smallest start-goal distance, m.
        clearance: start and goal keep a signed distance > clearance from RNA, m.
        edge_margin: start and goal keep this distance from the workspace edges, m.
        resolution: grid spacing of the default exact region, m.
        pool_size: number of distinct marker layouts, or None for a fresh layout per call.
        pool_seed: which pool (the layouts are drawn from seeds (pool_seed, index)).
        max_layout_tries: layouts drawn per call before giving up with a RuntimeError.
    """

    workspace: tuple[float, float, float, float] = (-3.0, -3.0, 3.0, 3.0)
    camera: CameraSpec = option(DEFAULT_CAMERA, "the robot's camera (scenario camera keys)",
                                reader=lambda sec, key, default: _read_camera(sec, key, default))
    goal_tolerance: float = 0.15
    n_markers: tuple[int, int] = (1, 3)
    marker_size: tuple[float, float] = (0.2, 0.5)
    marker_height: tuple[float, float] = (0.3, 1.6)
    inclination: tuple[float, float] = (math.radians(50.0), math.radians(130.0))
    marker_points: int = 5
    sides: str = option("same", "'same' or 'any'", choices=SIDES)
    marker_spread: float = 3.0
    corner_margin: float = 0.5
    boundary_offset: tuple[float, float] = (0.0, 0.3)
    plate_clearance: float = 0.0
    n_obstacles: tuple[int, int] = (0, 0)
    obstacle_size: tuple[float, float] = (0.3, 1.2)
    obstacle_height: tuple[float, float] = (0.3, 1.5)
    obstacle_gap: float = 0.4
    yaw_jitter: float = math.radians(20.0)
    min_marker_separation: float = 0.6
    cross_share: float = 0.5
    min_start_goal_distance: float = 2.5
    clearance: float = 0.3
    edge_margin: float = 0.3
    resolution: float = 0.1
    pool_size: int | None = option(None, "distinct layouts, or null for a fresh one per call", lo=1)
    pool_seed: int = option(0, "which pool", lo=0)
    max_layout_tries: int = option(50, "layouts drawn per call before giving up", lo=1)

    def __post_init__(self) -> None:
        # lists (from code or YAML) become tuples, so settings stay hashable (pool cache key)
        for key in ("workspace", "n_markers", "marker_size", "marker_height", "inclination",
                    "boundary_offset", "n_obstacles", "obstacle_size", "obstacle_height"):
            cast = int if key in ("n_markers", "n_obstacles") else float
            object.__setattr__(self, key, tuple(cast(v) for v in getattr(self, key)))
        self.check("LayoutSettings")

    # ------------------------------------------------------------------ validation
    def check(self, source: str) -> None:
        """Raise :class:`ScenarioError` (source, field, problem) for inconsistent values."""
        def fail(key: str, problem: str) -> None:
            raise ScenarioError(source, key, problem)

        xmin, ymin, xmax, ymax = self.workspace
        if not (xmin < xmax and ymin < ymax):
            fail("workspace", f"expected xmin < xmax and ymin < ymax, got {list(self.workspace)}")
        for key in ("n_markers", "marker_size", "marker_height", "inclination", "boundary_offset",
                    "n_obstacles", "obstacle_size", "obstacle_height"):
            lo, hi = getattr(self, key)
            if lo > hi:
                fail(key, f"expected [min, max] with min <= max, got [{lo}, {hi}]")
        if not 1 <= self.n_markers[0] <= self.n_markers[1] <= 3:
            fail("n_markers", f"expected 1 <= min <= max <= 3, got {list(self.n_markers)}")
        if not 0 <= self.n_obstacles[0] <= self.n_obstacles[1] <= 6:
            fail("n_obstacles", f"expected 0 <= min <= max <= 6, got {list(self.n_obstacles)}")
        for key in ("obstacle_size", "obstacle_height"):
            if getattr(self, key)[0] <= 0:
                fail(key, f"expected lengths > 0 m, got {list(getattr(self, key))}")
        if self.n_obstacles[1] > 0 and self.plate_clearance <= 0:
            fail("plate_clearance", f"expected a number > 0 m when n_obstacles allows boxes "
                                    f"({list(self.n_obstacles)}), so that no start lies inside a box, got "
                                    f"{self.plate_clearance}; 0.45 m keeps the whole robot clear")
        if self.marker_size[0] <= 0:
            fail("marker_size", f"expected sizes > 0 m, got {list(self.marker_size)}")
        if self.marker_height[0] < self.marker_size[1] / 2:
            fail("marker_height", f"the lowest centre height {self.marker_height[0]} m is below half the "
                                  f"largest marker_size ({self.marker_size[1] / 2} m), so a marker could "
                                  "reach below the ground; raise marker_height[0] or lower marker_size[1]")
        if not 0.0 < self.inclination[0] <= self.inclination[1] < math.pi:
            fail("inclination", f"expected 0 < min <= max < pi rad, got {list(self.inclination)}")
        if self.marker_points not in (4, 5, 9):
            fail("marker_points", f"expected 4, 5 or 9, got {self.marker_points}")
        if self.sides not in SIDES:
            fail("sides", f"expected one of {', '.join(map(repr, SIDES))}, got {self.sides!r}")
        if not 0.0 <= self.yaw_jitter < math.pi / 2:
            fail("yaw_jitter", f"expected a number in [0, pi/2) rad, got {self.yaw_jitter}")
        shortest_side = min(xmax - xmin, ymax - ymin)
        if not 0.0 <= self.corner_margin < shortest_side / 2:
            fail("corner_margin", f"expected a number in [0, {shortest_side / 2:g}) m (half the shortest "
                                  f"workspace side), got {self.corner_margin}")
        if not 0.0 <= self.edge_margin < shortest_side / 2:
            fail("edge_margin", f"expected a number in [0, {shortest_side / 2:g}) m (half the shortest "
                                f"workspace side), got {self.edge_margin}")
        reach = math.hypot(xmax - xmin - 2 * self.edge_margin, ymax - ymin - 2 * self.edge_margin)
        if self.min_start_goal_distance > reach:
            fail("min_start_goal_distance",
                 f"{self.min_start_goal_distance} m is longer than the diagonal of the region where start "
                 f"and goal may lie ({reach:.3f} m: workspace {list(self.workspace)} less edge_margin "
                 f"{self.edge_margin} m); lower it or enlarge the workspace")
        if not 0.0 <= self.cross_share <= 1.0:
            fail("cross_share", f"expected a number in [0, 1], got {self.cross_share}")
        if self.boundary_offset[0] < 0 and self.plate_clearance <= 0:
            fail("plate_clearance", f"expected a number > 0 m when boundary_offset[0] < 0 "
                                    f"({self.boundary_offset[0]} m puts markers inside the workspace, so a "
                                    f"start could lie inside a plate), got {self.plate_clearance}; "
                                    "0.45 m keeps the whole robot clear")
        for key in ("marker_spread", "min_marker_separation", "min_start_goal_distance", "clearance",
                    "plate_clearance", "obstacle_gap"):
            if getattr(self, key) < 0:
                fail(key, f"expected a number >= 0 m, got {getattr(self, key)}")
        if self.goal_tolerance <= 0:
            fail("goal_tolerance", f"expected a number > 0 m, got {self.goal_tolerance}")
        if self.resolution <= 0:
            fail("resolution", f"expected a number > 0 m, got {self.resolution}")
        if self.pool_size is not None and self.pool_size < 1:
            fail("pool_size", f"expected null or an integer >= 1, got {self.pool_size}")
        if self.max_layout_tries < 1:
            fail("max_layout_tries", f"expected an integer >= 1, got {self.max_layout_tries}")

    # ------------------------------------------------------------------ reading configs
    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, source: str = "<dict>", path: str = "") -> "LayoutSettings":
        """Settings from a config dict whose keys are the field names (all optional), read
        by the one config reader (:func:`fovgym.core.schema.read_dataclass`).

        Pairs are lists of two numbers; ``camera`` is a mapping of the scenario schema's
        camera keys, each defaulting to :data:`DEFAULT_CAMERA`'s. ``path`` is the key path
        of ``d`` inside a larger document, used in error messages.

        Raises:
            ScenarioError: for an unknown key, a wrong type or an inconsistent value,
                naming ``source`` and the key path.
        """
        return read_dataclass(Section({} if d is None else d, source, path), cls())

    def to_dict(self) -> dict[str, Any]:
        """Plain dict that :meth:`from_dict` reads back to equal settings."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["camera"] = _camera_dict(self.camera)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


def _read_camera(sec: Section, key: str, default: CameraSpec) -> CameraSpec:
    """``camera``: a mapping of the scenario schema's camera keys over ``default``'s."""
    raw = sec.raw(key, {})
    if not isinstance(raw, Mapping):
        raise sec.fail(key, f"expected a mapping of camera keys, got {type(raw).__name__}")
    return _parse_camera(Section({**_camera_dict(default), **raw}, sec.source, sec.key_path(key), sec.error))


def _camera_dict(cam: CameraSpec) -> dict[str, Any]:
    d: dict[str, Any] = {"h_fov": cam.h_fov, "v_fov": cam.v_fov, "width": cam.width, "height": cam.height,
                         "mount_height": cam.mount_height, "tilt_limits": list(cam.tilt_limits)}
    if cam.planning_fov is not None:
        d["planning_fov"] = list(cam.planning_fov)
    return d


# ---------------------------------------------------------------------------- markers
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


def _draw_marker(rng: np.random.Generator, settings: LayoutSettings, side: str,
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
    return {"center": [float(xy[0]), float(xy[1]), float(height)],
            "normal": marker_normal(inward, yaw, alpha).tolist(),
            "size": float(size), "points": settings.marker_points}


def _separated(markers: list[dict[str, Any]], min_distance: float) -> bool:
    centres = np.array([m["center"] for m in markers])
    gaps = np.linalg.norm(centres[:, None] - centres[None, :], axis=-1)
    return bool(np.all(gaps[np.triu_indices(len(markers), 1)] >= min_distance))


def draw_markers(rng: np.random.Generator, settings: LayoutSettings) -> list[dict[str, Any]]:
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


@dataclass(frozen=True)
class Layout:
    """What a layout draws before its start and goal: marker dicts and box-obstacle dicts
    of the scenario schema (world frame, m, rad)."""

    markers: tuple[dict[str, Any], ...]
    obstacles: tuple[dict[str, Any], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "markers", tuple(self.markers))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))


def draw_obstacles(rng: np.random.Generator, settings: LayoutSettings,
                   markers: "list[dict[str, Any]] | tuple[dict[str, Any], ...]") -> list[dict[str, Any]]:
    """Box-obstacle dicts: a count uniform in ``n_obstacles``; each box's centre uniform in
    the workspace less ``edge_margin``, its sides uniform in ``obstacle_size``, its height in
    ``obstacle_height`` and its yaw in [0, pi/2). A box whose footprint comes within
    ``obstacle_gap`` of a plate footprint or of an earlier box is drawn again, up to
    ``_MARKER_TRIES`` times; a box that finds no place is left out (the layout has fewer)."""
    count = int(rng.integers(settings.n_obstacles[0], settings.n_obstacles[1] + 1))
    xmin, ymin, xmax, ymax = settings.workspace
    m = settings.edge_margin
    taken = [shapely.Polygon(plate_footprint(_marker_of(d)).footprint()) for d in markers]
    boxes: list[dict[str, Any]] = []
    for _ in range(count):
        for _ in range(_MARKER_TRIES):
            box = {"center": [float(rng.uniform(xmin + m, xmax - m)), float(rng.uniform(ymin + m, ymax - m))],
                   "size": [float(rng.uniform(*settings.obstacle_size)), float(rng.uniform(*settings.obstacle_size))],
                   "yaw": float(rng.uniform(0.0, math.pi / 2)), "height": float(rng.uniform(*settings.obstacle_height))}
            footprint = shapely.Polygon(Obstacle(center=np.array(box["center"]), size=np.array(box["size"]),
                                                 yaw=box["yaw"]).footprint())
            if all(footprint.distance(other) >= settings.obstacle_gap for other in taken):
                taken.append(footprint)
                boxes.append(box)
                break
    return boxes


def _marker_of(d: dict[str, Any]) -> Marker:
    return Marker(center=np.asarray(d["center"], dtype=np.float64), normal=np.asarray(d["normal"], dtype=np.float64),
                  size=float(d["size"]), points=d["points"])


def draw_layout(rng: np.random.Generator, settings: LayoutSettings) -> Layout:
    """The markers (:func:`draw_markers`) and, when ``n_obstacles`` allows any, the boxes
    (:func:`draw_obstacles`) of one layout; without boxes nothing more is drawn from ``rng``."""
    markers = draw_markers(rng, settings)
    obstacles = draw_obstacles(rng, settings, markers) if settings.n_obstacles[1] > 0 else []
    return Layout(markers=markers, obstacles=obstacles)


# ---------------------------------------------------------------------------- scenarios
def _scenario_dict(settings: LayoutSettings, layout: Layout, start: Any, goal: Any, name: str) -> dict[str, Any]:
    return {"name": name, "description": "random layout (fovgym.layouts)",
            "camera": _camera_dict(settings.camera), "markers": list(layout.markers),
            "obstacles": list(layout.obstacles),
            "start": [float(v) for v in start], "goal": [float(v) for v in goal],
            "goal_tolerance": settings.goal_tolerance, "workspace": list(settings.workspace)}


def layout_scenario(settings: LayoutSettings, layout: Layout, name: str = "random") -> Scenario:
    """A validated scenario of ``layout`` with a placeholder start and goal: the workspace
    centre, or the first corner (less ``edge_margin``) that no box covers (the region
    depends on the camera, markers, obstacles and workspace only)."""
    xmin, ymin, xmax, ymax = settings.workspace
    m = settings.edge_margin
    boxes = [Obstacle(center=np.array(b["center"]), size=np.array(b["size"]), yaw=b["yaw"]) for b in layout.obstacles]
    candidates = [((xmin + xmax) / 2, (ymin + ymax) / 2), (xmin + m, ymin + m), (xmax - m, ymin + m),
                  (xmin + m, ymax - m), (xmax - m, ymax - m)]
    spot = next((xy for xy in candidates if not any(b.contains(xy) for b in boxes)), candidates[0])
    return load_scenario(_scenario_dict(settings, layout, (*spot, 0.0), spot, name), warn_infeasible=False)


def crosses(region: RNARegion, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """(K, 2), (K, 2) world points, m -> (K,) bool: the straight segment meets RNA."""
    if region.rna.is_empty or len(starts) == 0:
        return np.zeros(len(starts), dtype=bool)
    lines = shapely.linestrings(np.stack([starts, goals], axis=1))
    return shapely.intersects(region.rna, lines)


@dataclass
class _Failures:
    """Why layouts gave no start-goal pair (for the error message)."""

    no_free_space: int = 0
    too_close: int = 0
    no_crossing: int = 0
    no_straight: int = 0
    no_path: int = 0


def distance_to_boxes(points: np.ndarray, boxes: "list[Obstacle] | tuple[Obstacle, ...]") -> np.ndarray:
    """(K, 2) world points, m -> (K,) distance to the nearest box footprint, m (0 inside;
    +inf with no boxes)."""
    out = np.full(len(points), np.inf)
    for box in boxes:
        c, s = math.cos(box.yaw), math.sin(box.yaw)
        d = points - box.center
        local = np.abs(np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1))
        gap = np.maximum(local - np.asarray(box.size) / 2, 0.0)
        np.minimum(out, np.hypot(gap[:, 0], gap[:, 1]), out=out)
    return out


def draw_start_goal(rng: np.random.Generator, settings: LayoutSettings, region: RNARegion, cross: bool,
                    failures: _Failures | None = None,
                    keep_out: "tuple[Obstacle, ...]" = ()) -> tuple[np.ndarray, np.ndarray] | None:
    """Start (x, y, yaw) and goal (x, y), world frame, m and rad, for ``region``.

    Both lie in the workspace shrunk by ``edge_margin``, with ``signed_distance > clearance``
    from RNA, ``plate_clearance`` from every box of ``keep_out`` (the plates' footprints)
    and at least ``min_start_goal_distance`` apart; the straight segment between
    them crosses RNA iff ``cross``. The yaw is uniform in [-pi, pi). Candidates are drawn
    in a bounded number of batches; returns None when none fits (the layout cannot give
    such a pair, as far as the search can tell).
    """
    xmin, ymin, xmax, ymax = settings.workspace
    m = settings.edge_margin
    lo, hi = np.array([xmin + m, ymin + m]), np.array([xmax - m, ymax - m])
    stage = 0      # how far the best batch got: 0 no free point, 1 none far apart, 2 wrong kind
    for _ in range(_PAIR_ROUNDS):
        pts = rng.uniform(lo, hi, size=(_PAIR_BATCH, 2))
        free = pts[region.signed_distance(pts) > settings.clearance]
        if keep_out:
            free = free[distance_to_boxes(free, keep_out) >= settings.plate_clearance]
        k = len(free) // 2
        if k == 0:
            continue
        starts, goals = free[:k], free[k:2 * k]
        far = np.linalg.norm(goals - starts, axis=1) >= settings.min_start_goal_distance
        if not far.any():
            stage = max(stage, 1)
            continue
        stage = 2
        hits = np.flatnonzero(far)[crosses(region, starts[far], goals[far]) == cross]
        if len(hits) == 0:
            continue
        i = int(hits[0])
        yaw = rng.uniform(-math.pi, math.pi)
        return np.array([starts[i, 0], starts[i, 1], yaw]), goals[i]
    if failures is not None:
        reason = ("no_free_space", "too_close", "no_crossing" if cross else "no_straight")[stage]
        setattr(failures, reason, getattr(failures, reason) + 1)
    return None


_POOL_CACHE: OrderedDict[tuple, tuple[list[dict[str, Any]], RNARegion]] = OrderedDict()


def pool_layout(settings: LayoutSettings, index: int) -> Layout:
    """Layout ``index`` of the pool (drawn from seed (pool_seed, index))."""
    seq = np.random.SeedSequence([_POOL_SALT, settings.pool_seed, index])
    return draw_layout(np.random.default_rng(seq), settings)


def _layout(rng: np.random.Generator, settings: LayoutSettings,
            region_fn: RegionFn | None) -> tuple[Layout, RNARegion, str]:
    """Draw (or pick from the pool) one layout and its region."""
    # Fresh layouts are never seen twice: keep them out of exact_rna's memory and disk
    # caches, which would otherwise grow by one entry per episode.
    cached = settings.pool_size is not None
    compute = region_fn or (lambda sc: exact_rna(sc, resolution=settings.resolution, use_cache=cached))
    if settings.pool_size is None:
        layout = draw_layout(rng, settings)
        return layout, compute(layout_scenario(settings, layout)), "random"
    index = int(rng.integers(settings.pool_size))
    name = f"random-pool{settings.pool_seed}-{index}"
    key = (settings, index, region_fn)
    hit = _POOL_CACHE.get(key)
    if hit is None:
        layout = pool_layout(settings, index)
        hit = (layout, compute(layout_scenario(settings, layout, name)))
        _POOL_CACHE[key] = hit
        if len(_POOL_CACHE) > _POOL_CACHE_SIZE:
            _POOL_CACHE.popitem(last=False)
    else:
        _POOL_CACHE.move_to_end(key)
    return hit[0], hit[1], name


def path_exists(scenario: Scenario, region: RNARegion) -> bool:
    """Whether the RNA planner's graph (:func:`fovgym.control.paths.plan_path`, default settings)
    finds a path from the scenario's start to its goal around ``region``, its boxes and
    its marker plates (their footprints count as boxes here)."""
    plates = tuple(plate_footprint(m) for m in scenario.markers)
    try:
        plan_path(replace(scenario, obstacles=tuple(scenario.obstacles) + plates), region)
    except NoPathError:
        return False
    return True


def random_scenario(rng: np.random.Generator, settings: LayoutSettings | None = None,
                    region_fn: RegionFn | None = None) -> tuple[Scenario, RNARegion]:
    """A random layout, validated by :func:`fovgym.load_scenario`, and its RNA region.

    Args:
        rng: the only source of randomness (same generator state -> same scenario).
        settings: the generator settings (defaults: :class:`LayoutSettings()`).
        region_fn: scenario -> RNARegion; default the exact region at
            ``settings.resolution`` (about 0.2 s per fresh 6 m x 6 m layout at 0.1 m;
            ``analytic_rna`` takes about 2 ms). With a pool, regions are kept in memory
            per (settings, pool index, region_fn) and the default exact region also goes
            to exact_rna's disk cache; without a pool it is not cached anywhere.

    Returns:
        (scenario, region): the region is computed over the scenario's workspace.

    Raises:
        RuntimeError: when ``max_layout_tries`` layouts give no start-goal pair of the
            kind drawn; the message names the settings at fault.
    """
    settings = settings or LayoutSettings()
    cross = bool(rng.random() < settings.cross_share)
    failures = _Failures()
    for _ in range(settings.max_layout_tries):
        layout, region, name = _layout(rng, settings, region_fn)
        keep_out: tuple[Obstacle, ...] = ()
        if settings.plate_clearance > 0:
            placed = layout_scenario(settings, layout, name)
            keep_out = tuple(plate_footprint(m) for m in placed.markers) + tuple(placed.obstacles)
        pair = draw_start_goal(rng, settings, region, cross, failures, keep_out)
        if pair is not None:
            start, goal = pair
            # start and goal were drawn outside RNA by a clearance: no need to check them again
            scenario = load_scenario(_scenario_dict(settings, layout, start, goal, name), warn_infeasible=False)
            if layout.obstacles and not path_exists(scenario, region):
                failures.no_path += 1
                continue
            return scenario, region
    raise RuntimeError(_impossible_message(settings, cross, failures))


def _impossible_message(settings: LayoutSettings, cross: bool, f: _Failures) -> str:
    kind = "crosses" if cross else "stays clear of"
    lines = [f"random_scenario: no start-goal pair whose straight line {kind} RNA in "
             f"{settings.max_layout_tries} layouts (max_layout_tries):"]
    if f.no_free_space:
        lines.append(f"  {f.no_free_space} layouts left no point with clearance={settings.clearance} m "
                     f"from RNA inside workspace={list(settings.workspace)} less edge_margin="
                     f"{settings.edge_margin} m; lower clearance or edge_margin, or use smaller markers")
    if f.too_close:
        lines.append(f"  {f.too_close} layouts had no free points min_start_goal_distance="
                     f"{settings.min_start_goal_distance} m apart; lower it or enlarge the workspace")
    if f.no_crossing:
        lines.append(f"  {f.no_crossing} layouts had no straight line crossing RNA (RNA too small or "
                     f"empty); lower cross_share={settings.cross_share} or use larger/more spread markers "
                     f"(marker_size={list(settings.marker_size)}, n_markers={list(settings.n_markers)})")
    if f.no_straight:
        lines.append(f"  {f.no_straight} layouts had no straight line clear of RNA (RNA too large); raise "
                     f"cross_share={settings.cross_share} or use fewer/smaller markers, or a larger "
                     f"workspace")
    if f.no_path:
        lines.append(f"  {f.no_path} layouts had boxes that left the RNA planner no path from start to goal; "
                     f"lower n_obstacles={list(settings.n_obstacles)} or obstacle_size="
                     f"{list(settings.obstacle_size)}")
    return "\n".join(lines)


__all__ = ["DEFAULT_CAMERA", "Layout", "LayoutSettings", "SIDES", "crosses", "draw_layout", "draw_markers",
           "draw_obstacles", "draw_start_goal", "layout_scenario", "marker_normal", "path_exists", "pool_layout",
           "random_scenario"]
