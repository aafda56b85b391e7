"""Random scenarios for ``FovNavRandom-v*``: a layout (:mod:`fovgym.layouts.draw`), its region,
then a start and goal outside RNA that the RNA planner can join.

World frame as everywhere in fovgym: z up, ground z = 0, yaw from +x towards +y; metres and
radians. See :func:`random_scenario` for the order of the draws and the pool.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, replace
from functools import partial
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
import shapely

from fovgym.control.paths import FreeSpace, NoPathError
from fovgym.geometry.rna import RNARegion, exact_rna
from fovgym.geometry.scenario import Obstacle, Scenario, camera_to_dict, load_scenario, plate_footprint
from fovgym.layouts.config import LayoutConfig
from fovgym.layouts.draw import Layout, draw_layout

if TYPE_CHECKING:
    from collections.abc import Sequence

RegionFn = Callable[[Scenario], RNARegion]

_POOL_SALT = 0x5EED_F0F
_PAIR_GROUPS = (1, 7)     # batches of candidate points per layout: the first alone, then the other 7 at once
_PAIR_BATCH = 256         # candidate points per batch (half as many start-goal pairs)
_POOL_CACHE_SIZE = 1024   # (settings, index, region_fn) entries kept in memory


def _scenario_dict(settings: LayoutConfig, layout: Layout, start: Any, goal: Any, name: str) -> dict[str, Any]:
    camera = layout.camera if layout.camera is not None else camera_to_dict(settings.camera)
    return {"name": name, "description": "random layout (fovgym.layouts)",
            "camera": dict(camera), "markers": list(layout.markers),
            "obstacles": list(layout.obstacles),
            "start": [float(v) for v in start], "goal": [float(v) for v in goal],
            "goal_tolerance": settings.goal_tolerance, "workspace": list(settings.workspace),
            **({"detection": {"max_view_angle": settings.detection.max_view_angle,
                              "min_marker_px": settings.detection.min_marker_px}} if settings.detection else {})}


def layout_scenario(settings: LayoutConfig, layout: Layout, name: str = "random") -> Scenario:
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


@dataclass(frozen=True)
class BoxFootprints:
    """Box footprints as arrays, for many distance queries against the same boxes: (B, 2)
    centres, world m; (B, 2) half sizes, m; (B, 2) cos and sin of each yaw."""

    centres: np.ndarray
    halves: np.ndarray
    axes: np.ndarray

    @classmethod
    def of(cls, boxes: "Sequence[Obstacle]") -> "BoxFootprints":
        return cls(centres=np.array([b.center for b in boxes], dtype=np.float64).reshape(-1, 2),
                   halves=np.array([np.asarray(b.size) / 2 for b in boxes], dtype=np.float64).reshape(-1, 2),
                   axes=np.array([[math.cos(b.yaw), math.sin(b.yaw)] for b in boxes]).reshape(-1, 2))

    def __len__(self) -> int:
        return len(self.centres)

    def _gaps(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K, B) signed gaps, m, of each point beyond each box's half sizes along its axes."""
        dx = points[:, None, 0] - self.centres[None, :, 0]
        dy = points[:, None, 1] - self.centres[None, :, 1]
        c, s = self.axes[None, :, 0], self.axes[None, :, 1]
        return (np.abs(c * dx + s * dy) - self.halves[None, :, 0],
                np.abs(-s * dx + c * dy) - self.halves[None, :, 1])

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(K, 2) world points, m -> (K,) distance to the nearest footprint, m (0 inside; +inf
        with no boxes). All boxes at once; each box's numbers as for it alone."""
        if len(self) == 0:
            return np.full(len(points), np.inf)
        gap_x, gap_y = self._gaps(points)
        return np.hypot(np.maximum(gap_x, 0.0), np.maximum(gap_y, 0.0)).min(axis=1)

    def clear_of(self, points: np.ndarray, clearance: float) -> np.ndarray:
        """(K, 2) world points, m -> (K,) bool: ``distance(points) >= clearance``, the same
        answer; the distance is computed only for the (point, box) pairs whose gaps along
        both box axes are below ``clearance`` (the others are clear of that box)."""
        out = np.ones(len(points), dtype=bool)
        if len(self) == 0:
            return out
        gap_x, gap_y = self._gaps(points)
        rows, cols = np.nonzero((gap_x < clearance) & (gap_y < clearance))
        near = np.hypot(np.maximum(gap_x[rows, cols], 0.0), np.maximum(gap_y[rows, cols], 0.0)) < clearance
        out[rows[near]] = False
        return out


def distance_to_boxes(points: np.ndarray, boxes: "Sequence[Obstacle]") -> np.ndarray:
    """(K, 2) world points, m -> (K,) distance to the nearest box footprint, m (0 inside;
    +inf with no boxes); see :class:`BoxFootprints`."""
    return BoxFootprints.of(boxes).distance(points)


def draw_start_goal(rng: np.random.Generator, settings: LayoutConfig, region: RNARegion, cross: bool,
                    failures: _Failures | None = None,
                    keep_out: "Sequence[Obstacle] | BoxFootprints" = ()) -> tuple[np.ndarray, np.ndarray] | None:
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
    if not isinstance(keep_out, BoxFootprints):
        keep_out = BoxFootprints.of(keep_out)
    stage = 0      # how far the best batch got: 0 no free point, 1 none far apart, 2 wrong kind
    for group in _PAIR_GROUPS:
        # the group's batches drawn at once (the same numbers as batch by batch) and tested
        # together; the batches are then read in order, as if drawn one at a time
        before = rng.bit_generator.state
        pts = rng.uniform(lo, hi, size=(group * _PAIR_BATCH, 2))
        batch = np.repeat(np.arange(group), _PAIR_BATCH)
        if len(keep_out):                       # the cheap test first: the same points, in order
            kept = keep_out.clear_of(pts, settings.plate_clearance)
            pts, batch = pts[kept], batch[kept]
        kept = region.clear_of(pts, settings.clearance)
        pts, batch = pts[kept], batch[kept]
        rounds = []                             # per batch: (starts, goals, indices of the far pairs)
        for b in range(group):
            free = pts[batch == b]
            k = len(free) // 2
            starts, goals = free[:k], free[k:2 * k]
            far = np.flatnonzero(np.linalg.norm(goals - starts, axis=1) >= settings.min_start_goal_distance)
            rounds.append((starts, goals, far))
        tested = np.concatenate([r[2] for r in rounds]).size
        kinds = crosses(region, np.concatenate([r[0][r[2]] for r in rounds]).reshape(tested, 2),
                        np.concatenate([r[1][r[2]] for r in rounds]).reshape(tested, 2)) == cross
        offset = 0
        for b, (starts, _, far) in enumerate(rounds):
            right = far[kinds[offset:offset + far.size]]
            offset += far.size
            if len(starts) == 0:
                continue
            if far.size == 0:
                stage = max(stage, 1)
                continue
            stage = 2
            if right.size == 0:
                continue
            i = int(right[0])
            if b + 1 < group:                   # rewind the generator to the end of batch b
                rng.bit_generator.state = before
                rng.uniform(lo, hi, size=((b + 1) * _PAIR_BATCH, 2))
            yaw = rng.uniform(-math.pi, math.pi)
            return np.array([starts[i, 0], starts[i, 1], yaw]), rounds[b][1][i]
    if failures is not None:
        reason = ("no_free_space", "too_close", "no_crossing" if cross else "no_straight")[stage]
        setattr(failures, reason, getattr(failures, reason) + 1)
    return None


_POOL_CACHE: OrderedDict[tuple, tuple[list[dict[str, Any]], RNARegion]] = OrderedDict()


def pool_layout(settings: LayoutConfig, index: int) -> Layout:
    """Layout ``index`` of the pool (drawn from seed (pool_seed, index))."""
    seq = np.random.SeedSequence([_POOL_SALT, settings.pool_seed, index])
    return draw_layout(np.random.default_rng(seq), settings)


def _layout(rng: np.random.Generator, settings: LayoutConfig,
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
    its marker plates (their footprints count as boxes here). The graph of a layout is built
    once and kept with its region (:meth:`RNARegion.memo`)."""
    key = ("free space", scenario.content_hash(("camera", "markers", "workspace", "obstacles")))

    def build() -> FreeSpace | NoPathError:
        plates = tuple(plate_footprint(m) for m in scenario.markers)
        try:
            return FreeSpace.build(replace(scenario, obstacles=tuple(scenario.obstacles) + plates), region)
        except NoPathError as exc:
            return exc

    space = region.memo(key, build)             # one graph per layout; each start and goal is a query
    if isinstance(space, NoPathError):
        return False
    try:
        space.plan(scenario.start[:2], scenario.goal)
    except NoPathError:
        return False
    return True


def _placed(settings: LayoutConfig, layout: Layout, name: str) -> tuple[Scenario, BoxFootprints]:
    """The layout's scenario (checked once) and what start and goal keep ``plate_clearance``
    from: its plates' footprints and its boxes (nothing with a clearance of 0)."""
    placed = layout_scenario(settings, layout, name)
    if settings.plate_clearance <= 0:
        return placed, BoxFootprints.of(())
    return placed, BoxFootprints.of(tuple(plate_footprint(m) for m in placed.markers) + tuple(placed.obstacles))


def random_scenario(rng: np.random.Generator, settings: LayoutConfig | None = None,
                    region_fn: RegionFn | None = None) -> tuple[Scenario, RNARegion]:
    """A random layout, validated by :func:`fovgym.load_scenario`, and its RNA region.

    Args:
        rng: the only source of randomness (same generator state -> same scenario).
        settings: the generator settings (defaults: :class:`LayoutConfig()`).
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
    settings = settings or LayoutConfig()
    cross = bool(rng.random() < settings.cross_share)
    failures = _Failures()
    for _ in range(settings.max_layout_tries):
        layout, region, name = _layout(rng, settings, region_fn)
        # the layout checked once (load_scenario), kept with its region; a start and goal
        # drawn inside the workspace and clear of every box give a valid scenario as it is
        placed, keep_out = region.memo(("placed", settings, name), partial(_placed, settings, layout, name))
        pair = draw_start_goal(rng, settings, region, cross, failures, keep_out)
        if pair is not None:
            start, goal = pair
            # start and goal were drawn outside RNA by a clearance: no need to check them again
            scenario = replace(placed, start=tuple(float(v) for v in start), goal=(float(goal[0]), float(goal[1])))
            if (layout.obstacles or settings.check_path) and not path_exists(scenario, region):
                failures.no_path += 1
                continue
            return scenario, region
    raise RuntimeError(_impossible_message(settings, cross, failures))


def _impossible_message(settings: LayoutConfig, cross: bool, f: _Failures) -> str:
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


