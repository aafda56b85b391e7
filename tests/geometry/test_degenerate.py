"""Degenerate geometry, property-based (issue 6, geometry part).

Collinear or coincident feature points, a marker seen edge-on, horizontal markers
(normal +-z), markers straight above the camera, inclinations alpha near 0, pi/2 and
pi, markers very far away, and workspaces that RNA covers entirely.

Properties:

* ``best_view`` returns finite pan (in [-pi, pi]), tilt (within the tilt limits) and
  margin (>= VERY_NEGATIVE_PX, <= half the image), ``feasible == (margin >= 0)``, and
  the margin is the one of the returned pose.
* ``analytic_rna`` and ``exact_rna`` return valid, polygonal shapely geometry with finite
  coordinates inside the workspace; the exact margin grid is finite; ``contains`` and
  ``signed_distance`` answer with booleans and finite distances.
* the planner returns a finite path from start to goal or raises ``NoPathError``, in
  bounded time; when RNA covers the whole workspace it raises ``NoPathError``.

Runtime: small ``max_examples`` and coarse exact grids keep the file well under 60 s.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from fovgym import load_scenario
from fovgym.geometry.camera import margins, project
from fovgym.geometry.rna import RNARegion, analytic_rna, exact_rna
from fovgym.geometry.scenario import CameraConfig, ScenarioWarning
from fovgym.geometry.visibility import VERY_NEGATIVE_PX, best_view
from fovgym.planners import NoPathError, plan, plan_path

# no "explain" phase: on a slow failing example it can run for minutes
_PHASES = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink]
FAST = settings(max_examples=25, deadline=None, phases=_PHASES, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=10, deadline=None, phases=_PHASES, suppress_health_check=[HealthCheck.too_slow])

H_C = 0.4
WORKSPACE = (-2.0, -2.0, 2.0, 2.0)
RES = 0.4          # coarse exact grid: 11 x 11 nodes over WORKSPACE

apertures = st.one_of(st.floats(0.05, 3.0), st.sampled_from([1e-6, 0.01, math.pi / 2, math.pi - 1e-9]))
tilt_limits = st.one_of(st.just((-math.pi / 2, math.pi / 2)),
                        st.tuples(st.floats(-1.5, 0.0), st.floats(0.0, 1.5)),
                        st.floats(-1.5, 1.5).map(lambda t: (t, t)))        # a fixed tilt


@st.composite
def cameras(draw) -> CameraConfig:
    return CameraConfig(h_fov=draw(apertures), v_fov=draw(apertures), width=draw(st.integers(1, 4096)),
                      height=draw(st.integers(1, 4096)), mount_height=H_C, tilt_limits=draw(tilt_limits))


def unit(yaw: float, elevation: float) -> np.ndarray:
    return np.array([math.cos(elevation) * math.cos(yaw), math.cos(elevation) * math.sin(yaw),
                     math.sin(elevation)])


# ------------------------------------------------------------------ degenerate point sets
@st.composite
def degenerate_points(draw) -> tuple[str, np.ndarray, np.ndarray]:
    """(kind, points (N, 3), optical centre (3,)) for one degenerate configuration."""
    centre = np.array([draw(st.floats(-3, 3)), draw(st.floats(-3, 3)), H_C])
    kind = draw(st.sampled_from(["coincident", "collinear", "single", "straight-above", "straight-below",
                                 "far", "at-centre", "around", "edge-on", "tiny"]))
    yaw = draw(st.floats(-math.pi, math.pi))
    elev = draw(st.floats(-1.4, 1.4))
    dist = draw(st.floats(0.05, 20.0))
    base = centre + dist * unit(yaw, elev)
    n = draw(st.integers(1, 9))
    if kind == "coincident":
        pts = np.repeat(base[None], n, axis=0)
    elif kind == "collinear":
        direction = unit(draw(st.floats(-math.pi, math.pi)), draw(st.floats(-1.5, 1.5)))
        pts = base + np.outer(np.linspace(-1, 1, n + 1) * draw(st.floats(0.0, 2.0)), direction)
    elif kind == "single":
        pts = base[None]
    elif kind == "straight-above":
        pts = centre + np.array([[0.0, 0.0, dist]]) + draw(st.floats(0.0, 1e-6)) * np.eye(3)[:n % 3 + 1]
    elif kind == "straight-below":
        pts = centre - np.array([[0.0, 0.0, min(dist, H_C)]])
    elif kind == "far":
        pts = centre + draw(st.floats(1e3, 1e7)) * unit(yaw, elev) + np.eye(3)[:n % 3 + 1]
    elif kind == "at-centre":
        pts = np.vstack([centre, base])
    elif kind == "around":                                   # points on every side
        pts = centre + dist * np.array([unit(a, 0.0) for a in np.linspace(0, 2 * math.pi, n + 2)])
    elif kind == "edge-on":                                  # a square seen exactly in its plane
        normal = unit(yaw + math.pi / 2, 0.0)
        u = np.cross([0.0, 0.0, 1.0], normal)
        w = np.cross(normal, u)
        s = draw(st.floats(0.01, 1.0))
        pts = base + s * np.array([[0, 0, 0], u + w, u - w, -u + w, -u - w]) / 2
    else:                                                     # "tiny": a marker of 1e-9 m
        pts = base + 1e-9 * np.eye(3)
    return kind, pts, centre


def check_best_view(cam: CameraConfig, pts: np.ndarray, centres: np.ndarray):
    bv = best_view(cam, pts, centres)
    m = len(centres)
    for a in (bv.pan, bv.tilt, bv.margin):
        assert a.shape == (m,) and np.all(np.isfinite(a)), (bv, pts, centres)
    assert np.all(np.abs(bv.pan) <= math.pi + 1e-12)
    lo, hi = cam.tilt_limits
    assert np.all((bv.tilt >= lo - 1e-9) & (bv.tilt <= hi + 1e-9)), bv.tilt
    assert np.all(bv.margin >= VERY_NEGATIVE_PX)
    assert np.all(bv.margin <= 0.5 * min(cam.width, cam.height) + 1e-6), bv.margin
    assert np.array_equal(bv.feasible, bv.margin >= 0)
    # the margin is that of the returned pose
    uv = project(cam, pts, centres, bv.pan, bv.tilt)
    own = np.maximum(margins(cam, uv).smallest(), VERY_NEGATIVE_PX)
    np.testing.assert_allclose(bv.margin, own, rtol=0, atol=1e-6)
    return bv


@FAST
@given(cam=cameras(), case=degenerate_points())
def test_best_view_is_finite_on_degenerate_points(cam, case):
    kind, pts, centre = case
    bv = check_best_view(cam, pts, centre[None])
    if kind == "at-centre":                 # a point at the optical centre is never in view
        assert not bv.feasible[0]


@FAST
@given(cam=cameras(), dist=st.floats(0.01, 1e4), offset=st.floats(0.0, 1e-3))
def test_best_view_marker_straight_above_the_camera(cam, dist, offset):
    """A horizontal marker facing down, centred (almost) straight above the centre: the
    azimuths of its points are all different, pan acts like an image roll."""
    centre = np.array([0.0, 0.0, H_C])
    s = 0.25
    square = np.array([[0, 0, 0], [s, s, 0], [s, -s, 0], [-s, s, 0], [-s, -s, 0]], float)
    bv = check_best_view(cam, centre + [offset, 0.0, dist] + square, centre[None])
    if cam.tilt_limits[1] < math.pi / 2 - 0.2 and dist > 10 * s / math.tan(0.1):
        # far above and the tilt cannot reach up: out of view
        assert not bv.feasible[0] or cam.v_fov / 2 + cam.tilt_limits[1] >= math.pi / 2 - 1e-3


@FAST
@given(cam=cameras(), points=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0, 2)),
                                      min_size=1, max_size=6),
       scale=st.sampled_from([1e-9, 1.0, 1e3, 1e6]))
def test_best_view_vectorised_and_scale(cam, points, scale):
    """Arbitrary small clouds scaled from a nanometre to a thousand kilometres, seen from a
    few centres at once (some exactly on a point's vertical)."""
    pts = np.array(points) * scale + [5.0, 0.0, 0.0]
    centres = np.array([[0.0, 0.0, H_C], [pts[0, 0], pts[0, 1], H_C], [-3.0, 2.0, H_C]])
    check_best_view(cam, pts, centres)


# ------------------------------------------------------------------ regions
def make_scenario(markers: list[dict], h_fov=1.13, v_fov=1.0, tilt=(-math.pi / 2, math.pi / 2),
                  workspace=WORKSPACE, start=None, goal=None):
    xmin, ymin, xmax, ymax = workspace
    doc = {"camera": {"h_fov": h_fov, "v_fov": v_fov, "width": 640, "height": 480, "mount_height": H_C,
                      "tilt_limits": list(tilt)},
           "markers": markers,
           "start": (list(start) if start is not None
                     else [xmin + 0.05 * (xmax - xmin), ymin + 0.05 * (ymax - ymin), 0.0]),
           "goal": list(goal) if goal is not None else [xmax - 0.05 * (xmax - xmin), ymax - 0.05 * (ymax - ymin)],
           "workspace": list(workspace)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)    # a marker facing away is allowed here
        return load_scenario(doc)


def check_geometry(geom, workspace) -> None:
    assert isinstance(geom, shapely.Geometry)
    assert geom.is_valid, shapely.is_valid_reason(geom)
    assert geom.is_empty or geom.geom_type in ("Polygon", "MultiPolygon"), geom.geom_type
    coords = shapely.get_coordinates(geom)
    assert np.all(np.isfinite(coords))
    assert geom.is_empty or shapely.box(*workspace).buffer(1e-6).contains(geom)
    assert math.isfinite(geom.area)


def check_region(reg: RNARegion, workspace) -> None:
    for geom in (reg.rna, reg.rnh, reg.rnv):
        check_geometry(geom, workspace)
    if reg.margin_grid is not None:
        xs, ys, value = reg.margin_grid
        assert np.all(np.isfinite(xs)) and np.all(np.isfinite(ys)) and np.all(np.isfinite(value))
    probe = np.array([[x, y] for x in np.linspace(workspace[0], workspace[2], 5)
                      for y in np.linspace(workspace[1], workspace[3], 5)])
    inside = reg.contains(probe)
    assert inside.dtype == bool and inside.shape == (len(probe),)
    sd = reg.signed_distance(probe)
    assert np.all(np.isfinite(sd))
    assert np.all(sd[inside] <= 1e-9)


ALPHAS = [0.0, 1e-12, 1e-6, 1e-3, math.pi / 2 - 1e-9, math.pi / 2, math.pi / 2 + 1e-6,
          math.pi - 1e-3, math.pi - 1e-9, math.pi]
ALPHA_STRATEGY = st.sampled_from(ALPHAS)


@st.composite
def inclined_markers(draw, alphas=ALPHA_STRATEGY) -> dict:
    """One marker with inclination alpha (acos n_z), any azimuth, above the ground."""
    alpha = draw(alphas)
    yaw = draw(st.floats(-math.pi, math.pi))
    normal = [math.sin(alpha) * math.cos(yaw), math.sin(alpha) * math.sin(yaw), math.cos(alpha)]
    size = draw(st.sampled_from([1e-6, 0.05, 0.5, 2.0]))
    z = draw(st.sampled_from([0.0, H_C, H_C + 0.3, 2.0, 50.0])) + size   # never below the ground
    x, y = draw(st.floats(-3, 3)), draw(st.floats(-3, 3))
    return {"center": [x, y, z], "normal": normal, "size": size, "points": draw(st.sampled_from([4, 5, 9]))}


@SLOW
@given(markers=st.lists(inclined_markers(), min_size=1, max_size=3, unique_by=lambda m: tuple(m["center"])),
       h_fov=apertures, v_fov=apertures)
def test_regions_valid_for_any_inclination(markers, h_fov, v_fov):
    """alpha near 0 (face up), pi/2 (vertical), pi (face down), horizontal markers, markers
    at the optical centres' height, straight above them or far above."""
    sc = make_scenario(markers, h_fov, v_fov)
    check_region(analytic_rna(sc), sc.workspace)
    check_region(exact_rna(sc, resolution=RES, use_cache=False), sc.workspace)


@SLOW
@given(kind=st.sampled_from(["coincident", "collinear-horizontal", "collinear-vertical", "single",
                             "collinear-radial"]),
       n=st.integers(1, 6), at=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(0.0, 3.0)),
       length=st.floats(0.0, 2.0), h_fov=apertures, v_fov=apertures)
def test_regions_valid_for_collinear_and_coincident_points(kind, n, at, length, h_fov, v_fov):
    c = np.array(at)
    t = np.linspace(0.0, 1.0, n)[:, None] * length
    if kind == "coincident":
        pts = np.repeat(c[None], n, axis=0)
    elif kind == "collinear-horizontal":
        pts = c + t * [0.0, 1.0, 0.0]
    elif kind == "collinear-vertical":
        pts = c + t * [0.0, 0.0, 1.0]
    elif kind == "collinear-radial":                  # along the normal: edge-on from the front
        pts = c + t * [1.0, 0.0, 0.0]
    else:
        pts = c[None]
    marker = {"center": list(at), "normal": [1.0, 0.0, 0.0], "size": 0.5, "points": pts.tolist()}
    sc = make_scenario([marker], h_fov, v_fov)
    check_region(analytic_rna(sc), sc.workspace)
    check_region(exact_rna(sc, resolution=RES, use_cache=False), sc.workspace)


@SLOW
@given(yaw=st.floats(-math.pi, math.pi), size=st.floats(0.05, 1.0), h_fov=apertures, v_fov=apertures)
def test_marker_seen_edge_on(yaw, size, h_fov, v_fov):
    """A vertical marker whose plane passes through the workspace: along that line the
    camera sees it edge-on (all points on one image line)."""
    normal = [math.cos(yaw), math.sin(yaw), 0.0]
    sc = make_scenario([{"center": [0.0, 0.0, H_C + size / 2], "normal": normal, "size": size}], h_fov, v_fov)
    for reg in (analytic_rna(sc), exact_rna(sc, resolution=RES, use_cache=False)):
        check_region(reg, sc.workspace)
    in_plane = np.array([[-math.sin(yaw) * r, math.cos(yaw) * r, H_C] for r in (0.5, 1.0, 1.9)])
    check_best_view(sc.camera, sc.feature_points(), in_plane)


@SLOW
@given(distance=st.floats(1e3, 1e6), yaw=st.floats(-math.pi, math.pi), elevation=st.floats(-0.2, 1.5),
       size=st.floats(0.1, 10.0))
def test_markers_very_far_away(distance, yaw, elevation, size):
    """Far away markers: tiny angles, huge coordinates; the marker faces the workspace."""
    centre = distance * unit(yaw, elevation)
    centre[2] = max(centre[2], size)
    normal = -centre / np.linalg.norm(centre)
    sc = make_scenario([{"center": centre.tolist(), "normal": normal.tolist(), "size": size}])
    for reg in (analytic_rna(sc), exact_rna(sc, resolution=RES, use_cache=False)):
        check_region(reg, sc.workspace)
    bv = check_best_view(sc.camera, sc.feature_points(), np.array([[0.0, 0.0, H_C]]))
    assert bv.feasible[0]              # a far marker fits easily (its angle is tiny)


# ------------------------------------------------------------------ RNA covering the workspace
@SLOW
@given(x=st.floats(-1.5, 1.5), y=st.floats(-1.5, 1.5), height=st.floats(20.0, 500.0),
       tilt_max=st.floats(-0.3, 0.3), half=st.floats(0.8, 3.0))
def test_rna_covering_the_workspace_gives_no_path(x, y, height, tilt_max, half):
    """A marker high above a camera that cannot tilt up: nowhere is it in view, RNA is the
    whole workspace and the planner says so instead of searching forever."""
    ws = (-half, -half, half, half)
    marker = {"center": [x, y, height], "normal": [0.0, 0.0, -1.0], "size": 0.5}
    sc = make_scenario([marker], tilt=(-0.3, tilt_max), workspace=ws)
    reg = exact_rna(sc, resolution=max(RES, half / 5), use_cache=False)
    check_region(reg, ws)
    assert reg.contains(np.array([sc.start[:2], sc.goal])).all()
    assert reg.rna.area == pytest.approx(shapely.box(*ws).area, rel=1e-6)
    t0 = time.perf_counter()
    with pytest.raises(NoPathError, match="no free space at all"):
        plan_path(sc, reg)
    assert time.perf_counter() - t0 < 2.0


@st.composite
def blobs(draw):
    """A synthetic RNA: the union of a few discs and boxes, anywhere over the workspace."""
    parts = []
    for _ in range(draw(st.integers(1, 5))):
        cx, cy = draw(st.floats(-2.5, 2.5)), draw(st.floats(-2.5, 2.5))
        r = draw(st.floats(0.01, 3.0))
        parts.append(shapely.Point(cx, cy).buffer(r, quad_segs=draw(st.integers(1, 8)))
                     if draw(st.booleans()) else shapely.box(cx - r, cy - r, cx + r / 3, cy + r))
    return shapely.union_all(parts)


@FAST
@given(rna=blobs(), start=st.tuples(st.floats(-1.9, 1.9), st.floats(-1.9, 1.9)),
       goal=st.tuples(st.floats(-1.9, 1.9), st.floats(-1.9, 1.9)),
       margin=st.sampled_from([0.0, 0.15, 1.0]), radius=st.sampled_from([0.0, 0.3, 1.5]))
def test_planner_finds_a_path_or_says_no(rna, start, goal, margin, radius):
    """Any RNA (touching, covering, splitting the workspace): a finite path from start to
    goal, or NoPathError, in bounded time, never a loop or another exception."""
    sc = make_scenario([{"center": [0.0, 2.5, 1.0], "normal": [0.0, -1.0, 0.0], "size": 0.5}],
                       start=(*start, 0.0), goal=goal)
    clipped = rna.intersection(shapely.box(*WORKSPACE))
    reg = RNARegion(rna=clipped, rnh=clipped, rnv=shapely.Polygon(), workspace=WORKSPACE, method="synthetic")
    t0 = time.perf_counter()
    try:
        result = plan(sc, reg, safety_margin=margin, robot_radius=radius)
    except NoPathError as exc:
        assert str(exc)
    else:
        assert np.all(np.isfinite(result.points)) and len(result.points) >= 1
        np.testing.assert_allclose(result.points[0], start, atol=1e-9)
        np.testing.assert_allclose(result.points[-1], goal, atol=1e-9)
        assert math.isfinite(result.length)
    assert time.perf_counter() - t0 < 5.0


def test_workspace_entirely_rna_synthetic():
    """The simplest covering case, with the analytic-style synthetic region."""
    sc = make_scenario([{"center": [0.0, 2.5, 1.0], "normal": [0.0, -1.0, 0.0], "size": 0.5}])
    box = shapely.box(*WORKSPACE)
    reg = RNARegion(rna=box, rnh=box, rnv=shapely.Polygon(), workspace=WORKSPACE, method="synthetic")
    with pytest.raises(NoPathError, match="no free space at all"):
        plan_path(sc, reg, safety_margin=0.0, robot_radius=0.0)
