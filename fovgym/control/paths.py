"""Shortest paths around RNA and obstacles: a visibility graph over shapely polygons.

World frame, metres. The free space is the workspace shrunk by the robot radius, minus
RNA inflated by the safety margin and minus every obstacle footprint inflated by the
robot radius. A shortest path in a polygonal domain bends only at reflex vertices of the
free space (convex corners of the forbidden set), so the graph's nodes are those
vertices plus the start and the goal; an edge joins two nodes whose segment the free
space covers (one vectorised shapely 2 call on a prepared geometry) and the search is
``scipy.sparse.csgraph.dijkstra``.

Inflation is conservative. Round buffers are polygons whose vertices sit on the buffer
circle, so their edges cut inside it; the buffer distance is therefore raised by the
factor ``1 / cos(pi / (4 quad_segs))`` (the chords then lie outside the requested
distance), and by the simplification tolerance before Douglas-Peucker simplification
(the simplified boundary stays within that tolerance of the buffered one). The result
contains RNA inflated by ``safety_margin`` and obstacles inflated by ``robot_radius``,
and overshoots them by at most ``simplify_tolerance`` plus 3.5 % (quad_segs=3).
The tolerance doubles until the inflated RNA has at most ``max_vertices`` vertices, which
bounds the graph (shipped scenarios: 26-41 vertices, planning in about 2 ms).

Endpoints outside the free space (policy, see :class:`PathConfig`):

* inside the inflation zone (or within the robot radius of the workspace edge) but
  outside the true RNA and obstacles: the path first leaves the zone by the shortest way
  out, a straight *connector* to the nearest point of the free space (for the goal: the
  last segment comes in from there). A connector may not cross a true obstacle, nor the
  true RNA; if every way out does, the endpoint is enclosed and :class:`NoPathError` is
  raised.
* inside the true RNA: RNA is a soft constraint (points leave the image, nothing
  collides), so with ``allow_endpoints_in_rna`` (the default) the connector is used as
  well; it is the shortest way out of (or into) RNA. Otherwise NoPathError.
* inside a true obstacle footprint: NoPathError.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry.base import BaseGeometry

from fovgym.core.deprecation import renamed
from fovgym.geometry.rna.region import RNARegion
from fovgym.geometry.scenario import Scenario, check_scenario

_COVER_TOLERANCE = 1e-6
"""Free space is grown by this much (m) for the visibility test, so that segments along
its boundary and from points on it are accepted despite round-off."""
_CONNECTOR_TOLERANCE = 1e-6
"""A connector may touch a true RNA/obstacle boundary by this much (m)."""


class NoPathError(RuntimeError):
    """No collision-free path exists; the message says why (start enclosed, goal
    enclosed, endpoint inside an obstacle or RNA, or start and goal disconnected)."""


@dataclass(frozen=True)
class PathConfig:
    """Technical knobs of :func:`plan` (the physical ones are its arguments).

    Attributes:
        simplify_tolerance: Douglas-Peucker tolerance of the inflated RNA, m. Doubled
            until the inflated RNA has at most ``max_vertices`` vertices.
        max_vertices: vertex budget of the inflated RNA (all its rings together).
        quad_segs: segments per quarter circle of the round buffers.
        allow_endpoints_in_rna: a start or goal inside the true RNA is joined to the free
            space by its shortest way out (True) or rejected with NoPathError (False).
    """

    simplify_tolerance: float = 0.01
    max_vertices: int = 96
    quad_segs: int = 3
    allow_endpoints_in_rna: bool = True

    def __post_init__(self) -> None:
        _check_length("PathConfig.simplify_tolerance", self.simplify_tolerance, positive=True)
        for name, low in (("max_vertices", 8), ("quad_segs", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"PathConfig.{name}: expected an integer >= {low}, got {value!r}")
        if not isinstance(self.allow_endpoints_in_rna, (bool, np.bool_)):
            raise ValueError(f"PathConfig.allow_endpoints_in_rna: expected True or False, "
                             f"got {self.allow_endpoints_in_rna!r}")


def _check_length(name: str, value: object, positive: bool = False) -> float:
    """A finite length in m (>= 0, or > 0 with ``positive``), else a ValueError naming it."""
    ok = (isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
          and math.isfinite(value) and (value > 0 if positive else value >= 0))
    if not ok:
        raise ValueError(f"{name}: expected a finite number {'> 0' if positive else '>= 0'} m, got {value!r}")
    return float(value)


@dataclass
class PathPlan:
    """A planned path and how it was obtained.

    Attributes:
        points: (K, 2) waypoints, world frame, m; ``points[0]`` is the start and
            ``points[-1]`` the goal.
        length: path length, m.
        start_connector: length of the first segment that leaves the inflation zone
            (0 when the start lies in the free space), m.
        goal_connector: likewise for the last segment into the goal, m.
        notes: human-readable remarks (connectors used, endpoints in RNA).
        timings: seconds spent building the free space, the graph and the search.
    """

    points: np.ndarray
    length: float
    start_connector: float = 0.0
    goal_connector: float = 0.0
    notes: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)


def path_length(path: np.ndarray) -> float:
    """Length of a polyline (K, 2), m (0 for fewer than two points)."""
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(path) < 2:
        return 0.0
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


# ----------------------------------------------------------------------------- free space
@dataclass
class FreeSpace:
    """The free space of one layout and its visibility-graph nodes (world frame, m).

    Build it once per layout with :meth:`build` and call :meth:`plan` for any start and
    goal; ``region.rna`` and the obstacles are not re-buffered.
    """

    free: BaseGeometry                 # Polygon or MultiPolygon (may be empty)
    parts: np.ndarray                  # (P,) Polygons of ``free``
    test: BaseGeometry                 # ``free`` grown by _COVER_TOLERANCE, prepared
    nodes: np.ndarray                  # (n, 2) reflex vertices of ``free``
    rna: BaseGeometry                  # true RNA (clipped to the workspace), prepared
    obstacles: BaseGeometry            # union of the true obstacle footprints, prepared
    workspace_boundary: BaseGeometry   # boundary of the shrunk workspace
    inflated_rna_vertices: int
    simplify_tolerance: float          # the one finally used, m
    build_time: float                  # s
    allow_endpoints_in_rna: bool = True

    @classmethod
    def build(cls, scenario: Scenario, region: RNARegion, safety_margin: float = 0.15,
              robot_radius: float = 0.3, settings: PathConfig = PathConfig()) -> "FreeSpace":
        """Inflate RNA and obstacles, shrink the workspace and collect the graph nodes."""
        check_scenario(scenario)
        if not isinstance(region, RNARegion):
            raise ValueError(f"region: expected a fovgym.geometry.rna.RNARegion (from analytic_rna or exact_rna), "
                             f"got {type(region).__name__}")
        if not isinstance(settings, PathConfig):
            raise ValueError(f"settings: expected a PathConfig, got {type(settings).__name__}")
        safety_margin = _check_length("safety_margin", safety_margin)
        robot_radius = _check_length("robot_radius", robot_radius)
        t0 = time.perf_counter()
        xmin, ymin, xmax, ymax = scenario.workspace
        workspace = shapely.box(xmin, ymin, xmax, ymax)
        inner = shapely.box(xmin + robot_radius, ymin + robot_radius, xmax - robot_radius, ymax - robot_radius)
        if xmax - xmin <= 2 * robot_radius or ymax - ymin <= 2 * robot_radius:
            raise NoPathError(f"the workspace {scenario.workspace} is narrower than the robot "
                              f"(robot_radius {robot_radius} m)")
        chord = 1.0 / math.cos(math.pi / (4 * settings.quad_segs))

        rna = region.rna if region.rna is not None else shapely.Polygon()
        rna = shapely.make_valid(rna).intersection(workspace.buffer(safety_margin + 1.0))
        tol = settings.simplify_tolerance
        inflated_rna = shapely.Polygon()
        n_rna = 0
        if not rna.is_empty:
            clip = inner.buffer(0.5, join_style="mitre")  # nothing beyond this matters
            for _ in range(12):
                grown = shapely.buffer(rna, (safety_margin + tol) * chord, quad_segs=settings.quad_segs)
                inflated_rna = shapely.simplify(grown, tol, preserve_topology=True).intersection(clip)
                n_rna = int(shapely.get_num_coordinates(inflated_rna))
                if n_rna <= settings.max_vertices:
                    break
                tol *= 2.0

        footprints = [shapely.Polygon(o.footprint()) for o in scenario.obstacles]
        obstacles = shapely.union_all(footprints) if footprints else shapely.Polygon()
        inflated_obs = (shapely.buffer(obstacles, robot_radius * chord, quad_segs=settings.quad_segs)
                        if footprints and robot_radius > 0 else obstacles)

        forbidden = shapely.union_all([inflated_rna, inflated_obs])
        free = inner.difference(forbidden) if not forbidden.is_empty else inner
        free = shapely.make_valid(free)
        parts = np.array(_polygons(free), dtype=object)
        free = shapely.MultiPolygon(list(parts)) if len(parts) != 1 else parts[0]
        test = shapely.buffer(free, _COVER_TOLERANCE, join_style="mitre") if len(parts) else free
        shapely.prepare(test)
        nodes = _reflex_vertices(parts)
        rna_true = shapely.make_valid(region.rna).intersection(workspace) if region.rna is not None \
            else shapely.Polygon()
        shapely.prepare(rna_true)
        shapely.prepare(obstacles)
        return cls(free=free, parts=parts, test=test, nodes=nodes, rna=rna_true, obstacles=obstacles,
                   workspace_boundary=inner.boundary, inflated_rna_vertices=n_rna,
                   simplify_tolerance=tol, build_time=time.perf_counter() - t0,
                   allow_endpoints_in_rna=settings.allow_endpoints_in_rna)

    # ------------------------------------------------------------------------ planning
    def plan(self, start: "tuple[float, float] | np.ndarray", goal: "tuple[float, float] | np.ndarray") -> PathPlan:
        """Shortest path from ``start`` (x, y) to ``goal`` (x, y), m.

        Raises:
            NoPathError: when start or goal is enclosed, inside an obstacle (or RNA with
                ``allow_endpoints_in_rna=False``), or the two are disconnected.
        """
        t0 = time.perf_counter()
        start = _endpoint("start", start)
        goal = _endpoint("goal", goal)
        if len(self.parts) == 0:
            raise NoPathError("no free space at all: inflated RNA and obstacles cover the whole "
                              "(shrunk) workspace; lower safety_margin or robot_radius")
        notes: list[str] = []
        s_opts = self._entries(start, "start", notes)
        g_opts = self._entries(goal, "goal", notes)
        best = None
        for ks, es, ls in s_opts:
            for kg, eg, lg in g_opts:
                if ks == kg and (best is None or ls + lg < best[0]):
                    best = (ls + lg, ks, es, ls, eg, lg)
        if best is None:
            raise NoPathError(self._disconnected_reason(start, goal, s_opts, g_opts))
        _, part, entry_s, conn_s, entry_g, conn_g = best
        t1 = time.perf_counter()
        inner_path = self._search(entry_s, entry_g)
        t2 = time.perf_counter()
        pts = [start] + list(inner_path) + [goal]
        path = _dedupe(np.array(pts))
        if conn_s > 0:
            notes.append(f"start outside the free space: first segment leaves it by the shortest way out "
                         f"({conn_s:.3f} m)")
        if conn_g > 0:
            notes.append(f"goal outside the free space: last segment enters from its nearest free point "
                         f"({conn_g:.3f} m)")
        return PathPlan(points=path, length=path_length(path), start_connector=conn_s, goal_connector=conn_g,
                        notes=notes, timings={"free_space": self.build_time, "entries": t1 - t0,
                                              "graph_search": t2 - t1})

    def _entries(self, p: np.ndarray, name: str, notes: list[str]) -> list[tuple[int, np.ndarray, float]]:
        """Ways from endpoint ``p`` into the free space: (part index, entry point, connector length)."""
        pt = shapely.Point(p)
        if not self.obstacles.is_empty and shapely.contains_xy(self.obstacles, p[0], p[1]):
            raise NoPathError(f"the {name} {p.tolist()} lies inside an obstacle footprint; move it")
        in_parts = shapely.covers(self.parts, pt)
        if in_parts.any():
            return [(int(np.argmax(in_parts)), p, 0.0)]
        in_rna = bool(not self.rna.is_empty and shapely.intersects(self.rna, pt)
                      and shapely.distance(self.rna.boundary, pt) > _CONNECTOR_TOLERANCE)
        if in_rna:
            if not self.allow_endpoints_in_rna:
                raise NoPathError(f"the {name} {p.tolist()} lies inside RNA (no pan/tilt keeps every "
                                  "feature point in view there); move it or allow endpoints in RNA")
            notes.append(f"the {name} lies inside RNA; its connector crosses RNA by the shortest way")
        lines = shapely.shortest_line(self.parts, pt)      # from each part towards p
        entries = shapely.get_coordinates(shapely.get_point(lines, 0)).reshape(-1, 2)
        options = []
        for k, e in enumerate(entries):
            seg = shapely.LineString([p, e])
            if not self._connector_ok(seg, crossing_rna_ok=in_rna):
                continue
            options.append((k, e, float(np.hypot(*(e - p)))))
        if not options:
            raise NoPathError(f"{name} enclosed: the {name} {p.tolist()} lies in the inflation zone "
                              "and every shortest way out crosses "
                              + ("an obstacle" if in_rna else "RNA or an obstacle")
                              + "; move it or lower safety_margin / robot_radius")
        return sorted(options, key=lambda o: o[2])

    def _connector_ok(self, seg: BaseGeometry, crossing_rna_ok: bool) -> bool:
        if not self.obstacles.is_empty and shapely.intersection(self.obstacles, seg).length > _CONNECTOR_TOLERANCE:
            return False
        if not crossing_rna_ok and not self.rna.is_empty \
                and shapely.intersection(self.rna, seg).length > _CONNECTOR_TOLERANCE:
            return False
        return True

    def _enclosed(self, k: int) -> bool:
        """Whether free part ``k`` is closed in by RNA/obstacles (touches no workspace edge)."""
        return not bool(shapely.distance(self.parts[k].exterior, self.workspace_boundary) < 1e-6)

    def _disconnected_reason(self, start: np.ndarray, goal: np.ndarray,
                             s_opts: list, g_opts: list) -> str:
        s_parts = {k for k, _, _ in s_opts}
        g_parts = {k for k, _, _ in g_opts}
        if all(self._enclosed(k) for k in g_parts):
            return (f"goal enclosed: the goal {goal.tolist()} lies in a pocket of free space closed in "
                    f"by (inflated) RNA or obstacles, unreachable from the start {start.tolist()}")
        if all(self._enclosed(k) for k in s_parts):
            return (f"start enclosed: the start {start.tolist()} lies in a pocket of free space closed "
                    f"in by (inflated) RNA or obstacles, the goal {goal.tolist()} is outside it")
        return (f"disconnected: (inflated) RNA and obstacles split the workspace between the start "
                f"{start.tolist()} and the goal {goal.tolist()}; lower safety_margin or robot_radius")

    def _search(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Shortest polyline from ``a`` to ``b`` (both in one free part) through the nodes."""
        pts = np.vstack([a[None], b[None], self.nodes])
        n = len(pts)
        i, j = np.triu_indices(n, k=1)
        lengths = np.hypot(pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1])
        keep = lengths > 1e-12
        i, j, lengths = i[keep], j[keep], lengths[keep]
        segs = shapely.linestrings(np.stack([pts[i], pts[j]], axis=1))
        visible = shapely.covers(self.test, segs)
        i, j, w = i[visible], j[visible], lengths[visible]
        graph = csr_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                           shape=(n, n))
        dist, pred = dijkstra(graph, directed=True, indices=0, return_predecessors=True)
        if not np.isfinite(dist[1]):
            # Cannot happen for points of one polygon part unless round-off broke a
            # boundary contact; report instead of looping.
            raise NoPathError("disconnected: no visibility-graph path between the start and the goal "
                              "although they share a free region (numerical trouble near a boundary)")
        order = [1]
        while order[-1] != 0:
            order.append(int(pred[order[-1]]))
        return pts[order[::-1]]


def plan(scenario: Scenario, region: RNARegion, safety_margin: float = 0.15, robot_radius: float = 0.3,
         settings: PathConfig = PathConfig(), start: "tuple[float, float] | None" = None,
         goal: "tuple[float, float] | None" = None) -> PathPlan:
    """Shortest path around RNA (inflated by ``safety_margin``, m) and obstacles (inflated by
    ``robot_radius``, m) inside the workspace shrunk by ``robot_radius``, with details.

    ``start`` / ``goal`` default to the scenario's. See the module docstring for the
    endpoint policy. Raises :class:`NoPathError` when no path exists.
    """
    space = FreeSpace.build(scenario, region, safety_margin, robot_radius, settings)
    return space.plan(scenario.start[:2] if start is None else start, scenario.goal if goal is None else goal)


def plan_path(scenario: Scenario, region: RNARegion, safety_margin: float = 0.15,
              robot_radius: float = 0.3, settings: PathConfig = PathConfig()) -> np.ndarray:
    """(K, 2) waypoints (world, m) of the shortest path from ``scenario.start`` to
    ``scenario.goal``; see :func:`plan`. Raises :class:`NoPathError`."""
    return plan(scenario, region, safety_margin, robot_radius, settings).points


# -------------------------------------------------------------------------------- helpers
def _endpoint(name: str, value: object) -> np.ndarray:
    """(2,) finite x, y from (x, y) or (x, y, yaw), m; a ValueError naming ``name`` otherwise."""
    try:
        xy = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        xy = np.zeros(0)
    if xy.ndim != 1 or xy.shape[0] not in (2, 3) or not np.all(np.isfinite(xy[:2])):
        raise ValueError(f"{name}: expected finite (x, y) or (x, y, yaw) in m, got {value!r}")
    return xy[:2]


def _polygons(geom: BaseGeometry) -> list:
    """The non-empty Polygons of any geometry (lines and points dropped)."""
    if geom is None or geom.is_empty:
        return []
    if geom.geom_type == "Polygon":
        return [geom]
    if hasattr(geom, "geoms"):
        out = []
        for g in geom.geoms:
            out.extend(_polygons(g))
        return out
    return []


def _reflex_vertices(parts: np.ndarray) -> np.ndarray:
    """(n, 2) vertices where the free space's interior angle exceeds pi (the only places a
    shortest path can bend)."""
    out = []
    for poly in parts:
        for k, ring in enumerate([poly.exterior, *poly.interiors]):
            xy = np.asarray(ring.coords)[:-1]
            if len(xy) < 3:
                continue
            ccw = shapely.is_ccw(ring)
            # free space on the left of the traversal when the exterior is CCW / a hole CW
            side = 1.0 if (ccw == (k == 0)) else -1.0
            prev = xy - np.roll(xy, 1, axis=0)
            nxt = np.roll(xy, -1, axis=0) - xy
            cross = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
            scale = np.hypot(*prev.T) * np.hypot(*nxt.T) + 1e-300
            out.append(xy[side * cross / scale < -1e-9])
    return np.vstack(out) if out else np.zeros((0, 2))


def _dedupe(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.hypot(*np.diff(path, axis=0).T) > tol
    return path[keep]

__getattr__ = renamed(__name__, {'PathSettings': 'PathConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
