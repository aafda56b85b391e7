"""The RNA shield's claim in the motion model it predicts with (the native batched env):
from a start in the safe set, no action stream makes a step with a point out of view or
ends its episode in a collision, and no step leaves the safe set (the induction itself).
Streams: uniform random, forward-biased random (v in [0.3, 1]), full speed at the nearest
region boundary and full speed at the nearest obstacle; cases: v0 plate layouts, random v1
layouts with obstacles and plates, a v1 shipped scenario with shadows and boxes, and the
head-driving FovNavPanTilt-v1. The same streams without the shield lose points and collide
(the checks can fail). The big version (every shipped scenario, v0 and v1, thousands of
sequences) is slow."""

from __future__ import annotations

import pytest

import fovgym  # noqa: F401
from fovgym.testing.action_streams import STREAMS
from fovgym.testing.shield_check import run_batched

PLATES = {"layout": {"boundary_offset": [-1.0, 0.3], "plate_clearance": 0.45, "pool_size": 4}}
SMALL_POOL = {"layout": {"pool_size": 8}}
CASES = [("fovgym/FovNavRandom-v0", None, PLATES), ("fovgym/FovNavRandom-v1", None, SMALL_POOL),
         ("fovgym/FovNav-v1", "occluded_corridor", {})]


def _check(env_id, scenario, config, num_envs, steps, streams=tuple(STREAMS), seed=0, plain=True):
    """Every stream shielded (claim: 0) and, with ``plain``, unshielded; the counts by (stream, shielded)."""
    runs = run_batched(env_id, streams, num_envs=num_envs, steps=steps, seed=seed, scenario=scenario,
                       config=config, shielded=(True, False) if plain else (True,))
    for (stream, shielded), counts in runs.items():
        if not shielded:
            continue
        where = f"{env_id} {scenario or 'random'} {stream}: {counts.as_dict()}"
        assert counts.out_of_view_safe_start == 0, where
        assert counts.left_safe_set == 0, where
        assert counts.collisions_safe_start == 0, where
        assert counts.episodes - counts.unsafe_starts >= num_envs // 2, where
    return runs


@pytest.mark.parametrize("env_id,scenario,config", CASES)
def test_no_stream_takes_a_point_out_of_view(env_id, scenario, config):
    runs = _check(env_id, scenario, config, num_envs=8, steps=30)
    assert sum(c.interventions for (_, shielded), c in runs.items() if shielded) > 0     # the shield acted
    assert sum(c.out_of_view_safe_start for (_, shielded), c in runs.items() if not shielded) > 0  # and was needed
    # full speed at the nearest box or plate crashes unshielded (the contact test is needed);
    # without the contact test the shielded stream hits occluded_corridor's boxes too (measured)
    assert runs[("at_obstacle", False)].collisions > 0


def test_head_driving_policy_cannot_take_a_point_out_of_view():
    """FovNavPanTilt-v1: the policy's head rates are uniform random; the shield hands the
    head back to the tracker when the policy's step has no safe plan."""
    runs = _check("fovgym/FovNavPanTilt-v1", "paper_sim", {}, num_envs=8, steps=30, streams=("forward",))
    assert runs[("forward", True)].interventions > 0
    assert runs[("forward", False)].out_of_view > 0


SLOW_CASES = ([("fovgym/FovNavRandom-v0", None, PLATES), ("fovgym/FovNavRandom-v0", None, SMALL_POOL),
               ("fovgym/FovNavRandom-v1", None, {"layout": {"pool_size": 16}}),
               ("fovgym/FovNavRandom-v1", None, {**PLATES, "layout": {**PLATES["layout"], "pool_size": 16}})]
              + [(f"fovgym/FovNav-{v}", s, {}) for v in ("v0", "v1")
                 for s in ("paper_sim", "paper_experiment", "tilted_acute", "tilted_obtuse", "three_markers",
                           "occluded_corridor")])


@pytest.mark.slow
@pytest.mark.parametrize("env_id,scenario,config", SLOW_CASES)
def test_no_stream_takes_a_point_out_of_view_big(env_id, scenario, config):
    _check(env_id, scenario, config, num_envs=32, steps=300, seed=1, plain=False)
