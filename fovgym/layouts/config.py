"""How random layouts are drawn: :class:`LayoutConfig`, declared field by field (bounds in each
field's metadata, the checks across fields in :data:`RULES`), and the camera family of the
v2 layouts (:class:`CameraRangesConfig`). Lengths in m, angles in rad, sizes in px.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

from fovgym.core.deprecation import renamed
from fovgym.core.errors import ConfigError, ScenarioError
from fovgym.core.schema import Rule, Section, check_fields, option, read_dataclass
from fovgym.geometry.detection import DetectionConfig
from fovgym.geometry.scenario import CameraConfig, camera_to_dict, parse_camera

SIDES = ("same", "any")
"""``sides`` choices: all markers of a layout on one side of the workspace, or each on its own."""
OBSTACLE_KINDS = ("box", "wall", "pillar")
"""``obstacle_kinds`` choices: a box of any size and height, a thin wall with a gap the robot
fits through (two boxes in line), a pillar (a small tall box)."""
POINT_LAYOUTS = (4, 5, 9)


def square_pixel_v_fov(h_fov: float, width: int, height: int) -> float:
    """Vertical aperture, rad, that gives square pixels (fx = fy) for ``h_fov``."""
    return 2.0 * math.atan(math.tan(h_fov / 2) * height / width)


DEFAULT_CAMERA = CameraConfig(h_fov=1.13, v_fov=round(square_pixel_v_fov(1.13, 640, 480), 4),
                              width=640, height=480, mount_height=0.4, tilt_limits=(-1.2, 1.2))
"""paper_sim's camera (theta = 1.13 rad, h_c = 0.4 m, tilt within +-1.2 rad) at 640x480 px
with square pixels (phi = 0.8873 rad)."""


def _read_camera(sec: Section, key: str, default: CameraConfig) -> CameraConfig:
    """``camera``: a mapping of the scenario schema's camera keys over ``default``'s."""
    raw = sec.raw(key, {})
    if not isinstance(raw, Mapping):
        raise sec.fail(key, f"expected a mapping of camera keys, got {type(raw).__name__}")
    return parse_camera(Section({**camera_to_dict(default), **raw}, sec.source, sec.key_path(key), sec.error))


def _read_points(sec: Section, key: str, default: tuple[int, ...]) -> tuple[int, ...]:
    """``marker_points``: 4, 5 or 9, or a list of them (each marker draws one)."""
    raw = sec.raw(key, list(default))
    items = [raw] if isinstance(raw, int) and not isinstance(raw, bool) else raw
    if isinstance(items, (str, bytes)) or not isinstance(items, (list, tuple)) or not items or \
            any(isinstance(v, bool) or v not in POINT_LAYOUTS for v in items):
        raise sec.fail(key, f"expected 4, 5 or 9, or a non-empty list of them, got {raw!r}")
    return tuple(int(v) for v in items)


@dataclass(frozen=True)
class CameraRangesConfig:
    """The camera family of a layout family: each layout draws its own camera (FovNavRandom-v2).

    Attributes:
        h_fov: (min, max) horizontal aperture theta, rad.
        aspects: image aspect ratios width / height to draw from (square pixels: phi follows).
        widths: image widths to draw from, px (the height follows the aspect).
        mount_height: (min, max) optical centre above the ground, m.
        tilt_down: (min, max) of the lowest tilt, rad (negative: down).
        tilt_up: (min, max) of the highest tilt, rad.
    """

    h_fov: tuple[float, float] = option((0.6, 1.3), "rad, horizontal aperture", lo=0.05, hi=3.0, ordered=True)
    aspects: tuple[float, ...] = option((4 / 3, 16 / 9, 1.0), "width / height", lo=0.2, hi=5.0)
    widths: tuple[int, ...] = option((320, 640, 1280), "px", lo=16, hi=8192)
    mount_height: tuple[float, float] = option((0.3, 0.6), "m", lo=0.27, hi=3.0, ordered=True)
    tilt_down: tuple[float, float] = option((-1.3, -0.6), "rad", lo=-math.pi / 2, hi=0.0, ordered=True)
    tilt_up: tuple[float, float] = option((0.6, 1.3), "rad", lo=0.0, hi=math.pi / 2, ordered=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            cast = int if f.name == "widths" else float
            object.__setattr__(self, f.name, tuple(cast(v) for v in getattr(self, f.name)))
        check_fields(self, "CameraRangesConfig")

    def widest(self) -> CameraConfig:
        """A camera with the family's widest tilt range (it sets the observation space's bounds)."""
        return CameraConfig(h_fov=self.h_fov[1], v_fov=square_pixel_v_fov(self.h_fov[1], 4, 3), width=640,
                            height=480, mount_height=self.mount_height[1],
                            tilt_limits=(self.tilt_down[0], self.tilt_up[1]))


@dataclass(frozen=True)
class LayoutConfig:
    """How :func:`fovgym.layouts.random_scenario` draws layouts. Lengths in m, angles in rad.

    Attributes:
        workspace: (xmin, ymin, xmax, ymax) of the ground region the robot may use, m.
        camera: the robot's pan-tilt camera (every layout's, unless ``cameras`` is set).
        cameras: a camera family: each layout draws its own camera from it (None: ``camera``).
        goal_tolerance: the scenario's goal tolerance, m.
        n_markers: (min, max) number of markers per layout, inclusive, within 1..3.
        marker_size: (min, max) side of a square marker, m.
        marker_height: (min, max) height of a marker's centre above the ground, m. Every
            feature point must stay at z >= 0, so min >= max size / 2 is required.
        inclination: (min, max) alpha = acos(n_z), rad, within (0, pi): pi/2 is a vertical
            marker, acute leans back (normal up), obtuse leans forward (normal down).
        marker_points: feature-point layout of the markers: 4, 5 or 9, or a list of them
            that each marker draws from.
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
        n_obstacles: (min, max) obstacles per layout, inclusive, within 0..6 (default
            (0, 0): none, and nothing drawn for them).
        obstacle_kinds: the kinds each obstacle draws from (:data:`OBSTACLE_KINDS`); with
            one kind nothing is drawn for it.
        obstacle_size: (min, max) side of a box's footprint, m (each side drawn apart).
        obstacle_height: (min, max) height of a box, m.
        obstacle_gap: obstacles keep this distance from every plate footprint and from each
            other, m.
        wall_length: (min, max) length of a wall with its gap, m.
        wall_gap: (min, max) width of a wall's gap, m.
        wall_thickness: a wall's thickness, m.
        wall_height: (min, max) height of a wall, m.
        pillar_size: (min, max) side of a pillar's square footprint, m.
        pillar_height: (min, max) height of a pillar, m.
        yaw_jitter: largest angle between the horizontal part of a marker's normal and the
            inward normal of its side, rad, in [0, pi/2).
        min_marker_separation: smallest distance between two marker centres, m.
        cross_share: probability that the straight start-goal segment crosses RNA.
        min_start_goal_distance: smallest start-goal distance, m.
        clearance: start and goal keep a signed distance > clearance from RNA, m.
        edge_margin: start and goal keep this distance from the workspace edges, m.
        check_path: every layout's RNA planner path from start to goal must exist (without
            it, only layouts with obstacles are checked).
        resolution: grid spacing of the default exact region, m.
        pool_size: number of distinct marker layouts, or None for a fresh layout per call.
        pool_seed: which pool (the layouts are drawn from seeds (pool_seed, index)).
        max_layout_tries: layouts drawn per call before giving up with a RuntimeError.
        detection: the detector limits of the layouts' scenarios (their ``detection:``
            section), None for the camera model's defaults (FovNavRandom-v2: the limits
            calibrated against OpenCV's AprilTag detector, ``V2_DETECTION``).
    """

    workspace: tuple[float, float, float, float] = (-3.0, -3.0, 3.0, 3.0)
    camera: CameraConfig = option(DEFAULT_CAMERA, "the robot's camera (scenario camera keys)", reader=_read_camera)
    cameras: CameraRangesConfig | None = option(None, "a camera family each layout draws from (null: camera)")
    goal_tolerance: float = option(0.15, "m", lo=0.0, lo_open=True)
    n_markers: tuple[int, int] = option((1, 3), "markers per layout", lo=1, hi=3, ordered=True)
    marker_size: tuple[float, float] = option((0.2, 0.5), "m", lo=0.0, lo_open=True, ordered=True)
    marker_height: tuple[float, float] = option((0.3, 1.6), "m", ordered=True)
    inclination: tuple[float, float] = option((math.radians(50.0), math.radians(130.0)), "rad",
                                              lo=0.0, lo_open=True, hi=math.pi, hi_open=True, ordered=True)
    marker_points: tuple[int, ...] = option((5,), "4, 5 or 9 (or a list to draw from)", reader=_read_points,
                                            choices=POINT_LAYOUTS)
    sides: str = option("same", "'same' or 'any'", choices=SIDES)
    marker_spread: float = option(3.0, "m", lo=0.0)
    corner_margin: float = option(0.5, "m", lo=0.0)
    boundary_offset: tuple[float, float] = option((0.0, 0.3), "m", ordered=True)
    plate_clearance: float = option(0.0, "m", lo=0.0)
    n_obstacles: tuple[int, int] = option((0, 0), "obstacles per layout", lo=0, hi=6, ordered=True)
    obstacle_kinds: tuple[str, ...] = option(("box",), "kinds to draw from", choices=OBSTACLE_KINDS)
    obstacle_size: tuple[float, float] = option((0.3, 1.2), "m", lo=0.0, lo_open=True, ordered=True)
    obstacle_height: tuple[float, float] = option((0.3, 1.5), "m", lo=0.0, lo_open=True, ordered=True)
    obstacle_gap: float = option(0.4, "m", lo=0.0)
    wall_length: tuple[float, float] = option((2.0, 3.5), "m", lo=0.0, lo_open=True, ordered=True)
    wall_gap: tuple[float, float] = option((0.8, 1.2), "m", lo=0.0, lo_open=True, ordered=True)
    wall_thickness: float = option(0.1, "m", lo=0.0, lo_open=True)
    wall_height: tuple[float, float] = option((0.4, 2.0), "m", lo=0.0, lo_open=True, ordered=True)
    pillar_size: tuple[float, float] = option((0.15, 0.3), "m", lo=0.0, lo_open=True, ordered=True)
    pillar_height: tuple[float, float] = option((1.0, 2.5), "m", lo=0.0, lo_open=True, ordered=True)
    yaw_jitter: float = option(math.radians(20.0), "rad", lo=0.0, hi=math.pi / 2, hi_open=True)
    min_marker_separation: float = option(0.6, "m", lo=0.0)
    cross_share: float = option(0.5, "probability", lo=0.0, hi=1.0)
    min_start_goal_distance: float = option(2.5, "m", lo=0.0)
    clearance: float = option(0.3, "m", lo=0.0)
    edge_margin: float = option(0.3, "m", lo=0.0)
    check_path: bool = option(False, "every layout's planner path must exist")
    resolution: float = option(0.1, "m", lo=0.0, lo_open=True)
    pool_size: int | None = option(None, "distinct layouts, or null for a fresh one per call", lo=1)
    pool_seed: int = option(0, "which pool", lo=0)
    max_layout_tries: int = option(50, "layouts drawn per call before giving up", lo=1)
    detection: DetectionConfig | None = option(None, "the detector limits of the layouts' scenarios, {max_view_angle "
                                               "rad, min_marker_px px} (null: the camera model's defaults)")

    def __post_init__(self) -> None:
        # lists (from code or YAML) become tuples, so settings stay hashable (pool cache key)
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, (list, tuple)):
                cast = int if f.name in ("n_markers", "n_obstacles", "marker_points") else (
                    str if f.name == "obstacle_kinds" else float)
                object.__setattr__(self, f.name, tuple(cast(v) for v in value))
            elif f.name == "marker_points" and isinstance(value, int):
                object.__setattr__(self, f.name, (int(value),))
        check_fields(self, "LayoutConfig", RULES)

    @property
    def space_camera(self) -> CameraConfig:
        """The camera whose tilt limits bound the observation space of every layout."""
        return self.camera if self.cameras is None else self.cameras.widest()

    @property
    def max_points(self) -> int:
        """The most feature points a layout can have (the length of ``info["visible"]``)."""
        return self.n_markers[1] * max(self.marker_points)

    # ------------------------------------------------------------------ reading configs
    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None, source: str = "<dict>", path: str = "",
                  error: type[ConfigError] = ScenarioError) -> "LayoutConfig":
        """Settings from a config dict whose keys are the field names (all optional), read
        by the one config reader (:func:`fovgym.core.schema.read_dataclass`).

        Pairs are lists of two numbers; ``camera`` is a mapping of the scenario schema's
        camera keys, each defaulting to :data:`DEFAULT_CAMERA`'s. ``path`` is the key path
        of ``d`` inside a larger document, used in error messages.

        Raises:
            ScenarioError (or ``error``): for an unknown key, a wrong type or an inconsistent
                value, naming ``source`` and the key path.
        """
        return read_dataclass(Section({} if d is None else d, source, path, error), cls())

    def to_dict(self) -> dict[str, Any]:
        """Plain dict that :meth:`from_dict` reads back to equal settings."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["camera"] = camera_to_dict(self.camera)
        if self.cameras is not None:
            out["cameras"] = {f.name: list(getattr(self.cameras, f.name)) for f in fields(self.cameras)}
        out["marker_points"] = self.marker_points[0] if len(self.marker_points) == 1 else list(self.marker_points)
        if self.detection is not None:
            out["detection"] = {f.name: getattr(self.detection, f.name) for f in fields(self.detection)}
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


def _shortest_side(c: LayoutConfig) -> float:
    return min(c.workspace[2] - c.workspace[0], c.workspace[3] - c.workspace[1])


def _reach(c: LayoutConfig) -> float:
    xmin, ymin, xmax, ymax = c.workspace
    return math.hypot(xmax - xmin - 2 * c.edge_margin, ymax - ymin - 2 * c.edge_margin)


RULES: tuple[Rule, ...] = (
    Rule("workspace", lambda c: c.workspace[0] < c.workspace[2] and c.workspace[1] < c.workspace[3],
         lambda c: f"expected xmin < xmax and ymin < ymax, got {list(c.workspace)}"),
    Rule("plate_clearance", lambda c: c.n_obstacles[1] == 0 or c.plate_clearance > 0,
         lambda c: f"expected a number > 0 m when n_obstacles allows boxes ({list(c.n_obstacles)}), so that no "
                   f"start lies inside a box, got {c.plate_clearance}; 0.45 m keeps the whole robot clear"),
    Rule("marker_height", lambda c: c.marker_height[0] >= c.marker_size[1] / 2,
         lambda c: f"the lowest centre height {c.marker_height[0]} m is below half the largest marker_size "
                   f"({c.marker_size[1] / 2} m), so a marker could reach below the ground; raise "
                   "marker_height[0] or lower marker_size[1]"),
    Rule("corner_margin", lambda c: c.corner_margin < _shortest_side(c) / 2,
         lambda c: f"expected a number in [0, {_shortest_side(c) / 2:g}) m (half the shortest workspace side), "
                   f"got {c.corner_margin}"),
    Rule("edge_margin", lambda c: c.edge_margin < _shortest_side(c) / 2,
         lambda c: f"expected a number in [0, {_shortest_side(c) / 2:g}) m (half the shortest workspace side), "
                   f"got {c.edge_margin}"),
    Rule("min_start_goal_distance", lambda c: c.min_start_goal_distance <= _reach(c),
         lambda c: f"{c.min_start_goal_distance} m is longer than the diagonal of the region where start and goal "
                   f"may lie ({_reach(c):.3f} m: workspace {list(c.workspace)} less edge_margin {c.edge_margin} m); "
                   "lower it or enlarge the workspace"),
    Rule("plate_clearance", lambda c: c.boundary_offset[0] >= 0 or c.plate_clearance > 0,
         lambda c: f"expected a number > 0 m when boundary_offset[0] < 0 ({c.boundary_offset[0]} m puts markers "
                   f"inside the workspace, so a start could lie inside a plate), got {c.plate_clearance}; 0.45 m "
                   "keeps the whole robot clear"),
    Rule("wall_gap", lambda c: c.wall_gap[1] < c.wall_length[0],
         lambda c: f"the widest gap {c.wall_gap[1]} m must be shorter than the shortest wall_length "
                   f"{c.wall_length[0]} m"),
)
"""The checks across fields of :class:`LayoutConfig` (each names the field at fault)."""

__getattr__ = renamed(__name__, {"LayoutSettings": "LayoutConfig"})
"""The 0.1 name, with a warning (:mod:`fovgym.core.deprecation`)."""
