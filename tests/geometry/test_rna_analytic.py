"""The paper's analytic RNA (fovgym.geometry.rna.analytic): shapes, cases, degenerate input,
and agreement with a brute-force pan/tilt search where the answer is clear."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

import fovgym
from fovgym.geometry.camera import margins, project
from fovgym.geometry.rna.analytic import (
    analytic_rna,
    box_frame,
    circle_parameters,
    constraint_box,
    mean_normal,
    rnh_vertices,
    section_interval,
    sv_profile,
)

# these tests build scenarios with a start or goal inside RNA on purpose: their ScenarioWarning is expected
pytestmark = pytest.mark.filterwarnings("ignore::fovgym.geometry.scenario.ScenarioWarning")

H_C = 0.4
THETA = 1.13


def scenario(markers, h_fov=THETA, v_fov=THETA, workspace=(-2.0, -2.0, 3.0, 2.0)):
    """A scenario with the given marker dicts and a camera at H_C."""
    xmin, ymin, xmax, ymax = workspace
    return fovgym.load_scenario({
        "name": "test",
        "camera": {"h_fov": h_fov, "v_fov": v_fov, "width": 1024, "height": 1024, "mount_height": H_C},
        "markers": markers,
        "start": [xmax - 0.1, ymin + 0.1, 0.0], "goal": [xmax - 0.1, ymax - 0.1],
        "workspace": list(workspace)})


def marker(center, normal=(1.0, 0.0, 0.0), size=0.5, points=5):
    return {"center": list(center), "normal": list(normal), "size": size, "points": points}


def brute_feasible(camera, points, xy, pans=181, tilts=121) -> bool:
    """True if some pan/tilt on a dense grid keeps every point in the image, from the
    optical centre above ``xy`` (world, m). Pans within +-pi/2 of the points' mean azimuth."""
    centre = np.array([xy[0], xy[1], camera.mount_height])
    rel = points - centre
    azimuth = math.atan2(rel[:, 1].mean(), rel[:, 0].mean())
    pan, tilt = np.meshgrid(azimuth + np.linspace(-math.pi / 2, math.pi / 2, pans),
                            np.linspace(*camera.tilt_limits, tilts))
    pan, tilt = pan.ravel(), tilt.ravel()
    uv = project(camera, points, np.broadcast_to(centre, (len(pan), 3)), pan, tilt)
    return bool(np.any(margins(camera, uv).smallest() >= 0.0))


def assert_clean(geom) -> None:
    assert geom.is_valid
    assert geom.geom_type in ("Polygon", "MultiPolygon")
    assert np.all(np.isfinite(shapely.get_coordinates(geom)))


def test_method_and_regions_are_valid():
    reg = analytic_rna(scenario([marker((0.0, 0.0, H_C))]))
    assert reg.method == "analytic"
    for geom in (reg.rna, reg.rnh, reg.rnv):
        assert_clean(geom)
    assert reg.rna.area == pytest.approx(shapely.union(reg.rnh, reg.rnv).area)
    assert "total" in reg.timings


@pytest.mark.parametrize("normal, centre_z", [((1.0, 0.0, 1.0), 0.6),     # acute: leans back
                                              ((1.0, 0.0, 0.5), 0.8),
                                              ((1.0, 0.0, -1.0), 0.6),    # obtuse: leans forward
                                              ((1.0, 0.0, -0.18), 0.5)])
def test_acute_and_obtuse_give_valid_non_empty_regions(normal, centre_z):
    sc = scenario([marker((0.0, 0.0, centre_z), normal)])
    reg = analytic_rna(sc)
    assert_clean(reg.rna)
    assert reg.rna.area > 0.05
    alpha = sc.markers[0].inclination
    assert (alpha < math.pi / 2) == (normal[2] > 0)


@pytest.mark.parametrize("alpha", [0.6, 1.2, math.pi / 2, 2.0, 2.6])
def test_rnh_vertices_follow_eq_17_to_22(alpha):
    normal = np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    sc = scenario([marker((0.0, 0.0, 0.7), normal)])
    frame = box_frame(mean_normal(sc.markers))
    box = constraint_box(sc.feature_points(), frame)
    circle = circle_parameters(box.width, THETA)
    v = rnh_vertices(box, frame, circle, H_C)
    assert frame.alpha == pytest.approx(alpha)
    assert v.a == pytest.approx(circle.r / math.sin(alpha))
    assert v.b == pytest.approx(circle.r)
    assert v.c == pytest.approx(circle.d / math.sin(alpha))
    assert np.linalg.norm(v.h2 - v.h1) == pytest.approx(2 * circle.r)
    assert np.linalg.norm(v.h4 - v.h1) == pytest.approx(v.c)
    # H1 H2 lies on the trace of the marker plane in Plane H: zero depth along bh0.
    h1_world = box.centre[:2] + v.h1[0] * frame.bh1[:2] + v.h1[1] * frame.t1[:2]
    assert (np.append(h1_world, H_C) - box.centre) @ frame.bh0 == pytest.approx(0.0, abs=1e-12)


def test_vertical_marker_at_camera_height_rnh_is_the_disc_segment():
    sc = scenario([marker((0.0, 0.0, H_C))])
    reg = analytic_rna(sc)
    half = 0.25
    r, d = 2 * half / (2 * math.sin(THETA)), 2 * half / (2 * math.tan(THETA))
    segment = Point(d, 0.0).buffer(r, 256).intersection(shapely.box(0.0, -5.0, 5.0, 5.0))
    # the chord of length 0.5 subtends more than theta inside the segment
    assert reg.rnh.contains(Point(0.5 * (d + r), 0.0))
    assert reg.rnh.contains(Point(d, 0.9 * r))
    assert not reg.rnh.contains(Point(d + r + 0.03, 0.0))
    assert not reg.rnh.contains(Point(d, r + 0.03))
    assert not reg.rnh.contains(Point(-0.05, 0.0))              # behind the marker
    # the extension (rectangle + half disc) is slightly larger and nearly equal
    assert segment.difference(reg.rnh).area < 1e-3 * segment.area
    assert reg.rnh.area < 1.1 * segment.area


def test_rna_agrees_with_brute_force_where_the_answer_is_clear():
    sc = scenario([marker((0.0, 0.0, H_C))])
    reg = analytic_rna(sc)
    cam, pts = sc.camera, sc.feature_points()
    near, far = (0.15, 0.0), (2.0, 0.5)
    assert not brute_feasible(cam, pts, near)
    assert brute_feasible(cam, pts, far)
    assert reg.contains(np.array([near, far])).tolist() == [True, False]


def test_two_markers_rnh_agrees_with_brute_force():
    sc = scenario([marker((0.0, -0.5, 0.9)), marker((0.0, 1.0, 0.9))], workspace=(-1.0, -3.0, 5.0, 3.0))
    reg = analytic_rna(sc)
    cam, pts = sc.camera, sc.feature_points()
    inside, outside = (0.6, 0.25), (3.5, 0.25)
    assert not brute_feasible(cam, pts, inside)
    assert brute_feasible(cam, pts, outside)
    assert reg.contains(np.array([inside, outside])).tolist() == [True, False]


@pytest.mark.parametrize("centre", [(50.0, 0.0, 1.0), (0.0, 0.0, 40.0)])
def test_marker_far_away_gives_empty_rna(centre):
    reg = analytic_rna(scenario([marker(centre)]))
    assert reg.rna.is_empty and reg.rnh.is_empty and reg.rnv.is_empty
    assert_clean(reg.rna)


@pytest.mark.parametrize("offset, expect_rnv", [(0.0, True), (0.2, True), (1.5, False), (-0.35, False)])
def test_rnv_exists_only_where_plane_h_meets_s_v(offset, expect_rnv):
    size = 0.5 if offset > -0.3 else 0.1
    reg = analytic_rna(scenario([marker((0.0, 0.0, max(H_C + offset, 0.05)), size=size)]))
    assert (not reg.rnv.is_empty) == expect_rnv
    assert_clean(reg.rnv)


def test_section_interval_table_of_cases():
    sc = scenario([marker((0.0, 0.0, 1.0), normal=(1.0, 0.0, -0.6))])     # obtuse
    frame = box_frame(mean_normal(sc.markers))
    circle = circle_parameters(constraint_box(sc.feature_points(), frame).height, THETA)
    profile = sv_profile(frame, circle)
    top, bottom = profile[:, 1].max(), profile[:, 1].min()
    assert section_interval(profile, top + 1e-6) is None                  # Plane H above S_v
    assert section_interval(profile, bottom - 1e-6) is None               # Plane H below S_v
    for z in np.linspace(bottom + 1e-6, top - 1e-6, 9):                   # through it
        lo, hi = section_interval(profile, z)
        assert np.isfinite(lo) and np.isfinite(hi) and lo <= hi


@pytest.mark.parametrize("markers", [
    [marker((0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0))],                   # alpha = 0, on the ground
    [marker((0.0, 0.0, H_C), normal=(0.0, 0.0, 1.0))],                   # alpha = 0, in Plane H
    [marker((0.0, 0.0, 0.6), normal=(0.0, 0.0, -1.0))],                  # alpha = pi, just above
    [marker((0.0, 0.0, 2.0), normal=(0.0, 0.0, -1.0))],                  # straight above the plane
    [marker((0.0, 0.0, 0.5), normal=(1e-9, 0.0, 1.0))],                  # alpha near 0
    [marker((0.0, 0.0, 0.5), normal=(1e-9, 0.0, -1.0))],                 # alpha near pi
    [marker((0.0, 0.0, H_C), size=1e-9)],                                # a point-sized marker
    [marker((0.0, 0.0, H_C)), marker((0.0, 1.0, H_C), normal=(-1.0, 0.0, 0.0))],  # normals cancel
])
@pytest.mark.parametrize("aperture", [THETA, 3.0, 0.05])
def test_degenerate_input_gives_valid_finite_geometry(markers, aperture):
    reg = analytic_rna(scenario(markers, h_fov=aperture, v_fov=aperture))
    for geom in (reg.rna, reg.rnh, reg.rnv):
        assert_clean(geom)
        assert geom.is_empty or shapely.box(*reg.workspace).buffer(1e-9).contains(geom)


def test_wide_aperture_uses_the_minor_segment():
    """For theta > pi/2 the chord subtends more than theta only in the minor segment."""
    theta = 2.0
    reg = analytic_rna(scenario([marker((0.0, 0.0, H_C))], h_fov=theta, v_fov=theta))
    apex = 0.5 / (2 * math.tan(theta / 2))
    assert reg.rnh.bounds[2] == pytest.approx(apex, rel=1e-3)
    assert reg.rnh.bounds[3] == pytest.approx(0.25, rel=1e-3)
