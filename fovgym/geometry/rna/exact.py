"""The exact regions RNA, RNH, RNV from best_view over the workspace grid.

RNA is where no pan/tilt keeps every feature point in the image (best margin < 0);
RNH where the horizontal constraint alone fails (the vertical aperture opened to
almost pi), RNV likewise for the vertical constraint. Optical centres lie at
z = camera.mount_height; the planning apertures are used when the scenario has them.

The margin field is computed coarse-to-fine: exactly on a grid ``COARSE`` times
coarser, then on the fine grid inside every coarse cell near a sign change, a small
margin, or a steep one (corners differing by more than their smallest ``|margin|``),
dilated by one coarse cell; elsewhere the fine field is interpolated. This choice of
cells is a heuristic, not a proof: a region that fits between the nodes of a cell whose
corners all show large, similar margins would be missed (none is in the shipped
scenarios: there the field agrees in sign with a full fine best-view grid at every node).

Inside the refined cells the sign of most nodes is proven without best_view: the best
views of the cell's coarse corners, projected from the node, bound its margin from below
(>= 0: feasible), and two relaxations bound it from above (:func:`_certainly_infeasible`:
no pan is left for the horizontal aperture, or the points' elevations spread wider than
the vertical one). Only the values of nodes next to a sign change place the zero
contour, so best_view runs only on refined nodes whose sign is unproven or that have a
neighbour not proven of the same sign (paper_sim at 5 cm: 3.6k of the 17.4k refined
nodes of the three fields). RNH and RNV, whose margins are never below RNA's, start from RNA's coarse views
(best_view only at coarse nodes where those views fail) and refine the cells around
RNA's negative nodes, where they alone can lie. The stored field is exact where
``MarginField.exact``; elsewhere it holds interpolated values or those bounds. The
boundary is the zero contour of the fine field (marching squares with linear
interpolation along the grid edges), so it follows the true boundary to well within one
cell instead of a staircase.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import shapely
from scipy import ndimage
from scipy.interpolate import RegularGridInterpolator

from fovgym.core import cache
from fovgym.geometry.detection import VisibilityModel, parse_model
from fovgym.geometry.rna.contours import filled_polygons
from fovgym.geometry.rna.hidden import with_camera_model
from fovgym.geometry.rna.region import RNARegion
from fovgym.geometry.scenario import CameraConfig, Scenario, check_scenario
from fovgym.geometry.visibility import BEST_VIEW_VERSION, best_view, hull_vertices

COARSE = 4
"""Fine cells per coarse cell along each axis."""

MAX_GRID_NODES = 4_000_000
"""Largest fine grid (nodes) exact_rna accepts: 2000 x 2000 (best_view works on (nodes, points) arrays)."""

_OPEN_APERTURE = np.pi - 1e-6
_CACHE_VERSION = "exact-v3"  # v3: certified signs (the stored field holds bounds off the contour)


@dataclass
class MarginField:
    """Best-view margin (px) on the grid nodes ``xs`` x ``ys`` (m, world frame); ``value``
    has shape (len(ys), len(xs)). ``exact`` marks the nodes computed with best_view."""

    xs: np.ndarray
    ys: np.ndarray
    value: np.ndarray
    exact: np.ndarray
    coarse_pan: np.ndarray | None = None
    """Pan (rad) of the best view found at each coarse node (rows ys[::COARSE], ...)."""
    coarse_tilt: np.ndarray | None = None
    refined: np.ndarray | None = None
    """The fine nodes inside refined cells (exact or sign-proven)."""


def constraint_cameras(camera: CameraConfig) -> dict[str, CameraConfig]:
    """The camera for each region: both constraints, horizontal only, vertical only."""
    return {
        "rna": camera,
        "rnh": replace(camera, v_fov=_OPEN_APERTURE),
        "rnv": replace(camera, h_fov=_OPEN_APERTURE),
    }


def grid_axes(workspace: tuple[float, float, float, float], resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Node coordinates (m) covering the workspace with spacing ``resolution``."""
    xmin, ymin, xmax, ymax = workspace
    nx = int(np.ceil((xmax - xmin) / resolution - 1e-9)) + 1
    ny = int(np.ceil((ymax - ymin) / resolution - 1e-9)) + 1
    return xmin + resolution * np.arange(nx), ymin + resolution * np.arange(ny)


def _views_at(camera: CameraConfig, points: np.ndarray, xs: np.ndarray, ys: np.ndarray):
    gx, gy = np.meshgrid(xs, ys)
    centres = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, camera.mount_height)])
    bv = best_view(camera, points, centres)
    return bv.margin.reshape(gx.shape), bv.pan.reshape(gx.shape), bv.tilt.reshape(gx.shape)


def _lower_bounds(camera: CameraConfig, points: np.ndarray, centres: np.ndarray,
                  poses: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Largest margin (px) at ``centres`` over the given (pan, tilt) poses: a lower bound
    on the best-view margin there (it is the margin of an actual view).

    The projection of camera.project, written out for the points' hull vertices (the
    margins' extremes, see hull_vertices); a point behind the camera gives -1e6 px."""
    rel = hull_vertices(points)[None, :, :] - centres[:, None, :]
    x, y, z = rel[..., 0], rel[..., 1], rel[..., 2]
    best = np.full(len(centres), -np.inf)
    for pan, tilt in poses:
        cos_p, sin_p = np.cos(pan)[:, None], np.sin(pan)[:, None]
        cos_t, sin_t = np.cos(tilt)[:, None], np.sin(tilt)[:, None]
        ahead = x * cos_p + y * sin_p
        depth = ahead * cos_t + z * sin_t
        front = depth > 1e-9
        depth = np.where(front, depth, 1.0)
        u = camera.cx + camera.fx * (x * sin_p - y * cos_p) / depth
        v = camera.cy + camera.fy * (ahead * sin_t - z * cos_t) / depth
        margin = np.minimum(np.minimum(u.min(axis=1), camera.width - u.max(axis=1)),
                            np.minimum(v.min(axis=1), camera.height - v.max(axis=1)))
        best = np.maximum(best, np.where(front.all(axis=1), margin, -1.0e6))
    return best


def _certainly_infeasible(camera: CameraConfig, points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """True where no pan/tilt can keep every point in view (a proof, not a guess).

    Two relaxations of the margin, each an upper bound on it:

    * horizontal: |u - cx| <= cx needs |l| <= t R cos(eta - tau) <= t R with t = tan(h_fov / 2),
      R = hypot(f, z), l and f the point's lateral and forward offsets at pan psi. That
      confines psi to two arcs of half-width w = asin(t hypot(h, z) / (h hypot(1, t))),
      about the point's azimuth and its opposite (a steep tilt can bring a point behind
      the vertical plane into view), h its horizontal distance; when two points' azimuths
      differ by more than their w's summed, modulo pi, no pan is left;
    * vertical: a point at or above the optical centre is seen at an elevation eta >= its
      true elevation at every pan, one at or below at eta <= its own, so the spread of eta
      is at least S = (highest such elevation above) - (lowest below), and the vertical
      margin at best cy - fy tan(S / 2), negative when S > v_fov.
    """
    pts = hull_vertices(points)
    rel = pts[None, :, :] - centres[:, None, :]
    h = np.hypot(rel[..., 0], rel[..., 1])
    z = rel[..., 2]
    elevation = np.arctan2(z, h)
    above = np.where(z >= 0, elevation, -np.inf).max(axis=1)
    below = np.where(z <= 0, elevation, np.inf).min(axis=1)
    infeasible = (above - below) > camera.v_fov
    t = np.tan(camera.h_fov / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        half = np.arcsin(np.clip(t * np.hypot(h, z) / (h * np.hypot(1.0, t)), 0.0, 1.0))
    half = np.where(h > 1e-12, half, np.pi)               # straight above or below: any pan
    azimuth = np.arctan2(rel[..., 1], rel[..., 0])
    n = pts.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            gap = 0.5 * np.abs(np.angle(np.exp(2j * (azimuth[:, i] - azimuth[:, j]))))   # modulo pi
            infeasible |= gap > half[:, i] + half[:, j] + 1e-9
    return infeasible


def margin_field(camera: CameraConfig, points: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                 inside: MarginField | None = None) -> MarginField:
    """Best-view margin on the fine grid, exact wherever the sign could change.

    ``inside``: the field of a camera whose margin is nowhere larger (RNA's for the
    relaxed RNH / RNV cameras). Its coarse views, seen with ``camera``, bound this
    field's coarse margins from below: only coarse nodes where that bound is negative
    get best_view. Such a region can only lie where ``inside`` is negative, so the
    coarse cells around its negative nodes are refined as well."""
    clip = float(max(camera.width, camera.height))
    ci = np.unique(np.r_[np.arange(0, len(xs), COARSE), len(xs) - 1])
    cj = np.unique(np.r_[np.arange(0, len(ys), COARSE), len(ys) - 1])
    coarse, coarse_pan, coarse_tilt = _coarse_views(camera, points, xs[ci], ys[cj], inside)
    coarse = np.clip(coarse, -clip, clip)
    flagged = _flagged_cells(camera, coarse, inside, ci, cj, len(xs), len(ys))

    interp = RegularGridInterpolator((ys[cj], xs[ci]), coarse)
    gy, gx = np.meshgrid(ys, xs, indexing="ij")
    value = interp(np.column_stack([gy.ravel(), gx.ravel()])).reshape(gy.shape)
    refine, cell_i, cell_j = _nodes_to_refine(flagged, ci, cj, len(xs), len(ys))
    exact = _certify_refined(camera, points, xs, ys, value, refine, cell_i, cell_j, coarse_pan, coarse_tilt, clip)
    return MarginField(xs=xs, ys=ys, value=value, exact=exact, coarse_pan=coarse_pan, coarse_tilt=coarse_tilt,
                       refined=refine)


def _coarse_views(camera: CameraConfig, points: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                  inside: MarginField | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(margin px, pan rad, tilt rad) of the best views at the coarse nodes ``cx`` x ``cy``:
    from best_view, or from ``inside``'s views where they already prove the margin >= 0."""
    if inside is None:
        return _views_at(camera, points, cx, cy)
    gx, gy = np.meshgrid(cx, cy)
    centres = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, camera.mount_height)])
    coarse_pan, coarse_tilt = inside.coarse_pan.copy(), inside.coarse_tilt.copy()
    coarse = _lower_bounds(camera, points, centres, [(coarse_pan.ravel(), coarse_tilt.ravel())])
    coarse = coarse.reshape(gx.shape)
    unsure = np.nonzero(coarse.ravel() < 0.0)[0]
    if unsure.size:
        bv = best_view(camera, points, centres[unsure])
        for grid, new in ((coarse, bv.margin), (coarse_pan, bv.pan), (coarse_tilt, bv.tilt)):
            grid.ravel()[unsure] = new
    return coarse, coarse_pan, coarse_tilt


def _flagged_cells(camera: CameraConfig, coarse: np.ndarray, inside: MarginField | None, ci: np.ndarray,
                   cj: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """Coarse cells whose fine nodes need more than interpolation: a sign change or a small
    or steep margin among their corners, ``inside``'s negative nodes, and their neighbours."""
    corners = np.stack([coarse[:-1, :-1], coarse[1:, :-1], coarse[:-1, 1:], coarse[1:, 1:]])
    mixed = (corners.min(axis=0) < 0) & (corners.max(axis=0) >= 0)
    smallest = np.abs(corners).min(axis=0)
    small = smallest < 0.1 * min(camera.width, camera.height)
    # a steep cell (corners differing by more than the smallest |margin|) could hide a
    # sign change between its corners: refine it too
    steep = smallest < corners.max(axis=0) - corners.min(axis=0)
    flagged = mixed | small | steep
    if inside is not None:
        negative = inside.value < 0
        cells = np.zeros_like(flagged)
        jj = np.clip(np.searchsorted(cj, np.arange(ny), side="right") - 1, 0, len(cj) - 2)
        ii = np.clip(np.searchsorted(ci, np.arange(nx), side="right") - 1, 0, len(ci) - 2)
        rows_n, cols_n = np.nonzero(negative)
        cells[jj[rows_n], ii[cols_n]] = True
        flagged |= cells
    return ndimage.binary_dilation(flagged, structure=np.ones((3, 3), bool))


def _nodes_to_refine(flagged: np.ndarray, ci: np.ndarray, cj: np.ndarray, nx: int,
                     ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(fine nodes touching a flagged coarse cell, each fine column's cell, each fine row's cell)."""
    cell_i = np.clip(np.searchsorted(ci, np.arange(nx), side="right") - 1, 0, len(ci) - 2)
    cell_j = np.clip(np.searchsorted(cj, np.arange(ny), side="right") - 1, 0, len(cj) - 2)
    refine = flagged[cell_j][:, cell_i]
    # nodes on a coarse line also touch the neighbouring cell
    on_x = np.isin(np.arange(nx), ci)
    on_y = np.isin(np.arange(ny), cj)
    left_i = np.clip(cell_i - 1, 0, len(ci) - 2)
    low_j = np.clip(cell_j - 1, 0, len(cj) - 2)
    refine |= on_x[None, :] & flagged[cell_j][:, left_i]
    refine |= on_y[:, None] & flagged[low_j][:, cell_i]
    refine |= on_x[None, :] & on_y[:, None] & flagged[low_j][:, left_i]
    return refine, cell_i, cell_j


def _certify_refined(camera: CameraConfig, points: np.ndarray, xs: np.ndarray, ys: np.ndarray, value: np.ndarray,
                     refine: np.ndarray, cell_i: np.ndarray, cell_j: np.ndarray, coarse_pan: np.ndarray,
                     coarse_tilt: np.ndarray, clip: float) -> np.ndarray:
    """Fix ``value`` (px, in place) at the refined nodes; returns where it is exact.

    Certified signs first. The best views of the four coarse corners of a node's cell,
    projected from the node, bound its margin from below: >= 0 proves it feasible.
    _certainly_infeasible proves the opposite. Only the values of nodes next to a sign
    change (8-neighbourhood) place the zero contour, so best_view runs on the refined
    nodes whose sign is unproven or that have a neighbour not proven of the same sign."""
    rows, cols = np.nonzero(refine)
    if not rows.size:
        return np.zeros_like(refine)
    centres = np.column_stack([xs[cols], ys[rows], np.full(rows.size, camera.mount_height)])
    cr, cc = cell_j[rows], cell_i[cols]
    poses = [(coarse_pan[cr + dj, cc + di], coarse_tilt[cr + dj, cc + di]) for dj in (0, 1) for di in (0, 1)]
    bound = _lower_bounds(camera, points, centres, poses)
    positive = bound >= 0.0
    negative = np.zeros(rows.size, dtype=bool)
    negative[~positive] = _certainly_infeasible(camera, points, centres[~positive])
    feasible = ~refine & (value >= 0.0)          # outside the refined cells: interpolated
    infeasible = ~refine & (value < 0.0)
    feasible[rows, cols] = positive
    infeasible[rows, cols] = negative
    block = np.ones((3, 3), bool)
    near_change = (~(feasible | infeasible)
                   | (feasible & ndimage.binary_dilation(~feasible, structure=block))
                   | (infeasible & ndimage.binary_dilation(~infeasible, structure=block)))
    need = refine & near_change
    value[rows, cols] = np.where(positive, np.maximum(value[rows, cols], bound),
                                 np.where(negative, np.minimum(value[rows, cols], -1.0), value[rows, cols]))
    value[rows, cols] = np.clip(value[rows, cols], -clip, clip)
    er, ec = np.nonzero(need)
    if er.size:
        centres = np.column_stack([xs[ec], ys[er], np.full(er.size, camera.mount_height)])
        value[er, ec] = np.clip(best_view(camera, points, centres).margin, -clip, clip)
    return need


def negative_region(field: MarginField) -> shapely.Geometry:
    """Polygon(s) where the margin field is negative (zero contour, linear interpolation)."""
    value = field.value
    if not np.any(value < 0):
        return shapely.Polygon()
    low = float(value.min()) - 1.0
    polygons = filled_polygons(field.xs, field.ys, value, low, 0.0)
    geom = shapely.make_valid(shapely.union_all(polygons)) if polygons else shapely.Polygon()
    return _polygonal(geom)


def _polygonal(geom: shapely.Geometry) -> shapely.Geometry:
    """Keep only the areal parts (make_valid or a clip can leave stray lines and points):
    a Polygon, a MultiPolygon or an empty Polygon."""
    if geom.geom_type == "Polygon" or geom.geom_type == "MultiPolygon":
        return geom if not geom.is_empty else shapely.Polygon()
    parts = [g for g in shapely.get_parts(geom) if g.geom_type in ("Polygon", "MultiPolygon") and not g.is_empty]
    if not parts:
        return shapely.Polygon()
    return parts[0] if len(parts) == 1 else shapely.union_all(parts)


def exact_rna(scenario: Scenario, resolution: float = 0.05, use_cache: bool = True,
              model: "VisibilityModel | str" = VisibilityModel.FOV) -> RNARegion:
    """Exact RNA, RNH and RNV of ``scenario`` over its workspace at ``resolution`` m.

    ``model="fov"`` (the default) is the paper's model; ``model="camera"`` adds the
    positions from which some feature point is undetectable (:mod:`fovgym.geometry.rna.hidden`,
    computed exactly, not on the grid). Results are cached in memory and on disk (see
    :mod:`fovgym.core.cache`) by a hash of the camera, markers, workspace and resolution (and,
    for the camera model, the obstacles and detection limits).
    """
    model = parse_model(model)
    return with_camera_model(_exact_fov_rna(scenario, resolution, use_cache), scenario, model, use_cache)


def _exact_fov_rna(scenario: Scenario, resolution: float, use_cache: bool) -> RNARegion:
    if (isinstance(resolution, (bool, np.bool_)) or not isinstance(resolution, (int, float, np.integer, np.floating))
            or not np.isfinite(resolution) or resolution <= 0):
        raise ValueError(f"resolution: expected a positive number of metres, got {resolution!r}")
    resolution = float(resolution)
    check_scenario(scenario)
    xmin, ymin, xmax, ymax = scenario.workspace
    nodes = (np.floor((xmax - xmin) / resolution) + 2) * (np.floor((ymax - ymin) / resolution) + 2)
    if nodes > MAX_GRID_NODES:
        # smallest r with (w/r + 2)(h/r + 2) <= MAX_GRID_NODES, the count estimated above
        w, h, n = xmax - xmin, ymax - ymin, MAX_GRID_NODES - 4
        finest = (2 * (w + h) + np.sqrt(4 * (w + h) ** 2 + 4 * n * w * h)) / (2 * n) * (1 + 1e-9)
        step = 10.0 ** (np.floor(np.log10(finest)) - 2)
        finest = np.ceil(finest / step) * step          # rounded up to the 3 digits shown
        raise ValueError(f"resolution: {resolution:g} m needs about {nodes:.3g} grid nodes over the workspace "
                         f"{scenario.workspace}; expected at most {MAX_GRID_NODES:,}, i.e. a resolution of "
                         f"at least about {finest:.3g} m")
    start = time.perf_counter()
    key = f"{scenario.content_hash()}-{resolution:.6g}-{_CACHE_VERSION}-best_view{BEST_VIEW_VERSION}"
    if use_cache:
        hit = _MEMORY.get(key)
        if hit is None:
            stored = cache.load("rna", key)
            hit = _region_from_arrays(stored, scenario) if stored is not None else None
        if hit is not None:
            _MEMORY[key] = hit
            return hit.with_timings(cached_s=time.perf_counter() - start)
    camera = scenario.camera.for_planning()
    points = scenario.feature_points()
    xs, ys = grid_axes(scenario.workspace, resolution)
    cameras = constraint_cameras(camera)
    fields = {"rna": margin_field(cameras["rna"], points, xs, ys)}
    for name in ("rnh", "rnv"):       # relaxed cameras: their margin is >= RNA's everywhere
        fields[name] = margin_field(cameras[name], points, xs, ys, inside=fields["rna"])
    # The last grid line can lie up to one cell beyond xmax / ymax (grid_axes keeps the
    # spacing); clip, so that the region lives on the workspace like the analytic one.
    box = shapely.box(*scenario.workspace)
    geoms = {name: _polygonal(shapely.intersection(negative_region(f), box)) for name, f in fields.items()}
    region = RNARegion(rna=geoms["rna"], rnh=geoms["rnh"], rnv=geoms["rnv"],
                       workspace=scenario.workspace, method="exact",
                       margin_grid=(fields["rna"].xs, fields["rna"].ys, fields["rna"].value),
                       timings={"compute_s": time.perf_counter() - start,
                                "exact_nodes": int(sum(f.exact.sum() for f in fields.values())),
                                "refined_nodes": int(sum(f.refined.sum() for f in fields.values()))})
    if use_cache:
        cache.store("rna", key, _region_to_arrays(region))
        _MEMORY[key] = region
    return region


_MEMORY: dict[str, RNARegion] = {}


def _region_to_arrays(region: RNARegion) -> dict[str, np.ndarray]:
    arrays = {name: np.frombuffer(shapely.to_wkb(getattr(region, name)), dtype=np.uint8)
              for name in ("rna", "rnh", "rnv")}
    xs, ys, value = region.margin_grid
    arrays.update(xs=xs, ys=ys, margin=value)
    return arrays


def _region_from_arrays(arrays: dict[str, np.ndarray], scenario: Scenario) -> RNARegion | None:
    try:
        geoms = {name: shapely.from_wkb(arrays[name].tobytes()) for name in ("rna", "rnh", "rnv")}
        grid = (arrays["xs"], arrays["ys"], arrays["margin"])
    except (KeyError, shapely.errors.GEOSException):
        return None
    return RNARegion(workspace=scenario.workspace, method="exact", margin_grid=grid, **geoms)
