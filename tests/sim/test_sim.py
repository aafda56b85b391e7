"""Tests of the PyBullet world (fovgym.sim): camera images against the pinhole model,
robot motion, joint limits, collisions and client lifetime."""

from __future__ import annotations

import math
import resource

import numpy as np
import pybullet as p
import pytest
from scipy import ndimage

import fovgym
from fovgym.geometry.camera import project
from fovgym.sim import World, WorldConfig
from fovgym.sim.markers import DOT_RADIUS

RENDER_WIDTH = 256
MAX_PX_ERROR = 2.0


@pytest.fixture(scope="module", autouse=True)
def _private_cache(tmp_path_factory):
    """Generated URDFs and textures go to a temporary cache, not ~/.cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FOVGYM_CACHE", str(tmp_path_factory.mktemp("fovgym-cache")))
        yield


@pytest.fixture(scope="module")
def scenario():
    return fovgym.load_scenario("paper_sim")


@pytest.fixture()
def world(scenario):
    w = World(scenario)
    yield w
    w.close()


def _scenario_dict(**changes):
    d = fovgym.load_scenario("paper_sim").to_dict()
    d.update(changes)
    return d


def _detect_dots(img: np.ndarray) -> np.ndarray:
    """(K, 2) centroids (u, v), px, of the saturated red blobs not touching the border."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    mask = (r > 90) & (g < 0.35 * r) & (b < 0.35 * r)
    labels, n = ndimage.label(mask)
    h, w = mask.shape
    dots = []
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl[0].start == 0 or sl[1].start == 0 or sl[0].stop == h or sl[1].stop == w:
            continue
        row, col = ndimage.center_of_mass(labels == k)
        dots.append((col + 0.5, row + 0.5))   # pixel col spans u in [col, col + 1)
    return np.array(dots).reshape(-1, 2)


def _resolvable(sc, centre: np.ndarray, focal: float) -> np.ndarray:
    """(N,) bool: the feature point's dot faces the camera and is >= 1 px across its minor axis."""
    out = []
    for m in sc.markers:
        pts = m.feature_points()
        ray = centre - pts
        dist = np.linalg.norm(ray, axis=1)
        cos = ray @ m.normal / dist
        out.append((cos > 0) & (DOT_RADIUS * m.size * focal / dist * cos >= 1.0))
    return np.concatenate(out)


def _aim(x, y, target, du=0.0, dv=0.0):
    """Pan and tilt, rad, that look from (x, y) at ``target`` offset by (du, dv) rad."""
    d = np.asarray(target) - np.array([x, y, 0.4])
    return math.atan2(d[1], d[0]) + du, math.atan2(d[2], math.hypot(d[0], d[1])) + dv


# (x, y, yaw, marker, pan offset, tilt offset): positions, headings, pans and tilts all differ
RENDER_POSES = [
    (2.0, 1.0, 3.0, 0, 0.0, 0.0),
    (3.0, -0.5, 2.0, 0, 0.25, -0.1),
    (1.5, 0.6, 0.5, 1, -0.2, 0.15),
    (2.5, 2.5, -2.0, 1, 0.1, 0.1),
    (1.2, -1.5, 1.0, 0, -0.3, -0.2),
    (4.0, 3.0, -1.0, 0, 0.0, 0.2),
]


@pytest.mark.parametrize("layout", ["paper_sim", "asymmetric"])
def test_rendered_dots_match_projection(layout):
    if layout == "paper_sim":
        sc = fovgym.load_scenario("paper_sim")
    else:  # explicit, asymmetric points on the plate: catches a mirrored texture
        d = _scenario_dict()
        c = np.array(d["markers"][0]["center"])
        d["markers"][0]["points"] = [(c + off).tolist() for off in
                                     ([0, 0.2, 0.1], [0, -0.15, 0.2], [0, 0.1, -0.2], [0, -0.05, -0.1])]
        sc = fovgym.load_scenario(d)
    points = sc.feature_points()
    errors = []
    with World(sc) as w:
        cam = w.camera_at(RENDER_WIDTH)
        assert (cam.width, cam.height) == (256, 256)
        for x, y, yaw, m, du, dv in RENDER_POSES:
            pan, tilt = _aim(x, y, sc.markers[m].center, du, dv)
            s = w.reset(x, y, yaw, pan, tilt)
            assert s.pan == pytest.approx(math.remainder(pan, 2 * math.pi), abs=1e-9)
            img = w.render_camera(RENDER_WIDTH)
            assert img.shape == (256, 256, 3) and img.dtype == np.uint8
            uv = project(cam, points, s.centre, s.pan, s.tilt)
            inside = np.all((uv > 6) & (uv < np.array([cam.width, cam.height]) - 6), axis=1)
            inside &= _resolvable(sc, s.centre, cam.fx)
            dots = _detect_dots(img)
            assert inside.sum() >= 3, "pose should see at least three feature points"
            for q in uv[inside]:
                dist = np.linalg.norm(dots - q, axis=1) if len(dots) else [np.inf]
                assert np.min(dist) < MAX_PX_ERROR, f"no dot near the projection {q} at pose {(x, y, yaw)}"
                errors.append(np.min(dist))
            for dot in dots:   # and no dot where the model predicts none
                assert np.min(np.linalg.norm(uv - dot, axis=1)) < MAX_PX_ERROR
    assert len(errors) >= 20
    print(f"{layout}: {len(errors)} dots, px error median {np.median(errors):.2f}, max {np.max(errors):.2f}")


def test_render_sizes(world):
    assert world.render_camera(64).shape == (64, 64, 3)
    assert world.render_camera(96, 48).shape == (48, 96, 3)
    cam = world.camera_at(96, 48)
    assert cam.fx == pytest.approx(48 / math.tan(cam.h_fov / 2))
    assert cam.fy == pytest.approx(24 / math.tan(cam.v_fov / 2))
    with pytest.raises(ValueError, match="width"):
        world.render_camera(0)


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize() / 2**20


def test_create_close_cycles_leak_nothing(scenario):
    ids = []
    World(scenario).close()        # warm caches and allocator
    before = _rss_mb()
    for _ in range(200):
        w = World(scenario)
        ids.append(w.client)
        w.apply(0.3, 0.1)
        w.step()
        w.close()
    growth = _rss_mb() - before
    assert growth < 50, f"RSS grew by {growth:.1f} MB over 200 worlds"
    for cid in set(ids):
        assert not p.isConnected(physicsClientId=cid)
        assert p.getConnectionInfo(physicsClientId=cid)["isConnected"] == 0


def test_drive_forward_along_heading(world):
    yaw = 0.7
    world.reset(1.0, 0.0, yaw, yaw, 0.0)
    for _ in range(10):
        world.apply(0.5, 0.0)
        world.step()
    s = world.state()
    d = np.array([s.x - 1.0, s.y])
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    assert 0.4 < d @ heading < 0.55
    assert abs(d @ np.array([-heading[1], heading[0]])) < 0.02
    assert s.v == pytest.approx(0.5, abs=0.05)
    assert s.yaw == pytest.approx(yaw, abs=0.02)
    assert s.centre == pytest.approx([s.x, s.y, world.camera.mount_height], abs=2e-3)
    assert s.time == pytest.approx(1.0)


@pytest.mark.parametrize("omega", [0.8, -0.8])
def test_turning_changes_yaw_with_the_right_sign(world, omega):
    world.reset(1.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(5):
        world.apply(0.0, omega)
        world.step()
    s = world.state()
    assert s.yaw == pytest.approx(omega * 0.5, abs=0.08)
    assert s.omega == pytest.approx(omega, abs=0.08)
    assert math.hypot(s.x - 1.0, s.y) < 0.02          # turning on the spot
    assert s.pan == pytest.approx(s.yaw, abs=1e-3)     # the head turns with the base


def test_commands_are_clipped_to_the_base_limits(world):
    cfg = world.config
    world.reset(1.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(5):
        world.apply(10.0, 0.0)
        world.step()
    assert world.state().v == pytest.approx(cfg.max_linear_speed, rel=0.05)


def test_pan_tilt_respect_speed_and_tilt_limits(world):
    cfg = world.config
    lo, hi = world.camera.tilt_limits
    world.reset(1.0, 0.0, 0.3, 0.3, 0.0)
    prev = world.state()
    dt = cfg.control_dt
    reached = False
    for _ in range(15):
        world.apply(0.0, 0.0, pan_rate=50.0, tilt_rate=50.0)
        world.step()
        s = world.state()
        dpan, dtilt = s.pan_joint - prev.pan_joint, s.tilt_joint - prev.tilt_joint
        assert -1e-6 <= dpan <= cfg.max_pan_rate * dt * (1 + 1e-3) + 1e-6
        assert -1e-6 <= dtilt <= cfg.max_tilt_rate * dt * (1 + 1e-3) + 1e-6
        assert s.tilt_joint <= hi + 1e-3
        reached |= s.tilt_joint > hi - 1e-3
        prev = s
    assert prev.pan_joint == pytest.approx(15 * cfg.max_pan_rate * dt, rel=0.02)
    assert reached, "the tilt should reach its upper limit"
    assert prev.pan == pytest.approx(math.remainder(0.3 + prev.pan_joint, 2 * math.pi), abs=1e-3)
    for _ in range(20):
        world.apply(0.0, 0.0, pan_rate=0.0, tilt_rate=-50.0)
        world.step()
    assert world.state().tilt_joint == pytest.approx(lo, abs=1e-3)


def test_collision_with_an_obstacle_is_detected():
    d = _scenario_dict(obstacles=[{"center": [2.2, -0.8], "size": [0.6, 0.4], "yaw": 0.0}])
    with World(d) as w:                 # start (2.2, -1.8) heading +y, the box 1 m ahead
        x, y, yaw = w.scenario.start
        w.reset(x, y, yaw, yaw, 0.0)
        assert not w.in_collision()
        hit = False
        for _ in range(30):
            w.apply(0.5, 0.0)
            w.step()
            hit = w.in_collision()
            if hit:
                break
        assert hit
        s = w.state()
        assert s.y < -0.8 - 0.2 + 0.05    # the robot's front stops at the box face


def test_collision_with_a_marker_is_detected(scenario):
    low = min(scenario.markers, key=lambda m: m.center[2])      # reaches down to the chassis
    assert low.center[2] - low.size / 2 < 0.2
    x, y = low.center[0] + 1.0 * low.normal[0], low.center[1] + 1.0 * low.normal[1]
    yaw = math.atan2(-low.normal[1], -low.normal[0])             # drive towards its face
    with World(scenario) as w:
        w.reset(x, y, yaw, yaw, 0.0)
        hits = []
        for _ in range(40):
            w.apply(0.5, 0.0)
            w.step()
            hits.append(w.in_collision())
        assert not hits[0] and hits[-1]


def test_close_is_idempotent(scenario):
    w = World(scenario)
    cid = w.client
    w.close()
    w.close()
    assert w.client is None and not p.isConnected(physicsClientId=cid)
    with pytest.raises(RuntimeError, match="closed"):
        w.step()
    del w                                 # __del__ after close is fine


def test_bad_input_raises_value_errors(world, scenario):
    with pytest.raises(ValueError, match="physics_hz"):
        WorldConfig(physics_hz=245)
    with pytest.raises(ValueError, match="max_linear_speed"):
        WorldConfig(max_linear_speed=-1.0)
    with pytest.raises(ValueError, match="connection"):
        World(scenario, connection="window")
    with pytest.raises(ValueError, match="tilt"):
        world.reset(0.0, 0.0, 0.0, 0.0, 2.0)
    with pytest.raises(ValueError, match="apply"):
        world.apply(float("nan"), 0.0)
    low = _scenario_dict()
    low["camera"]["mount_height"] = 0.15
    with pytest.raises(ValueError, match="mount_height"):
        World(low)


def test_optical_centre_follows_the_mount_height():
    d = _scenario_dict()
    d["camera"]["mount_height"] = 0.9
    with World(d) as w:
        s = w.reset(1.0, 2.0, 0.4, 1.0, 0.2)
        assert s.centre == pytest.approx([1.0, 2.0, 0.9], abs=1e-6)
        link = p.getLinkState(w.robot_id, p.getNumJoints(w.robot_id, physicsClientId=w.client) - 1,
                              computeForwardKinematics=True, physicsClientId=w.client)
        assert np.array(link[4]) == pytest.approx(s.centre, abs=1e-6)
