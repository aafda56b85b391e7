"""Pinhole pan-tilt camera model (fovgym.geometry.camera)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fovgym
from fovgym.geometry.camera import BEHIND_PX, Margins, camera_axes, margins, project, to_camera_frame, visible_fraction
from fovgym.geometry.scenario import CameraConfig

SQUARE = CameraConfig(h_fov=1.13, v_fov=1.13, width=1024, height=1024, mount_height=0.4)
WIDE = CameraConfig(h_fov=1.4, v_fov=0.7, width=640, height=360, mount_height=0.3)
TALL = CameraConfig(h_fov=0.6, v_fov=1.9, width=300, height=800, mount_height=1.0)
CAMERAS = [SQUARE, WIDE, TALL]
CAM_IDS = ["square", "wide", "tall"]

PANS = [-3.0, -1.2, 0.0, 0.7, 2.5]
TILTS = [-1.2, -0.3, 0.0, 0.5, 1.3]


def direction(azimuth, elevation):
    """World unit vector with the given yaw (from +x towards +y) and elevation (up)."""
    return np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                     math.sin(elevation)])


CENTRE = np.array([0.3, -0.7, 0.4])


# ---------------------------------------------------------------------------- intrinsics
@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
def test_intrinsics(cam):
    assert cam.fx == pytest.approx((cam.width / 2) / math.tan(cam.h_fov / 2))
    assert cam.fy == pytest.approx((cam.height / 2) / math.tan(cam.v_fov / 2))
    assert (cam.cx, cam.cy) == (cam.width / 2, cam.height / 2)


def test_camera_axes_are_a_right_handed_frame():
    rng = np.random.default_rng(1)
    pan, tilt = rng.uniform(-4, 4, 50), rng.uniform(-1.5, 1.5, 50)
    right, down, forward = camera_axes(pan, tilt)
    for a in (right, down, forward):
        np.testing.assert_allclose(np.linalg.norm(a, axis=-1), 1.0)
    np.testing.assert_allclose(np.einsum("ij,ij->i", right, down), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", right, forward), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(right, down), forward, atol=1e-12)  # X x Y = Z
    np.testing.assert_allclose(right[:, 2], 0.0, atol=1e-12)  # no roll
    np.testing.assert_allclose(forward, np.stack([direction(p, t) for p, t in zip(pan, tilt)]))


# ---------------------------------------------------------------------------- principal point and edges
@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
@pytest.mark.parametrize("pan", PANS)
@pytest.mark.parametrize("tilt", TILTS)
def test_optical_axis_hits_image_centre(cam, pan, tilt):
    pts = CENTRE + np.outer([0.5, 3.0, 40.0], direction(pan, tilt))
    uv = project(cam, pts, CENTRE, pan, tilt)
    assert uv.shape == (3, 2)
    np.testing.assert_allclose(uv, np.tile([cam.width / 2, cam.height / 2], (3, 1)), atol=1e-7)


@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
@pytest.mark.parametrize("pan", PANS)
def test_horizontal_aperture_edges(cam, pan):
    half = cam.h_fov / 2
    left = CENTRE + 2.0 * direction(pan + half, 0.0)    # counter-clockwise = left
    right = CENTRE + 2.0 * direction(pan - half, 0.0)
    uv = project(cam, np.array([left, right]), CENTRE, pan, 0.0)
    np.testing.assert_allclose(uv[0], [0.0, cam.height / 2], atol=1e-7)
    np.testing.assert_allclose(uv[1], [cam.width, cam.height / 2], atol=1e-7)
    # at tilt 0, u depends on the azimuth only: the same azimuth at other heights stays on the edge
    above = left + [0.0, 0.0, 0.8]
    below = right - [0.0, 0.0, 0.3]
    uv = project(cam, np.array([above, below]), CENTRE, pan, 0.0)
    np.testing.assert_allclose(uv[:, 0], [0.0, cam.width], atol=1e-7)
    assert uv[0, 1] < cam.height / 2 < uv[1, 1]


@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
@pytest.mark.parametrize("pan", PANS)
@pytest.mark.parametrize("tilt", [-0.4, 0.0, 0.3])
def test_vertical_aperture_edges(cam, pan, tilt):
    half = cam.v_fov / 2
    top = CENTRE + 1.5 * direction(pan, tilt + half)
    bottom = CENTRE + 1.5 * direction(pan, tilt - half)
    uv = project(cam, np.array([top, bottom]), CENTRE, pan, tilt)
    np.testing.assert_allclose(uv[0], [cam.width / 2, 0.0], atol=1e-7)
    np.testing.assert_allclose(uv[1], [cam.width / 2, cam.height], atol=1e-7)


@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
def test_edge_points_have_zero_margins(cam):
    pan, tilt = 0.4, 0.0
    pts = CENTRE + np.array([direction(pan + cam.h_fov / 2, 0), direction(pan - cam.h_fov / 2, 0),
                             direction(pan, cam.v_fov / 2), direction(pan, -cam.v_fov / 2)])
    m = margins(cam, project(cam, pts, CENTRE, pan, tilt))
    np.testing.assert_allclose(m, 0.0, atol=1e-7)
    assert visible_fraction(cam, np.round(project(cam, pts, CENTRE, pan, tilt), 6)) == 1.0


# ---------------------------------------------------------------------------- signs
@pytest.mark.parametrize("pan", PANS)
@pytest.mark.parametrize("tilt", [-0.5, 0.0, 0.5])
def test_pan_sign(pan, tilt):
    cam = WIDE
    ccw = CENTRE + 3.0 * direction(pan + 0.1, tilt)   # to the left seen from above
    cw = CENTRE + 3.0 * direction(pan - 0.1, tilt)
    uv = project(cam, np.array([ccw, cw]), CENTRE, pan, tilt)
    assert uv[0, 0] < cam.width / 2 < uv[1, 0]
    # panning the camera to the left (increasing pan) moves a fixed point to the right
    target = CENTRE + 3.0 * direction(pan, tilt)
    u0 = project(cam, target[None], CENTRE, pan, tilt)[0, 0]
    u1 = project(cam, target[None], CENTRE, pan + 0.1, tilt)[0, 0]
    assert u1 > u0


@pytest.mark.parametrize("pan", PANS)
def test_tilt_sign(pan):
    cam = TALL
    target = CENTRE + 3.0 * direction(pan, 0.0)
    v = [project(cam, target[None], CENTRE, pan, t)[0, 1] for t in (-0.3, -0.1, 0.0, 0.1, 0.3)]
    assert v[2] == pytest.approx(cam.height / 2)
    assert np.all(np.diff(v) > 0)  # tilting up moves a fixed point down in the image
    up = CENTRE + 3.0 * direction(pan, 0.2)
    down = CENTRE + 3.0 * direction(pan, -0.2)
    uv = project(cam, np.array([up, down]), CENTRE, pan, 0.0)
    assert uv[0, 1] < cam.height / 2 < uv[1, 1]  # a point above the axis is in the upper half


# ---------------------------------------------------------------------------- non-square image
@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
def test_pinhole_formula(cam):
    # pan 0, tilt 0: camera X = -world y, Y = -world z, Z = world x
    rel = np.array([[2.0, 0.3, 0.2], [1.0, -0.1, -0.4], [5.0, 1.0, 0.0]])
    uv = project(cam, CENTRE + rel, CENTRE, 0.0, 0.0)
    expected = np.stack([cam.width / 2 + cam.fx * (-rel[:, 1]) / rel[:, 0],
                         cam.height / 2 + cam.fy * (-rel[:, 2]) / rel[:, 0]], axis=-1)
    np.testing.assert_allclose(uv, expected)
    np.testing.assert_allclose(to_camera_frame(CENTRE + rel, CENTRE, 0.0, 0.0),
                               np.stack([-rel[:, 1], -rel[:, 2], rel[:, 0]], axis=-1), atol=1e-15)


def test_apertures_are_independent():
    # the same direction is inside WIDE horizontally but outside vertically, and vice versa for TALL
    pt = CENTRE + direction(0.5, 0.5)
    m_wide = margins(WIDE, project(WIDE, pt[None], CENTRE, 0.0, 0.0))
    m_tall = margins(TALL, project(TALL, pt[None], CENTRE, 0.0, 0.0))
    assert m_wide.left > 0 and m_wide.top < 0
    assert m_tall.left < 0 and m_tall.top > 0


# ---------------------------------------------------------------------------- behind the camera
@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
@pytest.mark.parametrize("pan", [0.0, 1.0, -2.0])
@pytest.mark.parametrize("tilt", [-0.5, 0.0, 1.0])
def test_points_behind_camera(cam, pan, tilt):
    fwd = direction(pan, tilt)
    inside = CENTRE + 2.0 * fwd
    behind = CENTRE - 2.0 * fwd
    grazing = CENTRE + camera_axes(pan, tilt)[0]           # in the camera plane (Z = 0)
    at_centre = CENTRE.copy()                               # depth exactly 0
    for pts in ([behind], [inside, behind], [grazing, inside], [at_centre], [behind, grazing, at_centre]):
        pts = np.array(pts)
        uv = project(cam, pts, CENTRE, pan, tilt)
        assert np.all(np.isfinite(uv))
        m = margins(cam, uv)
        for value in m:
            assert np.isfinite(value) and value < -1e5
        assert m.smallest() < -1e5
        assert visible_fraction(cam, uv) < 1.0
    uv = project(cam, np.array([behind]), CENTRE, pan, tilt)
    np.testing.assert_array_equal(uv, [[BEHIND_PX, BEHIND_PX]])
    assert visible_fraction(cam, uv) == 0.0


def test_far_off_point_in_front_keeps_right_margin():
    # regression: a point in front but far off to the left was treated as behind the camera,
    # so right = W - max u came out about -1e6 instead of W - (max u).
    uv = np.array([[-6.0e5, 100.0], [500.0, 200.0]])
    m = margins(SQUARE, uv)
    assert m.left == -6.0e5
    assert m.right == SQUARE.width - 500.0
    assert m.top == 100.0 and m.bottom == SQUARE.height - 200.0


# ---------------------------------------------------------------------------- batching
@pytest.mark.parametrize("cam", CAMERAS, ids=CAM_IDS)
def test_batched_poses_equal_loop(cam):
    rng = np.random.default_rng(7)
    pts = rng.uniform([-2, -2, 0], [2, 2, 2], (6, 3))
    M = 11
    centres = np.column_stack([rng.uniform(-3, 3, (M, 2)), np.full(M, cam.mount_height)])
    pan, tilt = rng.uniform(-math.pi, math.pi, M), rng.uniform(-1.2, 1.2, M)
    uv = project(cam, pts, centres, pan, tilt)
    assert uv.shape == (M, 6, 2)
    m = margins(cam, uv)
    vf = visible_fraction(cam, uv)
    assert all(a.shape == (M,) for a in m) and vf.shape == (M,)
    for k in range(M):
        single = project(cam, pts, centres[k], pan[k], tilt[k])
        np.testing.assert_allclose(uv[k], single, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(np.array(m)[:, k], margins(cam, single), rtol=1e-12, atol=1e-9)
        assert vf[k] == visible_fraction(cam, single)
    # one centre, many pans/tilts; many centres, one pan/tilt
    many_angles = project(cam, pts, centres[0], pan, tilt)
    many_centres = project(cam, pts, centres, pan[0], tilt[0])
    assert many_angles.shape == many_centres.shape == (M, 6, 2)
    for k in range(M):
        np.testing.assert_allclose(many_angles[k], project(cam, pts, centres[0], pan[k], tilt[k]), atol=1e-9)
        np.testing.assert_allclose(many_centres[k], project(cam, pts, centres[k], pan[0], tilt[0]), atol=1e-9)


# ---------------------------------------------------------------------------- margins and visible fraction
def test_margins_definitions():
    rng = np.random.default_rng(3)
    for cam in CAMERAS:
        uv = rng.uniform(-200, 1200, (5, 8, 2))
        m = margins(cam, uv)
        assert isinstance(m, Margins)
        np.testing.assert_array_equal(m.left, uv[..., 0].min(-1))
        np.testing.assert_array_equal(m.right, cam.width - uv[..., 0].max(-1))
        np.testing.assert_array_equal(m.top, uv[..., 1].min(-1))
        np.testing.assert_array_equal(m.bottom, cam.height - uv[..., 1].max(-1))
        np.testing.assert_array_equal(m.smallest(), np.min(np.array(m), axis=0))
        # all four >= 0 iff every point is in the image
        all_in = np.all((uv[..., 0] >= 0) & (uv[..., 0] <= cam.width)
                        & (uv[..., 1] >= 0) & (uv[..., 1] <= cam.height), axis=-1)
        np.testing.assert_array_equal(m.smallest() >= 0, all_in)
        np.testing.assert_array_equal(visible_fraction(cam, uv) == 1.0, all_in)


def test_margins_known_values():
    cam = WIDE  # 640 x 360
    uv = np.array([[10.0, 20.0], [600.0, 30.0], [320.0, 350.0]])
    m = margins(cam, uv)
    assert (m.left, m.right, m.top, m.bottom) == (10.0, 40.0, 20.0, 10.0)
    left, right, top, bottom = m  # unpacks as in the README
    assert m.smallest() == 10.0


def test_visible_fraction():
    cam = WIDE
    uv = np.array([[10.0, 20.0], [640.0, 360.0], [0.0, 0.0], [-0.1, 100.0], [100.0, 361.0],
                   [BEHIND_PX, BEHIND_PX], [320.0, 180.0], [700.0, 100.0]])
    assert visible_fraction(cam, uv) == pytest.approx(4 / 8)  # edges count as inside
    batch = np.stack([uv[:4], uv[4:]])
    np.testing.assert_allclose(visible_fraction(cam, batch), [3 / 4, 1 / 4])


def test_project_shipped_scenario():
    sc = fovgym.load_scenario("paper_sim")
    pts = sc.feature_points()
    x, y, _ = sc.start
    centre = np.array([x, y, sc.camera.mount_height])
    aim = pts.mean(axis=0) - centre
    pan = math.atan2(aim[1], aim[0])
    tilt = math.atan2(aim[2], math.hypot(aim[0], aim[1]))
    uv = project(sc.camera, pts, centre, pan, tilt)
    assert uv.shape == (len(pts), 2)
    left, right, top, bottom = margins(sc.camera, uv)
    assert np.isfinite([left, right, top, bottom]).all()


# ---------------------------------------------------------------------------- inscribed angle (paper eq. 15-16)
def chord_setup(rng):
    """A random chord AB in the plane, the circle on which AB subtends theta, and its side."""
    length, theta = rng.uniform(0.1, 5.0), rng.uniform(0.05, math.pi / 2 - 0.05)
    r = length / (2 * math.sin(theta))                 # eq. 15
    d = length / (2 * math.tan(theta))                 # eq. 16
    mid, phi = rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)
    t = np.array([math.cos(phi), math.sin(phi)])       # along the chord
    n = np.array([-t[1], t[0]])                        # towards the viewing side
    a, b = mid - (length / 2) * t, mid + (length / 2) * t
    o = mid + d * n                                    # centre on the same side as the viewer
    return length, theta, r, d, a, b, o, t, n


def on_major_arc(rng, r, d, o, t, n, length):
    """A random point of the circle on the viewing side of the chord."""
    # angles (in the (t, n) frame about o) of the chord ends
    alpha_b = math.atan2(-d, length / 2)
    alpha_a = math.atan2(-d, -length / 2) + 2 * math.pi
    alpha = alpha_b + rng.uniform(0.01, 0.99) * (alpha_a - alpha_b)
    return o + r * (math.cos(alpha) * t + math.sin(alpha) * n)


def angle_at(p, a, b):
    va, vb = a - p, b - p
    return math.atan2(abs(va[0] * vb[1] - va[1] * vb[0]), va @ vb)


def test_inscribed_angle_numerically():
    rng = np.random.default_rng(15)
    for _ in range(300):
        length, theta, r, d, a, b, o, t, n = chord_setup(rng)
        assert np.linalg.norm(a - o) == pytest.approx(r) and np.linalg.norm(b - o) == pytest.approx(r)
        assert r - d > 0  # the far side of the circle lies beyond the chord
        for _ in range(5):
            p = on_major_arc(rng, r, d, o, t, n, length)
            assert (p - (a + b) / 2) @ n > 0
            assert angle_at(p, a, b) == pytest.approx(theta, abs=1e-9)
        # inside the circle (on the viewing side) the chord looks larger, outside smaller
        p, mid = on_major_arc(rng, r, d, o, t, n, length), (a + b) / 2
        assert angle_at((p + mid) / 2, a, b) > theta        # strictly inside the disc
        outer = o + 1.3 * (p - o)
        if (outer - mid) @ n > 0:
            assert angle_at(outer, a, b) < theta


@pytest.mark.parametrize("seed", range(5))
def test_inscribed_angle_through_the_camera(seed):
    """From a point of the circle, a camera with h_fov = theta at tilt 0 fits the chord exactly."""
    rng = np.random.default_rng(seed)
    for _ in range(40):
        length, theta, r, d, a, b, o, t, n = chord_setup(rng)
        cam = CameraConfig(h_fov=theta, v_fov=1.0, width=800, height=600, mount_height=0.4)
        p = on_major_arc(rng, r, d, o, t, n, length)
        centre = np.array([p[0], p[1], cam.mount_height])
        ua, ub = (a - p) / np.linalg.norm(a - p), (b - p) / np.linalg.norm(b - p)
        bis = ua + ub
        pan = math.atan2(bis[1], bis[0])
        # the chord's ends at any heights: at tilt 0 only the azimuth matters for u
        pts = np.array([[a[0], a[1], rng.uniform(0.0, 2.0)], [b[0], b[1], rng.uniform(0.0, 2.0)]])
        uv = project(cam, pts, centre, pan, 0.0)
        np.testing.assert_allclose(sorted(uv[:, 0]), [0.0, cam.width], atol=1e-6)
        m = margins(cam, uv)
        assert abs(m.left) < 1e-6 and abs(m.right) < 1e-6


# ---------------------------------------------------------------------------- property
finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite)


@settings(max_examples=300, deadline=None)
@given(points=st.lists(vec3, min_size=1, max_size=6), centre=vec3,
       pan=st.floats(-10, 10), tilt=st.floats(-math.pi / 2, math.pi / 2),
       h_fov=st.floats(1e-3, math.pi - 1e-3), v_fov=st.floats(1e-3, math.pi - 1e-3),
       width=st.integers(1, 4096), height=st.integers(1, 4096), include_centre=st.booleans())
def test_project_is_always_finite(points, centre, pan, tilt, h_fov, v_fov, width, height, include_centre):
    cam = CameraConfig(h_fov=h_fov, v_fov=v_fov, width=width, height=height, mount_height=0.4)
    pts = np.array(points + ([centre] if include_centre else []), dtype=float)
    uv = project(cam, pts, np.array(centre), pan, tilt)
    assert uv.shape == (len(pts), 2)
    assert np.all(np.isfinite(uv))
    m = margins(cam, uv)
    assert np.all(np.isfinite(np.array(m)))
    vf = visible_fraction(cam, uv)
    assert 0.0 <= vf <= 1.0
    # in view according to the margins iff every point counts as visible
    assert (m.smallest() >= 0) == (vf == 1.0)
