"""Scenario dataclasses and YAML loading with full validation.

A scenario is one layout: the camera, the planar markers with their feature points,
the start pose, the goal, the workspace and optional box obstacles. World frame: z up,
ground z = 0, yaw from +x towards +y; metres and radians. See ``configs/scenarios/``.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from fovgym.core.deprecation import renamed
from fovgym.core.errors import ScenarioError
from fovgym.core.resources import DataKind, resolve_yaml, shipped_names
from fovgym.core.schema import Section, check_vector
from fovgym.geometry.camera import CameraConfig
from fovgym.geometry.detection import Box, DetectionConfig, VisibilityModel, detectable, parse_model
from fovgym.geometry.visibility import best_view

POINT_LAYOUTS = (4, 5, 9)
PLATE_QUIET_ZONE = 0.15
"""White border around a marker's square on its plate, per side, in units of the marker size."""
PLATE_THICKNESS = 0.01
"""m: a marker plate reaches this far behind the marker plane."""
TAG_FAMILY_SIZE = 587
"""Number of tags in the AprilTag 36h11 family: ``markers[i].tag_id`` lies in [0, 586]."""


class _YamlLoader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-3`` and ``2.5e3`` as floats.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent, so
    ``size: 5e-1`` used to arrive as the string ``'5e-1'`` and fail as "not a number".
    """


def _mapping_without_duplicates(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    """Build a mapping, refusing a key written twice (YAML would keep the last silently)."""
    seen: set = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:  # a list or mapping as key: construct_mapping names it below
            continue
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (each key may appear once)", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_YamlLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)
_YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9][0-9_]*)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


class ScenarioWarning(UserWarning):
    """A scenario that loads but is probably not what its author meant (see
    :func:`_check_markers_face_workspace`); the message names source and key path."""

    def __init__(self, source: str, key: str, problem: str):
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}")


def _points_key(points: "int | np.ndarray") -> Any:
    return tuple(map(tuple, points.tolist())) if isinstance(points, np.ndarray) else points


@dataclass(frozen=True)
class Marker:
    """A square planar marker.

    Attributes:
        center: (3,) world position of the square's centre, m.
        normal: (3,) unit normal (the side the marker faces).
        size: side length, m.
        points: 4 (corners), 5 (centre + corners), 9 (3x3 grid), or an explicit
            (K, 3) array of world points.
        tag_id: the AprilTag 36h11 id the square carries in the v2 ids' images, in
            [0, ``TAG_FAMILY_SIZE``); None (the default) means the marker's index in its
            scenario (:meth:`Scenario.tag_ids`).
    """

    center: np.ndarray
    normal: np.ndarray
    size: float
    points: int | np.ndarray = 5
    tag_id: int | None = None

    # The fields hold arrays, so the generated __eq__/__hash__ would raise; compare values.
    def _key(self) -> tuple:
        return (tuple(self.center.tolist()), tuple(self.normal.tolist()), self.size,
                _points_key(self.points), self.tag_id)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Marker):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """In-plane unit axes (u, w): u = normalize(z x n) (x when n || z), w = n x u."""
        n = self.normal
        u = np.cross([0.0, 0.0, 1.0], n)
        norm = np.linalg.norm(u)
        u = np.array([1.0, 0.0, 0.0]) if norm < 1e-9 else u / norm
        w = np.cross(n, u)
        return u, w

    def feature_points(self) -> np.ndarray:
        """(K, 3) float64 feature points in the world frame."""
        if isinstance(self.points, np.ndarray):
            return self.points.copy()
        u, w = self.axes()
        h = self.size / 2
        corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
        if self.points == 4:
            offsets = corners
        elif self.points == 5:
            offsets = [(0, 0)] + corners
        else:
            offsets = [(i, j) for j in (-1, 0, 1) for i in (-1, 0, 1)]
        return np.array([self.center + h * (a * u + b * w) for a, b in offsets], dtype=np.float64)

    def corners(self) -> np.ndarray:
        """(4, 3) corners of the square (for drawing and the simulator)."""
        return replace(self, points=4).feature_points()

    @property
    def plate_half_side(self) -> float:
        """Half the side of the plate that carries the square and its quiet zone, m."""
        return self.size * (0.5 + PLATE_QUIET_ZONE)

    def plate_box(self) -> Box:
        """The plate as a solid: the square with its quiet zone, ``PLATE_THICKNESS`` deep
        behind the marker plane (the PyBullet world's collision box; it occludes)."""
        u, w = self.axes()
        half = self.plate_half_side
        return Box(centre=self.center - 0.5 * PLATE_THICKNESS * self.normal, axes=np.stack([u, w, self.normal]),
                   half=np.array([half, half, 0.5 * PLATE_THICKNESS]))

    @property
    def inclination(self) -> float:
        """Inclination alpha of the marker plane to the ground plane, rad in [0, pi].

        alpha = acos(n_z): pi/2 for a vertical marker, acute when the marker leans back
        (its normal points upwards), obtuse when it leans forward (normal points down).
        """
        return float(math.acos(float(np.clip(self.normal[2], -1.0, 1.0))))


@dataclass(frozen=True)
class Obstacle:
    """A box obstacle standing on the ground: centre (x, y), m; size (sx, sy), m; yaw, rad."""

    center: np.ndarray
    size: np.ndarray
    yaw: float = 0.0
    height: float = 0.5

    def _key(self) -> tuple:
        return (tuple(self.center.tolist()), tuple(self.size.tolist()), self.yaw, self.height)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Obstacle):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def footprint(self) -> np.ndarray:
        """(4, 2) corners of the footprint, counter-clockwise."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.size / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + self.center

    def box(self) -> Box:
        """The obstacle as a solid: its footprint from z = 0 to ``height``, m."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Box(centre=np.array([self.center[0], self.center[1], 0.5 * self.height]),
                   axes=np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]),
                   half=np.array([0.5 * self.size[0], 0.5 * self.size[1], 0.5 * self.height]))

    def contains(self, xy: np.ndarray) -> bool:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(xy, dtype=float) - self.center
        local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        return bool(np.all(np.abs(local) <= self.size / 2))


def plate_footprint(marker: Marker, thickness: float = PLATE_THICKNESS) -> Obstacle:
    """The ground footprint of a marker plate as a box obstacle (world frame, m).

    The plate is the square of side ``size`` spanned by the marker axes (u horizontal,
    w = n x u) plus ``thickness`` behind the marker plane (along -n). Its orthographic
    projection on the ground is a rectangle: ``size`` along u, and ``size * |w_xy|`` plus
    the projected thickness across it.
    """
    u, w = marker.axes()
    n = marker.normal / np.linalg.norm(marker.normal)
    across = np.array([-u[1], u[0]])                        # ground direction across u
    w_xy, n_xy = float(abs(w[:2] @ across)), float(n[:2] @ across)
    depth = marker.size * w_xy + thickness * abs(n_xy)
    centre = marker.center[:2] - 0.5 * thickness * n[:2]
    return Obstacle(center=np.asarray(centre, dtype=np.float64),
                    size=np.array([marker.size, max(depth, thickness)], dtype=np.float64),
                    yaw=math.atan2(u[1], u[0]), height=float(marker.center[2] + 0.5 * marker.size))



@dataclass(frozen=True)
class Scenario:
    """One layout. ``start`` = (x, y, yaw); ``goal`` = (x, y); ``workspace`` = (xmin, ymin, xmax, ymax)."""

    name: str
    camera: CameraConfig
    markers: tuple[Marker, ...]
    start: tuple[float, float, float]
    goal: tuple[float, float]
    goal_tolerance: float = 0.15
    workspace: tuple[float, float, float, float] = (-5.0, -5.0, 5.0, 5.0)
    obstacles: tuple[Obstacle, ...] = ()
    detection: DetectionConfig = DetectionConfig()
    description: str = ""
    source: str = field(default="<dict>", compare=False)  # where it came from, not content

    def __post_init__(self) -> None:
        seen: dict[int, int] = {}
        for i, tag in enumerate(self.tag_ids()):
            if tag in seen:
                raise ScenarioError(self.source, f"markers[{i}].tag_id",
                                    f"tag id {tag} is already used by markers[{seen[tag]}] (a marker without "
                                    "tag_id carries its index); expected distinct tag ids within a scenario")
            seen[tag] = i

    def tag_ids(self) -> tuple[int, ...]:
        """The AprilTag 36h11 id of each marker: its ``tag_id``, else its index."""
        return tuple(i if m.tag_id is None else int(m.tag_id) for i, m in enumerate(self.markers))

    def feature_points(self) -> np.ndarray:
        """(N, 3) float64: the feature points of every marker, world frame."""
        return np.concatenate([m.feature_points() for m in self.markers], axis=0)

    def to_dict(self) -> dict[str, Any]:
        """A plain dict of the schema (round-trips through :func:`load_scenario`)."""
        camera = camera_to_dict(self.camera)
        markers = []
        for m in self.markers:
            pts = m.points.tolist() if isinstance(m.points, np.ndarray) else m.points
            markers.append({"center": m.center.tolist(), "normal": m.normal.tolist(),
                            "size": m.size, "points": pts})
            if m.tag_id is not None:       # written only when set, so older layouts keep their hashes
                markers[-1]["tag_id"] = int(m.tag_id)
        return {
            "name": self.name, "description": self.description, "camera": camera, "markers": markers,
            "start": list(self.start), "goal": list(self.goal), "goal_tolerance": self.goal_tolerance,
            "workspace": list(self.workspace),
            "obstacles": [{"center": o.center.tolist(), "size": o.size.tolist(), "yaw": o.yaw,
                           "height": o.height} for o in self.obstacles],
            "detection": {"max_view_angle": self.detection.max_view_angle,
                          "min_marker_px": self.detection.min_marker_px},
        }

    def content_hash(self, keys: tuple[str, ...] = ("camera", "markers", "workspace")) -> str:
        """Stable hash of the parts of the layout named in ``keys`` (for caches)."""
        d = self.to_dict()
        blob = json.dumps({k: d[k] for k in keys}, sort_keys=True, default=float)
        return hashlib.sha256(blob.encode()).hexdigest()[:20]


def camera_to_dict(cam: CameraConfig) -> dict[str, Any]:
    """The ``camera`` section of the scenario schema (round-trips through :func:`parse_camera`)."""
    d: dict[str, Any] = {"h_fov": cam.h_fov, "v_fov": cam.v_fov, "width": cam.width, "height": cam.height,
                         "mount_height": cam.mount_height, "tilt_limits": list(cam.tilt_limits)}
    if cam.planning_fov is not None:
        d["planning_fov"] = list(cam.planning_fov)
    return d


# ---------------------------------------------------------------------------- loading
def load_scenario(src: "str | Path | Mapping[str, Any] | Scenario", *, warn_infeasible: bool = True) -> Scenario:
    """Load a scenario from a shipped name, a YAML path or a dict of the schema.

    With ``warn_infeasible`` (the default) a :class:`ScenarioWarning` says when the start or
    the goal lies inside RNA (the exact region: no pan/tilt keeps every feature point in view
    there; decided by two best-view evaluations, not a grid).

    Raises:
        ScenarioError: naming the file, the key path and what is allowed.
    """
    if isinstance(src, Scenario):
        return src
    scenario = _load(src)
    if warn_infeasible:
        warn_if_infeasible(scenario)
    return scenario


def warn_if_infeasible(scenario: "Scenario", model: "VisibilityModel | str" = VisibilityModel.FOV) -> None:
    """Warn (:class:`ScenarioWarning`) for a start or goal inside the exact RNA (no pan/tilt
    keeps every feature point in the image: two best-view evaluations) and, under the camera
    model, for one from which some feature point is undetectable (:mod:`fovgym.geometry.detection`)."""
    h_c = scenario.camera.mount_height
    centres = np.array([[scenario.start[0], scenario.start[1], h_c], [scenario.goal[0], scenario.goal[1], h_c]])
    margin = best_view(scenario.camera, scenario.feature_points(), centres).margin
    seen = detectable(scenario, centres) if parse_model(model) is VisibilityModel.CAMERA else None
    for k, (key, value) in enumerate(zip(("start", "goal"), margin)):
        refusal = " (the RNA planner refuses a goal inside RNA)" if key == "goal" else ""
        if value < 0:
            warnings.warn(ScenarioWarning(
                scenario.source, key, f"lies inside RNA: the best pan/tilt there leaves a feature point "
                f"{-value:.1f} px outside the image, so no head pose keeps every point in view; move the "
                f"{key}" + refusal), stacklevel=3)
        elif seen is not None and not seen[k].all():
            hidden = np.flatnonzero(~seen[k]).tolist()
            warnings.warn(ScenarioWarning(
                scenario.source, key, f"lies inside RNA under the camera model: feature points {hidden} cannot be "
                f"detected from there (behind their plate, beyond detection.max_view_angle, too small, or "
                f"hidden by an obstacle or another plate); move the {key}" + refusal), stacklevel=3)


def _load(src: "str | Path | Mapping[str, Any]") -> "Scenario":
    if isinstance(src, Mapping):
        return parse_scenario(src, "<dict>")
    if not isinstance(src, (str, Path)):
        raise ScenarioError("<argument>", "src",
                            f"expected a scenario name, a YAML path or a dict, got {type(src).__name__}")
    path = resolve_yaml(src, DataKind.SCENARIO, ScenarioError)
    try:
        data = yaml.load(path.read_text(encoding="utf-8"), Loader=_YamlLoader)
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), "", f"not valid YAML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(str(path), "", f"cannot read the file as UTF-8 text: {exc}") from None
    return parse_scenario(data, str(path))


def check_scenario(scenario: object, name: str = "scenario") -> None:
    """Raise ScenarioError unless ``scenario`` is a :class:`Scenario` (for functions that
    take a loaded scenario: a name, path or dict must go through :func:`load_scenario`)."""
    if not isinstance(scenario, Scenario):
        raise ScenarioError("<argument>", name, f"expected a fovgym.Scenario (use fovgym.load_scenario(...) "
                                                f"for a name, YAML path or dict), got {type(scenario).__name__}")


def shipped_scenarios() -> list[str]:
    """Names of the shipped scenarios (``configs/scenarios/*.yaml``, ``fovgym.configs`` when installed)."""
    return shipped_names(DataKind.SCENARIO)


def parse_scenario(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a scenario document and build the :class:`Scenario`."""
    root = Section(data, source)
    name = root.string("name", Path(source).stem if source != "<dict>" else "custom")
    description = root.string("description", "")
    camera = parse_camera(root.section("camera"))
    marker_list = root.sequence("markers")
    if not marker_list:
        raise root.fail("markers", "expected at least one marker")
    markers = tuple(_parse_marker(Section(m, source, f"markers[{i}]")) for i, m in enumerate(marker_list))
    _check_duplicate_markers(markers, root)
    workspace = root.vector("workspace", 4, (-5.0, -5.0, 5.0, 5.0))
    if workspace[0] >= workspace[2] or workspace[1] >= workspace[3]:
        raise root.fail("workspace", f"expected xmin < xmax and ymin < ymax, got {workspace.tolist()}")
    _check_markers_face_workspace(markers, workspace, camera.mount_height, root)
    start = root.vector("start", 3)
    goal = root.vector("goal", 2)
    for key, xy in (("start", start[:2]), ("goal", goal)):
        if not _inside(xy, workspace):
            raise root.fail(key, f"position {xy.tolist()} lies outside the workspace {workspace.tolist()}")
    goal_tolerance = root.number("goal_tolerance", 0.15, lo=0.0, lo_open=True)
    obstacles = tuple(_parse_obstacle(Section(o, source, f"obstacles[{i}]"))
                      for i, o in enumerate(root.sequence("obstacles", [])))
    for i, obs in enumerate(obstacles):
        for key, xy in (("start", start[:2]), ("goal", goal)):
            if obs.contains(xy):
                raise root.fail(f"obstacles[{i}]", f"the obstacle covers the {key} {xy.tolist()}; "
                                                   f"move it or the {key}")
    detection = _parse_detection(root.section("detection", {}))
    root.done()
    return Scenario(name=name, camera=camera, markers=markers, start=tuple(start.tolist()),
                    goal=tuple(goal.tolist()), goal_tolerance=goal_tolerance,
                    workspace=tuple(workspace.tolist()), obstacles=obstacles, detection=detection,
                    description=description, source=source)


def _inside(xy: np.ndarray, ws: np.ndarray) -> bool:
    return bool(ws[0] <= xy[0] <= ws[2] and ws[1] <= xy[1] <= ws[3])


def parse_camera(sec: Section) -> CameraConfig:
    """The camera of a scenario's ``camera`` section (every key checked)."""
    aperture = dict(lo=0.0, hi=math.pi, lo_open=True, hi_open=True)
    h_fov = sec.number("h_fov", **aperture)
    v_fov = sec.number("v_fov", **aperture)
    width = sec.integer("width", lo=1, hi=1 << 15)
    height = sec.integer("height", lo=1, hi=1 << 15)
    for key, fov, size in (("h_fov", h_fov, width), ("v_fov", v_fov, height)):
        if not math.isfinite((size / 2) / math.tan(fov / 2)):   # a tiny aperture: fx = inf
            raise sec.fail(key, f"expected a number in (0, 3.14159) whose focal length "
                                f"(size/2)/tan(fov/2) is finite, got {fov:g}")
    mount_height = sec.number("mount_height", lo=0.0, lo_open=True)
    tilt = sec.vector("tilt_limits", 2, [-math.pi / 2, math.pi / 2], lo=-math.pi / 2 - 1e-9,
                      hi=math.pi / 2 + 1e-9)
    if tilt[0] > tilt[1]:
        raise sec.fail("tilt_limits", f"expected [min, max] with min <= max, got {tilt.tolist()}")
    planning = None
    if sec.has("planning_fov"):
        planning = tuple(sec.vector("planning_fov", 2, **aperture).tolist())
    else:
        sec.raw("planning_fov", None)
    sec.done()
    tilt = np.clip(tilt, -math.pi / 2, math.pi / 2)
    return CameraConfig(h_fov=h_fov, v_fov=v_fov, width=width, height=height, mount_height=mount_height,
                      tilt_limits=(float(tilt[0]), float(tilt[1])), planning_fov=planning)


def _parse_marker(sec: Section) -> Marker:
    center = sec.vector("center", 3)
    normal = sec.vector("normal", 3)
    norm = float(np.linalg.norm(normal))
    if norm < 1e-9:
        raise sec.fail("normal", f"expected a non-zero vector, got {normal.tolist()}")
    if abs(norm - 1.0) > 1e-12:  # leave unit normals bit-exact, so to_dict() round-trips
        normal = normal / norm
    size = sec.number("size", lo=0.0, lo_open=True)
    points_raw = sec.raw("points", 5)
    if isinstance(points_raw, bool) or not isinstance(points_raw, (int, list, tuple)):
        raise sec.fail("points", f"expected one of {POINT_LAYOUTS} or a list of [x, y, z], got {points_raw!r}")
    if isinstance(points_raw, int):
        if points_raw not in POINT_LAYOUTS:
            raise sec.fail("points", f"expected one of {POINT_LAYOUTS} or a list of [x, y, z], got {points_raw}")
        points: int | np.ndarray = points_raw
    else:
        if not points_raw:
            raise sec.fail("points", "expected at least one [x, y, z] point")
        points = np.stack([check_vector(p, 3, sec.source, f"{sec.key_path('points')}[{i}]")
                           for i, p in enumerate(points_raw)])
    tag_id = None if sec.raw("tag_id", None) is None else sec.integer("tag_id", lo=0, hi=TAG_FAMILY_SIZE - 1)
    sec.done()
    marker = Marker(center=center, normal=normal, size=size, points=points,
                    tag_id=None if tag_id is None else int(tag_id))
    low = marker.feature_points()[:, 2].min()
    if low < 0.0:
        raise sec.fail("center", f"the marker reaches below the ground (lowest feature point z = {low:.3f} m); "
                                 "all feature points must have z >= 0")
    return marker


def _check_duplicate_markers(markers: tuple[Marker, ...], root: Section) -> None:
    for j in range(len(markers)):
        for i in range(j):
            a, b = markers[i], markers[j]
            if np.allclose(a.center, b.center, atol=1e-6) and np.allclose(a.normal, b.normal, atol=1e-6):
                raise root.fail(f"markers[{j}]", f"duplicates markers[{i}] (same centre and normal); "
                                                 "remove one or move it")


def _check_markers_face_workspace(markers: tuple[Marker, ...], workspace: np.ndarray, h_c: float,
                                  root: Section) -> None:
    """Warn about a marker whose front side no optical centre of the workspace can see.

    "A marker behind every reachable position": markers are one-sided (printed squares),
    a camera sees the front only from the side the normal points to. The optical centres
    fill the workspace rectangle at z = ``h_c``; that rectangle is convex, so if none of
    its four corners lies strictly in front of the marker plane (n . (p - c) > 0), no
    reachable position does: the marker is seen from the back or edge-on at best.

    Decision: a :class:`ScenarioWarning` naming the marker, not an error. The geometry
    stays well defined (the analytic region lies on the normal's side and is empty in the
    workspace; the exact region treats points as transparent), the tests of far-away
    markers rely on such layouts, and a flipped normal is the usual cause, which the
    message says. Run with ``-W error::fovgym.geometry.scenario.ScenarioWarning`` to make it fatal.
    """
    corners = np.array([[workspace[i], workspace[j], h_c] for i in (0, 2) for j in (1, 3)])
    for i, m in enumerate(markers):
        ahead = float(np.max((corners - m.center) @ m.normal))
        if ahead <= 1e-9:
            warnings.warn(ScenarioWarning(
                root.source, root.key_path(f"markers[{i}].normal"),
                f"the marker faces away from the whole workspace {workspace.tolist()}: with normal "
                f"{np.round(m.normal, 6).tolist()} its front side cannot be seen from any optical centre "
                f"at z = mount_height = {h_c:g} m; expected a normal pointing towards some part of the "
                "workspace (flip it or move the marker)"), stacklevel=4)


def _parse_obstacle(sec: Section) -> Obstacle:
    center = sec.vector("center", 2)
    size = sec.vector("size", 2, lo=0.0, lo_open=True)
    yaw = sec.number("yaw", 0.0)
    height = sec.number("height", 0.5, lo=0.0, lo_open=True)
    sec.done()
    return Obstacle(center=center, size=size, yaw=yaw, height=height)


def _parse_detection(sec: Section) -> DetectionConfig:
    default = DetectionConfig()
    max_view_angle = sec.number("max_view_angle", default.max_view_angle, lo=0.0, lo_open=True)
    if max_view_angle > math.pi / 2 + 1e-4:       # 1.5708, pi/2 as written, is accepted and clipped
        raise sec.fail("max_view_angle", f"expected a number in (0, pi/2 = 1.5708] rad (a plate is seen "
                                         f"from its front only), got {max_view_angle:g}")
    max_view_angle = min(max_view_angle, math.pi / 2)
    min_marker_px = sec.number("min_marker_px", default.min_marker_px, lo=0.0)
    sec.done()
    return DetectionConfig(max_view_angle=max_view_angle, min_marker_px=min_marker_px)

__getattr__ = renamed(__name__, {'CameraSpec': 'CameraConfig', 'DetectionSpec': 'DetectionConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
