"""best_view against a dense brute-force search, and its edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fovgym.geometry.camera import margins, project
from fovgym.geometry.scenario import CameraConfig
from fovgym.geometry.visibility import VERY_NEGATIVE_PX, best_view
from fovgym.testing.brute_force import brute_force_margin


def random_case(rng: np.random.Generator) -> tuple[CameraConfig, np.ndarray, np.ndarray]:
    kind = rng.integers(3)
    if kind == 0:
        limits = (-math.pi / 2, math.pi / 2)
    elif kind == 1:
        low = rng.uniform(-1.3, 1.0)
        limits = (low, low + rng.uniform(0.02, 0.5))       # the optimum often sits at a limit
    else:
        half = rng.uniform(0.2, 1.4)
        limits = (-half, half)
    cam = CameraConfig(h_fov=rng.uniform(0.4, 2.4), v_fov=rng.uniform(0.4, 2.4),
                     width=int(rng.integers(64, 2048)), height=int(rng.integers(64, 2048)),
                     mount_height=0.4, tilt_limits=limits)
    centre = np.array([0.0, 0.0, 0.4])
    n = int(rng.integers(3, 11))
    distance = rng.choice([rng.uniform(0.3, 1.5), rng.uniform(1.5, 6.0), rng.uniform(6.0, 30.0)])
    direction = rng.uniform(-math.pi, math.pi)
    spread = rng.uniform(0.05, 1.0) * distance
    cloud_centre = centre + np.array([distance * math.cos(direction), distance * math.sin(direction),
                                      rng.uniform(-0.4, 2.5)])
    points = cloud_centre + rng.uniform(-spread, spread, size=(n, 3)) * np.array([1.0, 1.0, 0.6])
    if rng.random() < 0.15:                                   # a point straight above the camera
        points[0] = centre + np.array([0.0, 0.0, rng.uniform(0.3, 3.0)])
    return cam, points, centre


CASES = 220


@pytest.fixture(scope="module")
def random_results():
    rng = np.random.default_rng(20261213)
    out = []
    for _ in range(CASES):
        cam, points, centre = random_case(rng)
        bv = best_view(cam, points, centre[None])
        out.append((cam, points, centre, bv, brute_force_margin(cam, points, centre)))
    return out


def test_best_view_matches_brute_force_within_half_pixel(random_results):
    compared = 0
    at_limit = 0
    for cam, points, _centre, bv, brute in random_results:
        if brute < -max(cam.width, cam.height):
            continue            # hopeless views: the margin is then only a (valid) lower bound
        compared += 1
        assert bv.margin[0] >= brute - 0.5, (cam, points, bv, brute)
        lo, hi = cam.tilt_limits
        at_limit += bool(min(abs(bv.tilt[0] - lo), abs(bv.tilt[0] - hi)) < 1e-4)
    assert compared >= 190
    assert at_limit >= 20, "the random cases must exercise optima at a tilt limit"


def test_best_view_margin_is_achieved_at_the_returned_pose(random_results):
    for cam, points, centre, bv, _ in random_results:
        lo, hi = cam.tilt_limits
        assert lo - 1e-12 <= bv.tilt[0] <= hi + 1e-12
        achieved = margins(cam, project(cam, points, centre, bv.pan[0], bv.tilt[0])).smallest()
        assert bv.margin[0] == pytest.approx(max(achieved, VERY_NEGATIVE_PX), abs=1e-6)
        assert np.isfinite(bv.margin[0]) and np.isfinite(bv.pan[0]) and np.isfinite(bv.tilt[0])


def test_vectorised_over_centres_equals_one_by_one():
    cam = CameraConfig(1.13, 1.13, 1024, 1024, 0.4)
    points = np.array([[0.0, 2.0, 1.0], [0.0, 2.25, 1.25], [0.0, 1.75, 0.75], [0.0, -0.5, 1.0]])
    rng = np.random.default_rng(1)
    centres = np.c_[rng.uniform(0.5, 5, 30), rng.uniform(-3, 5, 30), np.full(30, 0.4)]
    together = best_view(cam, points, centres)
    for i, c in enumerate(centres):
        alone = best_view(cam, points, c)
        # each centre is solved on its own: the same pose whatever the batch
        assert (alone.pan[0], alone.tilt[0]) == (together.pan[i], together.tilt[i])
        assert alone.margin[0] == pytest.approx(together.margin[i], abs=1e-9)


def test_symmetric_target_straight_ahead_is_centred():
    cam = CameraConfig(1.0, 0.8, 640, 480, 0.5)
    points = np.array([[3.0, -0.2, 0.3], [3.0, 0.2, 0.3], [3.0, -0.2, 0.7], [3.0, 0.2, 0.7]])
    bv = best_view(cam, points, np.array([0.0, 0.0, 0.5]))
    assert bv.pan[0] == pytest.approx(0.0, abs=1e-4)
    assert bv.tilt[0] == pytest.approx(0.0, abs=1e-5)
    assert bv.feasible[0]


def test_target_too_wide_is_infeasible():
    cam = CameraConfig(0.5, 0.5, 640, 480, 0.5)
    points = np.array([[1.0, -2.0, 0.5], [1.0, 2.0, 0.5]])
    bv = best_view(cam, points, np.array([0.0, 0.0, 0.5]))
    assert not bv.feasible[0] and bv.margin[0] < 0


def test_points_around_the_camera_give_a_very_negative_finite_margin():
    cam = CameraConfig(1.0, 1.0, 100, 100, 0.5)
    points = np.array([[1.0, 0, 0.5], [-1.0, 0, 0.5], [0, 1.0, 0.5], [0, -1.0, 0.5]])
    bv = best_view(cam, points, np.array([0.0, 0.0, 0.5]))
    assert np.isfinite(bv.margin[0]) and bv.margin[0] <= -1e5


def test_point_straight_above_needs_the_tilt():
    cam = CameraConfig(1.0, 1.0, 100, 100, 0.5)
    bv = best_view(cam, np.array([[0.0, 0.0, 2.0]]), np.array([0.0, 0.0, 0.5]))
    assert bv.tilt[0] == pytest.approx(math.pi / 2, abs=1e-4)
    assert bv.margin[0] == pytest.approx(50.0, abs=0.5)


def test_bad_input_is_rejected_with_the_argument_name():
    cam = CameraConfig(1.0, 1.0, 100, 100, 0.5)
    with pytest.raises(ValueError, match="points"):
        best_view(cam, np.zeros((0, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        best_view(cam, np.array([[np.nan, 0, 0]]), np.zeros(3))


def test_two_close_optima_in_one_scan_bracket():
    # A point almost straight above the camera makes the best margin over the pan
    # two-peaked within one scan step (found by review); the smaller peak is 0.7 px lower.
    cam = CameraConfig(h_fov=1.0484032861064194, v_fov=1.5565196580308305, width=412, height=3044,
                     mount_height=0.4)
    centre = np.array([-1.9006653676979224, 1.8696074856100253, 0.4])
    grid = np.array([[x, y, z] for z in (0.566, 1.045, 1.523) for x, y in
                     ((1.947, 1.837), (1.573, 1.539), (2.304, 2.158))])
    points = np.vstack([[centre[0], centre[1], 0.7605467398262199], grid])
    bv = best_view(cam, points, centre)
    assert bv.margin[0] >= brute_force_margin(cam, points, centre) - 0.5


def _dense_tilt_optimum(cam: CameraConfig, points: np.ndarray, centre: np.ndarray, pan: float) -> float:
    """The best smallest margin over the tilt at one pan: 4,001 tilts, then 4 zooms."""
    lo, hi = cam.tilt_limits
    best, at, half = -np.inf, 0.5 * (lo + hi), 0.5 * (hi - lo)
    for count in (4001, 201, 201, 201, 201):
        tilts = np.clip(np.linspace(at - half, at + half, count), lo, hi)
        uv = project(cam, points, np.repeat(centre[None], count, 0), np.full(count, pan), tilts)
        values = margins(cam, uv).smallest()
        j = int(np.argmax(values))
        best, at, half = max(best, float(values[j])), tilts[j], 4 * half / (count - 1)
    return best


def test_certified_tilts_match_a_dense_tilt_search():
    # the compiled tilt solve (Newton-polished and certified; cold, warm-started and from
    # a neighbouring pan's terms) against a dense search over the tilt at the same pan
    from fovgym.geometry import view_kernel as vk
    from fovgym.geometry.visibility import hull_vertices

    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(40):
        cam, points, centre = random_case(rng)
        rel = hull_vertices(points) - centre
        x, y, z = (np.ascontiguousarray(rel[:, k]) for k in range(3))
        f, lat = np.empty(len(x)), np.empty(len(x))
        c4 = np.array([cam.cx, cam.cy, cam.fx, cam.fy])
        limits = np.array(cam.tilt_limits, dtype=float)
        lo, hi = cam.tilt_limits
        for pan in rng.uniform(-math.pi, math.pi, 4):
            eta_lo, eta_hi = vk._set_pan(x, y, z, pan, f, lat)
            reference = _dense_tilt_optimum(cam, points, centre, pan)
            cold = vk._solve_tilt(f, z, lat, eta_lo, eta_hi, c4, limits, 8, False, 0.0, 0.0, True)
            warm = vk._solve_tilt(f, z, lat, eta_lo, eta_hi, c4, limits, 8, True,
                                  cold[0] + rng.normal(0, 0.01), 0.02, True)
            # the terms certified at this pan, reused at a pan 1e-3 rad away
            eta_lo2, eta_hi2 = vk._set_pan(x, y, z, pan + 1e-3, f, lat)
            hinted = vk._solve_tilt_hinted(f, z, lat, eta_lo2, eta_hi2, c4, limits, cold[0], 0.01, *cold[2:],
                                           8, True, True)
            reference2 = _dense_tilt_optimum(cam, points, centre, pan + 1e-3)
            for (tau, value, *_), ref in ((cold, reference), (warm, reference), (hinted, reference2)):
                assert lo - 1e-12 <= tau <= hi + 1e-12
                if ref > -max(cam.width, cam.height):
                    checked += 1
                    # optimal, and the true margin at tau (never above the optimum)
                    assert ref - 1e-2 - 1e-6 * abs(ref) <= value <= ref + 0.05, (cam, points, pan, value, ref)
    assert checked >= 150
