"""A conservative RNA: a region proven to hold the true RNA, checked against the paper's.

The paper (Ma et al.) builds RNA as RNH u RNV from one box about the markers and says
its extended shapes are "slightly larger" than the true region. Measured here
(scripts/rna_study.py, docs/geometry.md) they are not a superset: the paper's region misses parts
of the true RNA where the horizontal and vertical constraints bind together (outside
both RNH and RNV), where markers face different ways (one box about the mean normal),
and around inclined markers (the RNH prism, the RNV box). This module certifies
visibility instead, and its region is what is left uncertified.

Construction (:func:`conservative_rna`):

1. A quadtree over the workspace, first cells ``top_cell`` wide. For a cell with centre
   c (at the camera height) and half diagonal delta, :func:`aimed_view` picks one
   pan/tilt (aimed at the points' mean azimuth and elevation, or for a quarter cell
   started from its parent's view, then re-centred on the points' pixel bounding box,
   tilt clipped to the limits) and projects every feature point
   (the convex-hull vertices suffice, as in best_view): margin m_i(c) px of point i and
   its angle gamma_i to the optical axis.
2. The cell is *certified* (every optical centre in it sees every point with that same
   pan/tilt) when, for every point i (``rho_i = |p_i - c|``),

       m_i(c) > L_i * turn_i,   turn_i = asin(delta / rho_i),
       L_i = max(fx, fy) / cos^2(min(gamma_i + turn_i, gamma_max)),

   gamma_max = atan(hypot(tan(theta/2), tan(phi/2))) the largest angle to the axis of
   a point in the image. Proof: moving the optical centre along a segment of length
   <= delta turns the direction to p_i along a great-circle arc of length <=
   asin(delta / rho_i), so along the way its angle to the (fixed) optical axis stays
   <= gamma_i + turn_i, and <= gamma_max as long as the point is in the image. For a unit
   direction d with camera-frame components (X, Y, Z), u - cx = fx X/Z has a gradient
   on the sphere of norm <= sqrt(X^2 + Z^2) / Z^2 <= 1 / Z^2 = 1 / cos^2(angle to the
   axis); likewise v with fy. Each of the four edge distances of a point is 1-Lipschitz
   in (u, v), so while the point is in the image m_i falls by at most L_i * turn_i: it
   cannot reach 0, so every point stays in the image. The aimed view is a real pan/tilt
   within the limits, so this proves visibility at every point of the cell; no
   optimality of the aim is needed (a poor aim only leaves more cells uncertified).
3. Cells that fail are split in four down to ``min_cell``. A cell is kept whole without
   evaluating its quarters when its aimed margin is far below zero (:data:`HOPELESS_FACTOR`;
   it then most likely lies inside RNA) or, with ``with_paper``, when its corners lie
   in the paper's region. Stopping early only keeps more area, so the result is a
   superset of RNA whatever the stopping rule.
4. RNA_conservative = a polygon half a cell around the uncertified leaves, clipped to
   the workspace; with ``with_paper=True`` united with the paper's RNA. That union is
   off by default: it adds no coverage the certificate lacks, and the paper's region
   overshoots the exact one (by 46% of its area in front of the markers on paper_sim),
   which would break the 1.5x area target.

Covers: every point of the workspace outside RNA_conservative lies in a certified
cell, hence sees every feature point with some pan/tilt within the tilt limits, i.e. is
not in the true RNA (in front of the markers and behind them), up to float rounding.
The exact grid region (:func:`fovgym.geometry.rna.exact.exact_rna`) approximates the true region
(its contour interpolates between grid nodes).

Loose: by a band along the boundary, about one to three ``min_cell`` wide (half a cell
from the polygon, up to a cell from the quadtree, and the Lipschitz slack L_i turn_i,
which grows close to the markers, where rho is small), wider where the aimed view is
far from the best one (points spread over a wide azimuth under a steep tilt). Small
regions therefore have the largest area ratios. ``.rnh`` and ``.rnv`` are the paper's
RNH and RNV: only ``.rna`` is certified.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import shapely

from fovgym.geometry.detection import VisibilityModel, parse_model
from fovgym.geometry.rna.analytic import analytic_rna
from fovgym.geometry.rna.contours import filled_polygons
from fovgym.geometry.rna.hidden import with_camera_model
from fovgym.geometry.rna.region import RNARegion, clean_area
from fovgym.geometry.scenario import CameraConfig, Scenario, check_scenario
from fovgym.geometry.visibility import hull_vertices

MIN_CELL = 0.025
"""Default side of the smallest quadtree cell, m."""
TOP_CELL = 0.8
"""Default side of the first quadtree cells, m (the workspace is tiled by them)."""
AIM_ITERATIONS = 2
"""Re-centring passes of :func:`aimed_view` (and of the top quadtree cells)."""
CHILD_ITERATIONS = 1
"""Re-centring passes of a quadtree cell that starts from its parent's view."""
HOPELESS_FACTOR = 1.0
"""A cell whose aimed margin is below -HOPELESS_FACTOR * L * asin(delta / rho_min) is
not split further (a speed heuristic, see :func:`conservative_rna`)."""


def lipschitz_px_per_rad(camera: CameraConfig) -> float:
    """L (px/rad): the largest rate at which a point's pixel margin can fall per radian
    its direction turns while it is in the image, max(fx, fy) (1 + tan^2(theta/2) +
    tan^2(phi/2)) (the per-point L_i of the module notes never exceeds it there). Used
    for the stopping heuristic."""
    t2 = math.tan(camera.h_fov / 2) ** 2 + math.tan(camera.v_fov / 2) ** 2
    return max(camera.fx, camera.fy) * (1.0 + t2)


def _aim(camera: CameraConfig, points: np.ndarray, centres: np.ndarray, iterations: int,
         start: tuple[np.ndarray, np.ndarray] | None = None):
    """pan (M,), tilt (M,), pixel u, v (M, N) and in-front mask (M, N) of the aimed view,
    re-centred ``iterations`` times from ``start`` (pan, tilt) or from the first aim."""
    rel = points[None, :, :] - centres[:, None, :]
    rx, ry, rz = rel[..., 0], rel[..., 1], rel[..., 2]
    lo, hi = camera.tilt_limits
    if start is None:
        horizontal = np.maximum(np.hypot(rx, ry), 1e-12)
        # first aim: the mean horizontal direction and the mean elevation slope (a guess only)
        pan = np.arctan2((ry / horizontal).sum(axis=1), (rx / horizontal).sum(axis=1))
        tilt = np.clip(np.arctan((rz / horizontal).mean(axis=1)), lo, hi)
    else:
        pan, tilt = start[0], np.clip(start[1], lo, hi)

    def pixels(pan: np.ndarray, tilt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # camera axes as fovgym.geometry.camera.camera_axes: right (sin p, -cos p, 0),
        # down (sin t cos p, sin t sin p, -cos t), forward (cos t cos p, cos t sin p, sin t)
        cp, sp = np.cos(pan)[:, None], np.sin(pan)[:, None]
        ct, st = np.cos(tilt)[:, None], np.sin(tilt)[:, None]
        along = rx * cp + ry * sp
        x = rx * sp - ry * cp
        y = st * along - ct * rz
        z = ct * along + st * rz
        front = z > 1e-9
        safe = np.where(front, z, 1.0)
        return camera.cx + camera.fx * x / safe, camera.cy + camera.fy * y / safe, front

    for _ in range(iterations):
        u, v, front = pixels(pan, tilt)
        ok = front.all(axis=1)
        du = 0.5 * (u.min(axis=1) + u.max(axis=1)) - camera.cx
        dv = 0.5 * (v.min(axis=1) + v.max(axis=1)) - camera.cy
        # u grows as the pan grows (the axis turns left, points drift right in the image)
        pan = np.where(ok, pan - np.arctan(du / camera.fx), pan)
        tilt = np.where(ok, np.clip(tilt - np.arctan(dv / camera.fy), lo, hi), tilt)
    u, v, front = pixels(pan, tilt)
    return pan, tilt, u, v, front


def aimed_view(camera: CameraConfig, points: np.ndarray, centres: np.ndarray,
               iterations: int = AIM_ITERATIONS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One pan/tilt per optical centre that keeps the points near the image centre.

    Start aimed at the points' mean azimuth and mean elevation, then ``iterations``
    times turn pan and tilt by the angle of the pixel bounding box's offset from the
    principal point (tilt clipped to ``camera.tilt_limits``).

    Args:
        camera: the camera (planning apertures if wanted).
        points: (N, 3) world points, m.
        centres: (M, 3) optical centres, m.

    Returns:
        pan (M,), tilt (M,) in rad and the per-point margins (M, N) in px
        (min of the distances to the four image edges; -1e6 behind the camera).
    """
    pan, tilt, u, v, front = _aim(camera, points, centres, iterations)
    per_point = np.minimum(np.minimum(u, camera.width - u), np.minimum(v, camera.height - v))
    return pan, tilt, np.where(front, per_point, -1.0e6)


class Certificate(NamedTuple):
    """Per cell (arrays (M,)): ``ok`` certified; ``slack`` px, a lower bound of the
    smallest margin of the aimed view anywhere in the cell when > 0; ``margin`` px, the
    aimed view's smallest margin at the centre; ``pan``, ``tilt`` rad, that view."""

    ok: np.ndarray
    slack: np.ndarray
    margin: np.ndarray
    pan: np.ndarray
    tilt: np.ndarray


def certified(camera: CameraConfig, points: np.ndarray, centres_xy: np.ndarray,
              half_diagonal: float, start: tuple[np.ndarray, np.ndarray] | None = None,
              iterations: int | None = None) -> Certificate:
    """Which cells (centres (M, 2) at the camera height, half diagonal m) are proven to
    see every point with the aimed view of their centre.

    slack = min_i [m_i(c) - L_i turn_i], turn_i = asin(delta / rho_i) and
    L_i = max(fx, fy) / cos^2(min(gamma_i + turn_i, gamma_max)), gamma_i the point's angle
    to the optical axis at c (module notes); slack > 0 is a lower bound of the smallest margin of that
    view at every optical centre of the cell. -inf where a point lies within delta of the
    centre. ``start`` (pan, tilt per cell) replaces the first aim (the parent cell's view
    in the quadtree), re-centred ``iterations`` times (default :data:`AIM_ITERATIONS`).
    Any start is sound: the certificate holds for whatever view is used."""
    centres = np.column_stack([centres_xy, np.full(len(centres_xy), camera.mount_height)])
    pan, tilt, u, v, front = _aim(camera, points, centres, AIM_ITERATIONS if iterations is None else iterations,
                                  start)
    per_point = np.minimum(np.minimum(u, camera.width - u), np.minimum(v, camera.height - v))
    rel = points[None, :, :] - centres[:, None, :]
    ratio = half_diagonal / np.maximum(np.sqrt(np.einsum("mnk,mnk->mn", rel, rel)), 1e-12)
    sin_turn = np.minimum(ratio, 1.0)
    turn = np.arcsin(sin_turn)
    # cos(gamma_i + turn_i) from tan^2(gamma_i) (pixel offset from the principal point);
    # while the point is in the image its angle to the axis is at most gamma_max, whatever
    # the turn: the rate bound only matters until the margin reaches 0
    tan2 = ((u - camera.cx) / camera.fx) ** 2 + ((v - camera.cy) / camera.fy) ** 2
    cos_g = 1.0 / np.sqrt(1.0 + tan2)
    cos_sum = cos_g * np.sqrt(1.0 - sin_turn ** 2) - cos_g * np.sqrt(tan2) * sin_turn
    cos_max = 1.0 / math.sqrt(1.0 + math.tan(camera.h_fov / 2) ** 2 + math.tan(camera.v_fov / 2) ** 2)
    usable = front & (ratio < 1.0)
    lip = max(camera.fx, camera.fy) / np.maximum(cos_sum, cos_max) ** 2
    slack = np.where(usable, per_point - lip * turn, -np.inf).min(axis=1)
    margin = np.where(front, per_point, -1.0e6).min(axis=1)
    return Certificate(ok=slack > 0.0, slack=slack, margin=margin, pan=pan, tilt=tilt)


def conservative_rna(scenario: Scenario, min_cell: float = MIN_CELL, top_cell: float = TOP_CELL,
                     with_paper: bool = False, model: "VisibilityModel | str" = VisibilityModel.FOV) -> RNARegion:
    """The uncertified quadtree cells (module notes): a superset of the true RNA on the
    workspace. With ``with_paper`` the paper's RNA is added (union), as step 4 of the
    module notes; by default it is not, because it overshoots the exact region by up to
    half its area on the shipped scenarios (docs/geometry.md) and adds nothing to the coverage.
    ``model="camera"`` unites the exact hidden region (:mod:`fovgym.geometry.rna.hidden`), which
    keeps the guarantee under the camera model. Same interface as the other regions;
    ``method`` is "conservative"."""
    model = parse_model(model)
    return with_camera_model(_conservative_fov_rna(scenario, min_cell, top_cell, with_paper), scenario, model)


def _conservative_fov_rna(scenario: Scenario, min_cell: float, top_cell: float, with_paper: bool) -> RNARegion:
    check_scenario(scenario)
    for name, value in (("min_cell", min_cell), ("top_cell", top_cell)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"{name}: expected a positive cell size in m, got {value!r}")
    if not isinstance(with_paper, (bool, np.bool_)):
        raise ValueError(f"with_paper: expected True or False, got {with_paper!r}")
    if min_cell > top_cell:
        raise ValueError(f"min_cell: expected at most top_cell ({top_cell} m), got {min_cell!r}")
    t_start = time.perf_counter()
    paper = analytic_rna(scenario)
    t_paper = time.perf_counter()
    camera = scenario.camera.for_planning()
    points = hull_vertices(scenario.feature_points())      # margins are extreme at hull vertices
    lip = lipschitz_px_per_rad(camera)                     # for the stopping heuristic only
    xmin, ymin, xmax, ymax = scenario.workspace

    levels = max(0, int(math.ceil(math.log2(top_cell / min_cell) - 1e-9)))
    size = min_cell * 2 ** levels                           # top cells: an exact power of two of min_cell
    nx, ny = int(math.ceil((xmax - xmin) / size - 1e-9)), int(math.ceil((ymax - ymin) / size - 1e-9))
    gx, gy = np.meshgrid(np.arange(nx), np.arange(ny))
    corner = np.column_stack([xmin + size * gx.ravel(), ymin + size * gy.ravel()])   # lower-left corners
    shapely.prepare(paper.rna)
    kept: list[tuple[np.ndarray, float]] = []              # uncertified leaves: (corners, side)
    evaluated = 0
    start = None                                           # children start from their parent's view
    for level in range(levels + 1):
        if not len(corner):
            break
        centres = corner + 0.5 * size
        cert = certified(camera, points, centres, half_diagonal=size / math.sqrt(2), start=start,
                         iterations=None if start is None else CHILD_ITERATIONS)
        evaluated += len(centres)
        open_cells = corner[~cert.ok]
        margin = cert.margin[~cert.ok]
        if level == levels or not len(open_cells):
            kept.append((open_cells, size))
            break
        # Stop refining a cell when its aimed margin at the centre is below
        # -HOPELESS_FACTOR * L * asin(delta / rho_min): were the aim the best view, the best
        # margin (Lipschitz with the same L) would be negative all over the cell, which
        # then lies inside RNA and costs no extra area. The aim is not the best view, so
        # this is only a speed heuristic: stopping keeps area, it never loses coverage.
        # With with_paper, also stop when the four corners lie in the paper's region.
        inside = np.full(len(open_cells), bool(with_paper))
        for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)) if with_paper else ():
            inside &= shapely.contains_xy(paper.rna, open_cells[:, 0] + dx * size, open_cells[:, 1] + dy * size)
        rho_min = np.linalg.norm(points[None, :, :2] - (open_cells + 0.5 * size)[:, None, :], axis=-1).min(axis=1)
        turn = np.arcsin(np.minimum(0.5 * size * math.sqrt(2) / rho_min, 1.0))
        stop = inside | (margin < -HOPELESS_FACTOR * lip * turn)
        kept.append((open_cells[stop], size))
        half = 0.5 * size
        split = open_cells[~stop]
        corner = np.concatenate([split + [0.0, 0.0], split + [half, 0.0], split + [0.0, half], split + [half, half]])
        parent = ~stop
        start = (np.tile(cert.pan[~cert.ok][parent], 4), np.tile(cert.tilt[~cert.ok][parent], 4))
        size = half
    t_cert = time.perf_counter()

    cells = _cells_polygon(kept, (xmin, ymin), min_cell, nx * 2 ** levels, ny * 2 ** levels)
    workspace = shapely.box(*scenario.workspace)
    rna = clean_area(shapely.intersection(shapely.union(paper.rna, cells) if with_paper else cells, workspace))
    t_end = time.perf_counter()
    timings = {"paper": t_paper - t_start, "certify": t_cert - t_paper, "union": t_end - t_cert,
               "total": t_end - t_start, "evaluated_cells": float(evaluated)}
    return RNARegion(rna=rna, rnh=paper.rnh, rnv=paper.rnv, workspace=tuple(scenario.workspace),
                     method="conservative", timings=timings)


def _cells_polygon(kept: list[tuple[np.ndarray, float]], origin: tuple[float, float], min_cell: float,
                   nx: int, ny: int) -> shapely.Geometry:
    """A polygon holding every square cell of ``kept`` ((K, 2) lower-left corners, side m).

    The cells are painted into a min_cell raster; a grid node (cell corner) gets 1 when
    any of its four cells is kept, and the filled contour {field >= 0.5} of that node
    field (marching squares, linear along the edges) is returned. Every kept cell has 1
    at all four corners, so it lies wholly inside; the contour runs half a cell outside
    the kept cells (an extra band of min_cell / 2)."""
    grid = np.zeros((ny, nx), bool)
    for corners, side in kept:
        if not len(corners):
            continue
        k = int(round(side / min_cell))
        i0 = np.rint((corners[:, 0] - origin[0]) / min_cell).astype(np.intp)
        j0 = np.rint((corners[:, 1] - origin[1]) / min_cell).astype(np.intp)
        step = np.arange(k)
        grid[(j0[:, None, None] + step[None, :, None]), (i0[:, None, None] + step[None, None, :])] = True
    if not grid.any():
        return shapely.Polygon()
    nodes = np.zeros((ny + 3, nx + 3), np.float64)          # one node ring of zeros around
    for dj in (0, 1):
        for di in (0, 1):
            window = (slice(1 + dj, ny + 1 + dj), slice(1 + di, nx + 1 + di))
            nodes[window] = np.maximum(nodes[window], grid)
    xs = origin[0] + min_cell * (np.arange(nx + 3) - 1)
    ys = origin[1] + min_cell * (np.arange(ny + 3) - 1)
    polygons = filled_polygons(xs, ys, nodes, 0.5, 2.0)
    return shapely.union_all(polygons) if len(polygons) > 1 else (polygons[0] if polygons else shapely.Polygon())
