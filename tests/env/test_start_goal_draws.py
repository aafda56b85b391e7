"""draw_start_goal tests its candidate batches together but reads them one at a time: the same
pairs, failures and generator state as drawing and testing batch by batch (the reference below)."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from fovgym.envs import FOVNAV_RANDOM_V1_ID, FOVNAV_RANDOM_V2_ID
from fovgym.envs.config import config_for
from fovgym.layouts import generator
from fovgym.layouts.generator import _Failures, _layout, _placed, crosses, distance_to_boxes, draw_start_goal


def _batch_by_batch(rng, settings, region, cross, failures, keep_out):
    """The reference: each batch of candidates drawn, then tested, one at a time."""
    xmin, ymin, xmax, ymax = settings.workspace
    m = settings.edge_margin
    lo, hi = np.array([xmin + m, ymin + m]), np.array([xmax - m, ymax - m])
    stage = 0
    for _ in range(sum(generator._PAIR_GROUPS)):
        pts = rng.uniform(lo, hi, size=(generator._PAIR_BATCH, 2))
        free = pts[region.clear_of(pts, settings.clearance)]
        if keep_out:
            free = free[distance_to_boxes(free, keep_out) >= settings.plate_clearance]
        k = len(free) // 2
        if k == 0:
            continue
        starts, goals = free[:k], free[k:2 * k]
        far = np.linalg.norm(goals - starts, axis=1) >= settings.min_start_goal_distance
        if not far.any():
            stage = max(stage, 1)
            continue
        stage = 2
        hits = np.flatnonzero(far)[crosses(region, starts[far], goals[far]) == cross]
        if len(hits) == 0:
            continue
        i = int(hits[0])
        return np.array([starts[i, 0], starts[i, 1], rng.uniform(-math.pi, math.pi)]), goals[i]
    reason = ("no_free_space", "too_close", "no_crossing" if cross else "no_straight")[stage]
    setattr(failures, reason, getattr(failures, reason) + 1)
    return None


@pytest.mark.parametrize("env_id", [FOVNAV_RANDOM_V1_ID, FOVNAV_RANDOM_V2_ID])
def test_grouped_draws_equal_batch_by_batch_draws(env_id):
    settings = config_for(env_id, "random", {"layout": {"pool_size": 4}}).layout
    outcomes = {"pair": 0, "none": 0}
    for index in range(4):
        layout, region, name = _layout(np.random.default_rng(index), settings, None)
        _, keep_out = _placed(settings, layout, name)
        obstacles = _keep_out_obstacles(settings, layout, name)
        far_apart = replace(settings, min_start_goal_distance=6.5)     # rarely met: failures too
        for seed, cross, drawn in itertools.product(range(12), (True, False), (settings, far_apart)):
            a, b = np.random.default_rng(seed), np.random.default_rng(seed)
            fa, fb = _Failures(), _Failures()
            got = draw_start_goal(a, drawn, region, cross, fa, keep_out)
            want = _batch_by_batch(b, drawn, region, cross, fb, obstacles)
            assert (got is None) == (want is None)
            if got is not None:
                np.testing.assert_array_equal(got[0], want[0])
                np.testing.assert_array_equal(got[1], want[1])
            assert fa == fb
            assert a.bit_generator.state == b.bit_generator.state
            outcomes["none" if got is None else "pair"] += 1
    assert outcomes["pair"] > 0 and outcomes["none"] > 0


def _keep_out_obstacles(settings, layout, name):
    """The boxes start and goal keep ``plate_clearance`` from, as Obstacles (the reference's input)."""
    from fovgym.geometry.scenario import plate_footprint
    from fovgym.layouts.generator import layout_scenario
    if settings.plate_clearance <= 0:
        return ()
    placed = layout_scenario(settings, layout, name)
    return tuple(plate_footprint(mk) for mk in placed.markers) + tuple(placed.obstacles)


def test_box_clearance_test_equals_the_distance_test():
    from fovgym.geometry.scenario import Obstacle
    from fovgym.layouts.generator import BoxFootprints
    rng = np.random.default_rng(7)
    boxes = [Obstacle(center=rng.uniform(-3, 3, 2), size=rng.uniform(0.1, 1.0, 2), yaw=float(rng.uniform(-3, 3)),
                      height=1.0) for _ in range(10)]
    footprints = BoxFootprints.of(boxes)
    points = rng.uniform(-3.5, 3.5, (4000, 2))
    # points at exactly the clearance off a box side (the boundary of the test)
    b = boxes[0]
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    edge = b.center + (b.size[0] / 2 + 0.45) * np.array([c, s])
    points = np.vstack([points, edge, b.center])
    for clearance in (0.0, 0.3, 0.45, 1.2):
        np.testing.assert_array_equal(footprints.clear_of(points, clearance),
                                      footprints.distance(points) >= clearance)
    assert BoxFootprints.of(()).clear_of(points, 0.45).all()
