"""Planner core: visibility-graph shortest paths, pure pursuit and the pan-tilt tracker."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import shapely

from fovgym import load_scenario
from fovgym.geometry.rna import RNARegion, analytic_rna, exact_rna
from fovgym.geometry.visibility import best_view
from fovgym.planners import (
    FreeSpace,
    NoPathError,
    PanTiltTracker,
    PathConfig,
    PurePursuit,
    path_length,
    plan,
    plan_path,
)
from fovgym.sim.config import WorldConfig

MARGIN = 0.15
RADIUS = 0.3


@pytest.fixture(scope="module")
def paper_sim():
    return load_scenario("paper_sim")


@pytest.fixture(scope="module", params=["exact", "analytic"])
def region(request, paper_sim):
    if request.param == "exact":
        return exact_rna(paper_sim, resolution=0.1)
    return analytic_rna(paper_sim)


def _densify(path: np.ndarray, step: float = 0.01) -> np.ndarray:
    return shapely.get_coordinates(shapely.segmentize(shapely.LineString(path), step))


def _synthetic_region(rna: shapely.Geometry, workspace=(-1.0, -3.0, 5.0, 5.0)) -> RNARegion:
    return RNARegion(rna=rna, rnh=rna, rnv=shapely.Polygon(), workspace=workspace, method="synthetic")


# ------------------------------------------------------------------------------ paths
def test_path_goes_around_rna(paper_sim, region):
    result = plan(paper_sim, region, MARGIN, RADIUS)
    path = result.points
    assert np.allclose(path[0], paper_sim.start[:2])
    assert np.allclose(path[-1], paper_sim.goal)
    assert result.length == pytest.approx(path_length(path))
    assert np.array_equal(plan_path(paper_sim, region, MARGIN, RADIUS), path)

    straight = shapely.LineString([paper_sim.start[:2], paper_sim.goal])
    assert region.rna.intersects(straight), "the straight line should cross RNA in paper_sim"

    # Away from the endpoint connectors the path keeps the safety margin. In paper_sim the
    # goal lies 0.14 m from the exact RNA and 0.2 m inside the analytic one, so the last
    # segment comes in from the goal's nearest free point.
    assert result.start_connector == 0.0
    body = path[:-1] if result.goal_connector > 0 else path
    d = region.signed_distance(_densify(body))
    assert d.min() >= MARGIN - 1e-3
    if region.method == "exact":
        assert not region.rna.intersects(shapely.LineString(path))
        assert 0 < result.goal_connector < MARGIN
    else:
        assert result.goal_connector == pytest.approx(0.2 + MARGIN, abs=0.05)

    xmin, ymin, xmax, ymax = paper_sim.workspace
    assert np.all(path[:, 0] >= xmin + RADIUS - 1e-6) and np.all(path[:, 0] <= xmax - RADIUS + 1e-6)
    assert np.all(path[:, 1] >= ymin + RADIUS - 1e-6) and np.all(path[:, 1] <= ymax - RADIUS + 1e-6)

    # Length: not much longer than the straight line, and shorter than going round the
    # bounding box of the inflated RNA on the start's side.
    assert result.length <= 1.4 * straight.length
    bx0, by0, bx1, by1 = region.rna.buffer(MARGIN).bounds
    detour = np.array([paper_sim.start[:2], (bx1, by0), (bx1, by1), paper_sim.goal])
    assert result.length < path_length(detour)


def test_planning_reaches_the_goal_on_every_shipped_scenario():
    """Every shipped scene plans to its goal on both regions. The time bound only catches a
    hang: it was 0.2 s, which failed at 0.35 s in a CI run with the Ray lane beside it (speed
    targets belong in `fovgym bench`, not in tests)."""
    from fovgym.geometry.scenario import shipped_scenarios
    worst = 0.0
    for name in shipped_scenarios():
        sc = load_scenario(name)
        for reg in (exact_rna(sc, resolution=0.1), analytic_rna(sc)):
            t0 = time.perf_counter()
            path = plan_path(sc, reg)
            worst = max(worst, time.perf_counter() - t0)
            assert np.allclose(path[-1], sc.goal)
    assert worst < 5.0


def test_start_inside_inflation_zone_still_plans(paper_sim):
    region = exact_rna(paper_sim, resolution=0.1)
    # a point 0.07 m outside the exact RNA, on its right-hand side
    boundary = region.rna.exterior
    probe = shapely.Point(3.0, 1.3)
    near = shapely.get_coordinates(shapely.shortest_line(boundary, probe))[0]
    start = near + 0.07 * (np.array([3.0, 1.3]) - near) / np.linalg.norm(np.array([3.0, 1.3]) - near)
    assert 0.0 < region.signed_distance(start[None])[0] < MARGIN
    result = plan(paper_sim, region, MARGIN, RADIUS, start=tuple(start))
    assert np.allclose(result.points[0], start) and np.allclose(result.points[-1], paper_sim.goal)
    assert 0.0 < result.start_connector <= MARGIN + 0.05
    assert any("start" in n for n in result.notes)
    # the first segment leaves the zone and never enters the true RNA
    assert not region.rna.intersects(shapely.LineString(result.points))
    inner = result.points[1:-1] if result.goal_connector > 0 else result.points[1:]
    assert region.signed_distance(_densify(inner)).min() >= MARGIN - 1e-3


def test_goal_enclosed_by_rna_raises():
    sc = load_scenario("paper_sim")
    gx, gy = sc.goal
    ring = shapely.Point(gx, gy).buffer(1.0).difference(shapely.Point(gx, gy).buffer(0.6))
    with pytest.raises(NoPathError, match="goal enclosed"):
        plan_path(sc, _synthetic_region(ring))
    # a pocket too small to hold the free space: the way out crosses RNA
    small = shapely.Point(gx, gy).buffer(0.8).difference(shapely.Point(gx, gy).buffer(0.1))
    with pytest.raises(NoPathError, match="goal enclosed"):
        plan_path(sc, _synthetic_region(small))


def test_start_enclosed_and_disconnected_raise():
    sc = load_scenario("paper_sim")
    sx, sy = sc.start[:2]
    ring = shapely.Point(sx, sy).buffer(0.9).difference(shapely.Point(sx, sy).buffer(0.6))
    with pytest.raises(NoPathError, match="start enclosed"):
        plan_path(sc, _synthetic_region(ring))
    wall = shapely.box(-2.0, 0.0, 6.0, 0.5)     # across the whole workspace
    with pytest.raises(NoPathError, match="disconnected"):
        plan_path(sc, _synthetic_region(wall))
    assert issubclass(NoPathError, RuntimeError)


def test_goal_inside_rna_policy():
    sc = load_scenario("paper_sim")
    blob = shapely.Point(sc.goal).buffer(0.3)
    path = plan_path(sc, _synthetic_region(blob))
    assert np.allclose(path[-1], sc.goal)
    with pytest.raises(NoPathError, match="inside RNA"):
        plan_path(sc, _synthetic_region(blob), settings=PathConfig(allow_endpoints_in_rna=False))


def test_obstacles_are_avoided_with_the_robot_radius():
    data = load_scenario("paper_sim").to_dict()
    data["obstacles"] = [{"center": [2.2, 0.8], "size": [1.2, 0.6], "yaw": 0.3}]
    sc = load_scenario(data)
    region = exact_rna(sc, resolution=0.1)
    path = plan_path(sc, region, MARGIN, RADIUS)
    box = shapely.Polygon(sc.obstacles[0].footprint())
    dense = shapely.points(_densify(path))
    assert shapely.distance(box, dense).min() >= RADIUS - 1e-3
    assert region.signed_distance(_densify(path[:-1])).min() >= MARGIN - 1e-3


def test_no_free_space_at_all():
    sc = load_scenario("paper_sim")
    everything = shapely.box(-2, -4, 6, 6)
    with pytest.raises(NoPathError):
        plan_path(sc, _synthetic_region(everything), settings=PathConfig(allow_endpoints_in_rna=False))


def test_free_space_is_reusable_and_vertex_bounded(paper_sim):
    region = exact_rna(paper_sim, resolution=0.1)
    space = FreeSpace.build(paper_sim, region, MARGIN, RADIUS, PathConfig(max_vertices=24))
    assert space.inflated_rna_vertices <= 24
    a = space.plan(paper_sim.start[:2], paper_sim.goal)
    b = space.plan((4.0, 4.0), (4.0, -2.0))
    assert len(b.points) == 2                       # a clear straight line
    assert np.allclose(a.points[-1], paper_sim.goal)
    assert path_length(np.zeros((1, 2))) == 0.0


# ---------------------------------------------------------------------------- follower
def test_pure_pursuit_follows_a_planned_path(paper_sim):
    region = exact_rna(paper_sim, resolution=0.1)
    path = plan_path(paper_sim, region, MARGIN, RADIUS)
    cfg = WorldConfig()
    follower = PurePursuit(path, cfg.max_linear_speed, cfg.max_yaw_rate, lookahead=0.3, goal_tolerance=0.1)
    x, y, yaw = paper_sim.start
    dt = 1.0 / 10.0
    trace = [(x, y)]
    for _ in range(600):
        v, omega = follower.command(x, y, yaw)
        if follower.done:
            break
        assert 0.0 <= v <= cfg.max_linear_speed + 1e-12
        assert abs(omega) <= cfg.max_yaw_rate + 1e-12
        x += v * math.cos(yaw) * dt
        y += v * math.sin(yaw) * dt
        yaw += omega * dt
        trace.append((x, y))
    assert follower.done
    assert math.hypot(x - paper_sim.goal[0], y - paper_sim.goal[1]) <= 0.1
    assert follower.command(x, y, yaw) == (0.0, 0.0)
    deviation = shapely.distance(shapely.LineString(path), shapely.points(np.array(trace)))
    assert deviation.max() < 0.15
    assert len(trace) * dt < 2.0 * path_length(path) / cfg.max_linear_speed + 5.0


def test_pure_pursuit_turns_in_place_and_slows_near_goal():
    follower = PurePursuit(np.array([[0.0, 0.0], [2.0, 0.0]]), max_speed=1.0, max_yaw_rate=1.5)
    v, omega = follower.command(0.0, 0.0, math.pi)          # facing away from the path
    assert v == 0.0 and abs(omega) == pytest.approx(1.5)
    follower.reset()
    v_far, _ = follower.command(0.5, 0.0, 0.0)
    v_near, _ = follower.command(1.8, 0.0, 0.0)
    assert v_far == pytest.approx(1.0) and 0.0 < v_near < 0.5
    # sharp corner ahead: slower than on a straight
    corner = PurePursuit(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]), 1.0, 1.5)
    v_corner, _ = corner.command(1.6, 0.0, 0.0)
    straight = PurePursuit(np.array([[0.0, 0.0], [4.0, 0.0]]), 1.0, 1.5)
    assert v_corner < straight.command(1.6, 0.0, 0.0)[0]
    with pytest.raises(ValueError, match="max_speed"):
        PurePursuit(np.zeros((2, 2)), 0.0, 1.0)


# ----------------------------------------------------------------------------- tracker
def test_tracker_converges_to_best_view_within_rate_limits(paper_sim):
    cam, pts = paper_sim.camera, paper_sim.feature_points()
    centre = np.array([2.2, -1.8, cam.mount_height])
    best = best_view(cam, pts, centre)
    tracker = PanTiltTracker(cam, pts, max_pan_rate=2.0, max_tilt_rate=2.0)
    assert tracker.target(centre) == pytest.approx((best.pan[0], best.tilt[0]), abs=1e-9)
    pan, tilt, dt = best.pan[0] + math.pi - 0.2, -1.0, 0.1     # far off, across the wrap
    for _ in range(30):
        pan_rate, tilt_rate = tracker.rates(centre, pan, tilt, base_yaw_rate=0.0, dt=dt)
        assert abs(pan_rate) <= 2.0 + 1e-12 and abs(tilt_rate) <= 2.0 + 1e-12
        pan += pan_rate * dt
        tilt += tilt_rate * dt
    err = (pan - best.pan[0] + math.pi) % (2 * math.pi) - math.pi
    assert abs(err) < 1e-9 and tilt == pytest.approx(best.tilt[0], abs=1e-9)


def test_tracker_compensates_base_rotation_and_wraps():
    cam = load_scenario("paper_sim").camera
    tracker = PanTiltTracker(cam, np.zeros((1, 3)), 2.0, 2.0, view=lambda c: (math.pi - 0.05, 0.3))
    # world pan already on target while the base turns at 1 rad/s: the joint counter-rotates
    pan_rate, tilt_rate = tracker.rates(np.zeros(3), math.pi - 0.05, 0.3, base_yaw_rate=1.0, dt=0.1)
    assert pan_rate == pytest.approx(-1.0) and tilt_rate == pytest.approx(0.0)
    # target just left of +pi, head just right of -pi: 0.1 rad the short way (negative)
    tracker.reset()
    pan_rate, _ = tracker.rates(np.zeros(3), -math.pi + 0.05, 0.3, base_yaw_rate=0.0, dt=0.1)
    assert pan_rate == pytest.approx(-1.0)
    pan_rate, tilt_rate = tracker.rates(np.zeros(3), 0.0, -1.0, base_yaw_rate=0.0, dt=0.01)
    assert abs(pan_rate) == pytest.approx(2.0) and tilt_rate == pytest.approx(2.0)
