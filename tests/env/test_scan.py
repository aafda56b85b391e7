"""obs["scan"] of the v2 ids: the exact numpy scan (fovgym.geometry.ranging) against brute force
and against PyBullet's rays (rayTestBatch) in the same poses."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fovgym
from fovgym.geometry.ranging import beam_directions, box_section, scan, scan_segments, segment_ranges
from fovgym.geometry.scenario import Obstacle

SHIPPED = fovgym.shipped_scenarios()


def _numpy_scan(scenario, x, y, yaw, cfg):
    segs = scan_segments(scenario, cfg.height)
    return scan(np.array([x]), np.array([y]), np.array([yaw]), segs[None], np.ones((1, len(segs)), bool),
                np.array(scenario.workspace), beam_directions(cfg.beams), cfg.max_range)[0]


def _agreement(env_id: str, kwargs: dict, seeds: range, steps: int) -> tuple[int, int, float]:
    """(beams within 1 cm, beams, worst difference m) of the PyBullet env's scan against the
    numpy scan of the same pose, over reset and driven poses."""
    env = gym.make(env_id, **kwargs)
    u = env.unwrapped
    cfg = u.config.observation.scan
    rng = np.random.default_rng(0)
    close = total = 0
    worst = 0.0
    try:
        for seed in seeds:
            obs, _ = env.reset(seed=seed)
            for _ in range(steps):
                st = u.world.state()
                expected = _numpy_scan(u.scenario, st.x, st.y, st.yaw, cfg)
                diff = np.abs(obs["scan"] - expected)
                close += int((diff <= 0.01).sum())
                total += diff.size
                worst = max(worst, float(diff.max()))
                obs, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
                if terminated or truncated:
                    break
    finally:
        env.close()
    return close, total, worst


@pytest.mark.parametrize("scenario", SHIPPED)
def test_pybullet_rays_agree_with_the_exact_scan_on_the_shipped_scenarios(scenario):
    close, total, worst = _agreement("fovgym/FovNav-v2", {"scenario": scenario}, range(2), 40)
    assert total > 1000 and close / total >= 0.999, (close, total, worst)


def test_pybullet_rays_agree_with_the_exact_scan_on_random_v2_layouts():
    close, total, worst = _agreement("fovgym/FovNavRandom-v2", {"config": {"layout": {"pool_size": 6}}},
                                     range(6), 40)
    assert total > 3000 and close / total >= 0.999, (close, total, worst)


def test_the_batched_scan_is_the_single_envs():
    venv = gym.make_vec("fovgym/FovNav-v2", num_envs=3, vectorization_mode="vector_entry_point",
                        scenario="occluded_corridor")
    env = gym.make("fovgym/FovNav-v2", scenario="occluded_corridor")
    batch, _ = venv.reset(seed=5)
    for i in range(3):
        single, _ = env.reset(seed=5 + i)
        np.testing.assert_allclose(single["scan"], batch["scan"][i], atol=0.01)
    env.close()


@pytest.mark.parametrize("env_id, kwargs", [("fovgym/FovNavRandom-v2", {"config": {"layout": {"pool_size": 4}}}),
                                             ("fovgym/FovNav-v2", {"scenario": "occluded_corridor"})])
def test_the_compiled_scan_is_the_numpy_scan(env_id, kwargs):
    """fovgym.envs.scan_kernel (the batched env's) against fovgym.geometry.ranging.scan, on the
    batched env's padded segments at random poses across its workspace (inside boxes too)."""
    from fovgym.envs.scan_kernel import scan as compiled_scan
    venv = gym.make_vec(env_id, num_envs=16, vectorization_mode="vector_entry_point", **kwargs)
    venv.reset(seed=0)
    e = venv.unwrapped
    rng = np.random.default_rng(1)
    xmin, ymin, xmax, ymax = e._workspace
    for _ in range(20):
        x, y = rng.uniform(xmin - 0.5, xmax + 0.5, 16), rng.uniform(ymin - 0.5, ymax + 0.5, 16)
        yaw = rng.uniform(-math.pi, math.pi, 16)
        args = (x, y, yaw, e._bank.segments[e._slot], e._bank.segment_valid[e._slot], e._workspace, e._beams, 3.0)
        np.testing.assert_allclose(compiled_scan(*args), scan(*args), rtol=0, atol=1e-6)


def _brute(x, y, yaw, segments, beams, max_range):
    out = np.full(len(beams), max_range)
    for k, (bx, by) in enumerate(beams):
        d = np.array([math.cos(yaw) * bx - math.sin(yaw) * by, math.sin(yaw) * bx + math.cos(yaw) * by])
        for x1, y1, x2, y2 in segments:
            a, e = np.array([x1 - x, y1 - y]), np.array([x2 - x1, y2 - y1])
            den = d[0] * e[1] - d[1] * e[0]
            if abs(den) < 1e-12:
                continue
            t, u = (a[0] * e[1] - a[1] * e[0]) / den, (a[0] * d[1] - a[1] * d[0]) / den
            if t >= 0 and -1e-9 <= u <= 1 + 1e-9:
                out[k] = min(out[k], t)
    return out


def test_the_culled_scan_matches_brute_force_outside_the_boxes():
    rng = np.random.default_rng(3)
    beams = beam_directions(32)
    checked = 0
    for _ in range(60):
        boxes = [Obstacle(center=rng.uniform(-2, 2, 2), size=rng.uniform(0.1, 1.0, 2), yaw=float(rng.uniform(0, 3)))
                 for _ in range(4)]
        x, y, yaw = *rng.uniform(-3, 3, 2), float(rng.uniform(-3, 3))
        if any(b.contains((x, y)) for b in boxes):
            continue
        from fovgym.geometry.ranging import polygon_edges
        segs = np.concatenate([polygon_edges(b.footprint()) for b in boxes])
        got = segment_ranges(np.array([x]), np.array([y]), np.array([yaw]), segs[None], np.ones((1, len(segs)), bool),
                             beams, 3.0)[0]
        np.testing.assert_allclose(got, _brute(x, y, yaw, segs, beams, 3.0), atol=1e-9)
        checked += 1
    assert checked > 40


def test_a_plate_section_is_the_thin_polygon_the_plane_cuts():
    sc = fovgym.load_scenario("tilted_acute")
    marker = sc.markers[0]
    box = marker.plate_box()
    low, high = box.vertices()[:, 2].min(), box.vertices()[:, 2].max()
    assert len(box_section(box, low - 0.01)) == 0 and len(box_section(box, high + 0.01)) == 0
    mid = box_section(box, (low + high) / 2)
    assert len(mid) >= 4
    # the section's points lie on the plate's box: within its half extents in its own frame
    local = (np.column_stack([mid, np.full(len(mid), (low + high) / 2)]) - box.centre) @ box.axes.T
    assert np.all(np.abs(local) <= box.half + 1e-9)
