"""Env adapters: the RNA planner keeps every point in view on paper_sim, the straight line
does not; plans stay out of the inflated RNA; episodes are detected; errors are clear."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import shapely

import fovgym  # noqa: F401  (registers the envs)
from fovgym.geometry.rna import RNARegion
from fovgym.planners import (
    NoPathError,
    RNAPlanner,
    RNAPlannerConfig,
    StraightLinePlanner,
    make_planner,
    marker_footprint,
)


def run_episode(env, planner, seed: int) -> dict:
    """Run one episode; per-step margins (T, 4) px, poses (T+1, 3) and the final info."""
    obs, info = env.reset(seed=seed)
    planner.reset()
    poses, margins = [info["pose"]], [info["margins"]]
    while True:
        obs, _, terminated, truncated, info = env.step(planner.act(obs))
        poses.append(info["pose"])
        margins.append(info["margins"])
        if terminated or truncated:
            return {"poses": np.array(poses), "margins": np.array(margins), "info": info}


@pytest.fixture(scope="module")
def exact_env():
    env = gym.make("fovgym/FovNav-v0", scenario="paper_sim")
    yield env
    env.close()


@pytest.fixture(scope="module")
def analytic_env():
    env = gym.make("fovgym/FovNav-v0", scenario="paper_sim", config={"rna": {"method": "analytic"}})
    yield env
    env.close()


def test_rna_planner_keeps_every_point_in_view_on_paper_sim(exact_env):
    planner = RNAPlanner(exact_env.unwrapped)
    smallest = []
    for seed in (0, 1, 2):
        ep = run_episode(exact_env, planner, seed)
        assert ep["info"]["is_success"], f"seed {seed}: the RNA planner did not reach the goal"
        assert ep["margins"].min() > 0, f"seed {seed}: a feature point left the image"
        smallest.append(float(ep["margins"].min()))
    print(f"RNA planner on paper_sim: smallest margin {min(smallest):.1f} px over seeds 0-2")
    assert min(smallest) >= 20.0, "issue 5 target: smallest margin >= 20 px"
    assert planner.episodes == 3


def test_straight_line_loses_points_on_paper_sim(exact_env):
    ep = run_episode(exact_env, StraightLinePlanner(exact_env.unwrapped), seed=0)
    assert ep["info"]["is_success"], "the straight line reaches the goal (paper_sim has no obstacles)"
    assert ep["margins"].min() < 0
    # it drives (nearly) straight: every pose within a few cm of the start-goal line
    line = shapely.LineString([ep["poses"][0, :2], exact_env.unwrapped.scenario.goal])
    assert max(line.distance(shapely.Point(p)) for p in ep["poses"][:, :2]) < 0.05


@pytest.mark.parametrize("method", ["exact", "analytic"])
def test_plan_stays_out_of_the_inflated_rna(exact_env, analytic_env, method):
    env = exact_env if method == "exact" else analytic_env
    planner = RNAPlanner(env.unwrapped, safety_margin=0.2)
    ep = run_episode(env, planner, seed=3)
    assert ep["info"]["is_success"] and not ep["info"]["collision"]
    plan = planner.plan
    region = env.unwrapped.region
    # the path body (without the goal connector: the goal of paper_sim lies 0.14 m from
    # the exact RNA and inside the analytic one) keeps the whole safety margin
    body = plan.points[:-1] if plan.goal_connector > 0 else plan.points
    dense = shapely.get_coordinates(shapely.segmentize(shapely.LineString(body), 0.01))
    assert region.signed_distance(dense).min() >= 0.2 - 1e-3
    assert plan.start_connector == 0.0
    # and the plan avoids the low marker plate (a physical obstacle) and stays in front of
    # the marker plane x = 0 (the analytic region says nothing about the side behind it)
    low = shapely.Polygon(marker_footprint(env.unwrapped.scenario.markers[0]).footprint())
    assert shapely.LineString(plan.points).distance(low) >= 0.3 - 1e-3
    assert ep["poses"][:, 0].min() > 0.0
    # with either region every feature point stays in view
    assert ep["margins"].min() > 0, f"{method}: smallest margin {ep['margins'].min():.1f} px"


def test_a_planner_plans_on_its_first_act_and_after_each_reset(exact_env):
    planner = RNAPlanner(exact_env.unwrapped)
    exact_env.reset(seed=10)
    planner.act()
    first = planner.path.copy()
    for _ in range(5):
        exact_env.step(planner.act())
    assert planner.episodes == 1                # acting goes on with the same plan
    exact_env.reset(seed=11)
    planner.reset()                             # a new episode: plan again on the next act
    planner.act()
    assert planner.episodes == 2 and not np.allclose(planner.path[0], first[0])
    planner.act()
    assert planner.episodes == 2


def test_no_path_is_a_clear_error(exact_env):
    # an RNA band across the whole workspace separates the start from the goal
    wall = shapely.box(-2.0, 0.9, 6.0, 1.1)
    region = RNARegion(rna=wall, rnh=wall, rnv=shapely.Polygon(), workspace=(-1.0, -3.0, 5.0, 5.0),
                       method="synthetic")
    planner = RNAPlanner(exact_env.unwrapped, region=region)
    exact_env.reset(seed=0)
    with pytest.raises(NoPathError, match="disconnected"):
        planner.act()


def test_actions_are_normalised_and_settings_checked(exact_env):
    planner = make_planner("rna_planner", exact_env.unwrapped)
    obs, _ = exact_env.reset(seed=0)
    action = planner.act(obs)
    assert action.shape == (2,) and action.dtype == np.float32 and np.all(np.abs(action) <= 1)
    with pytest.raises(ValueError, match="unknown planner"):
        make_planner("nope", exact_env.unwrapped)
    with pytest.raises(ValueError, match="unknown key"):
        RNAPlannerConfig().with_overrides({"safty_margin": 0.1})
    with pytest.raises(ValueError, match="safety_margin"):
        RNAPlannerConfig(safety_margin=-1.0)


PAN_TILT_ID = "fovgym/FovNavPanTilt-v0"


@pytest.mark.skipif(PAN_TILT_ID not in gym.registry, reason="FovNavPanTilt-v0 not registered yet")
def test_rna_planner_drives_the_head_in_the_pan_tilt_env():
    env = gym.make(PAN_TILT_ID, scenario="paper_sim")
    try:
        planner = RNAPlanner(env.unwrapped)
        assert planner.commands_head
        ep = run_episode(env, planner, seed=0)
        assert ep["info"]["is_success"]
        assert ep["margins"].min() > 0
    finally:
        env.close()


def _smallest_margins(env, planner, seeds) -> dict[int, float]:
    """Smallest pixel margin over every step of each seed's episode, first step included."""
    out = {}
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        planner.reset()
        smallest = math.inf
        while True:
            obs, _, terminated, truncated, info = env.step(planner.act(obs))
            smallest = min(smallest, float(info["margins"].min()))
            if terminated or truncated:
                break
        out[seed] = smallest
    return out


@pytest.mark.parametrize("scenario", fovgym.shipped_scenarios())
def test_rna_planner_keeps_every_margin_positive_from_the_first_step(scenario):
    env = gym.make("fovgym/FovNav-v0", scenario=scenario, config={"rna": {"resolution": 0.1}})
    try:
        smallest = _smallest_margins(env, RNAPlanner(env.unwrapped), range(3))
    finally:
        env.close()
    assert min(smallest.values()) >= 0.0, smallest


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_rna_planner_keeps_every_margin_positive_on_the_random_test_seeds():
    """The 100 random-layout test seeds of docs/results.md's tables (10000-10099), every step."""
    env = gym.make("fovgym/FovNavRandom-v0")
    try:
        smallest = _smallest_margins(env, RNAPlanner(env.unwrapped), range(10_000, 10_100))
    finally:
        env.close()
    below = {seed: round(m, 1) for seed, m in smallest.items() if m < 0}
    assert not below, f"steps below 0 px: {below}"
