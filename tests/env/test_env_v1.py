"""FovNav-v1: the camera model in the PyBullet env and the batched env (the issue's two cases,
per-point visibility, batched vs PyBullet step by step, the grid against detectable(), the
v1 random family with boxes, the version defaults)."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
import shapely

import fovgym
from fovgym.envs import (
    FOVNAV_ID,
    FOVNAV_PANTILT_V1_ID,
    FOVNAV_RANDOM_ID,
    FOVNAV_RANDOM_V1_ID,
    FOVNAV_V1_ID,
    env_version,
)
from fovgym.envs.config import default_config
from fovgym.geometry.detection import DetectionModel, detectable
from fovgym.geometry.rna.hidden import detectability_grid, hidden_polygons

# these tests build scenarios with a start or goal inside RNA on purpose: their ScenarioWarning is expected
pytestmark = pytest.mark.filterwarnings("ignore::fovgym.geometry.scenario.ScenarioWarning")

ONE_MARKER = {"camera": {"h_fov": 1.1, "v_fov": 0.85, "width": 640, "height": 480, "mount_height": 0.4,
                         "tilt_limits": [-1.2, 1.2]},
              "markers": [{"center": [0.0, 0.0, 0.5], "normal": [1, 0, 0], "size": 0.4, "points": 5}],
              "workspace": [-5, -5, 5, 5], "goal": [-3.0, 2.0]}
BEHIND = {**ONE_MARKER, "start": [-3.0, 0.0, 0.0]}
WALLED = {**ONE_MARKER, "start": [3.0, 0.0, 3.14159],
          "obstacles": [{"center": [1.5, 0.0], "size": [0.3, 1.5], "height": 1.5}]}
STILL = {"reset": {"start_xy_noise": 0.0, "start_yaw_noise": 0.0}}
RANDOM_V1 = {"layout": {"pool_size": 8}}
"""(With 4 layouts a seed can draw only layouts that allow no start-goal line crossing the
region: about a third of v1 layouts have one convex lit zone.)"""


def _first_info(env_id: str, scenario: dict) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")               # start inside RNA (v1) and v0's out-of-date notice
        env = gym.make(env_id, scenario=scenario, config=STILL)
    try:
        return env.reset(seed=0)[1]
    finally:
        env.close()


@pytest.mark.parametrize("scenario", [BEHIND, WALLED], ids=["behind the marker", "behind a wall"])
def test_the_issue_cases_lose_every_point_in_v1_and_none_in_v0(scenario):
    v0 = _first_info(FOVNAV_ID, scenario)
    assert v0["visible_fraction"] == 1.0 and v0["cost"] == 0.0
    assert v0["margins"].min() == pytest.approx(204.7, abs=0.1) and v0["visible"].all()
    v1 = _first_info(FOVNAV_V1_ID, scenario)
    assert v1["visible_fraction"] == 0.0 and v1["cost"] == 1.0
    assert not v1["visible"].any() and v1["visible"].shape == (5,)
    assert v1["in_rna"]                                   # the camera-model region holds the start


def test_a_v1_start_inside_the_camera_model_region_warns():
    with pytest.warns(fovgym.geometry.scenario.ScenarioWarning, match="start: lies inside RNA under the camera model"):
        gym.make(FOVNAV_V1_ID, scenario=WALLED).close()


def test_v1_margins_are_over_the_detectable_points_and_the_reward_follows():
    # from (3, 1.7) the wall's edge hides part of the marker: some points detectable, some not
    sc = fovgym.load_scenario({**WALLED, "start": [3.0, 1.7, math.pi]}, warn_infeasible=False)
    centre = np.array([3.0, 1.7, 0.4])
    seen = detectable(sc, centre[None])[0]
    assert 0 < seen.sum() < len(seen)
    env = gym.make(FOVNAV_V1_ID, scenario=sc, config=STILL)
    try:
        _, info = env.reset(seed=0)
        assert not info["visible"][~seen].any()
        assert info["visible_fraction"] == pytest.approx(info["visible"].mean())
        assert info["cost"] == 1.0
        _, _, _, _, info = env.step(np.zeros(2, np.float32))
        rewards = info["rewards"]
        assert rewards["out_of_view"] == pytest.approx(-(1.0 - info["visible_fraction"]))
    finally:
        env.close()


def test_the_version_sets_the_visibility_model_and_the_random_family():
    assert default_config(FOVNAV_ID)["visibility"]["model"] == "fov"
    assert default_config(FOVNAV_V1_ID)["visibility"]["model"] == "camera"
    assert default_config(FOVNAV_PANTILT_V1_ID)["visibility"]["model"] == "camera"
    v0, v1 = default_config(FOVNAV_RANDOM_ID)["layout"], default_config(FOVNAV_RANDOM_V1_ID)["layout"]
    assert v0["n_obstacles"] == [0, 0] and v1["n_obstacles"] == [0, 3]
    assert v1["boundary_offset"][0] < 0 < v1["plate_clearance"]
    assert env_version(FOVNAV_ID) == 0 and env_version(FOVNAV_RANDOM_V1_ID) == 1
    with pytest.raises(fovgym.ScenarioError, match=r"visibility\.model.*'fov'.*'camera'"):
        gym.make(FOVNAV_V1_ID, config={"visibility": {"model": "eyes"}})
    # a v0 id can be asked for the camera model too (the id sets the default, not a lock)
    env = gym.make(FOVNAV_ID, scenario=WALLED, config={**STILL, "visibility": {"model": "camera"}})
    try:
        assert env.reset(seed=0)[1]["cost"] == 1.0
    finally:
        env.close()


def test_the_grid_agrees_with_detectable_away_from_shadow_edges():
    sc = fovgym.load_scenario("occluded_corridor")
    grid = detectability_grid(sc)
    model = DetectionModel.from_scenario(sc)
    polygons = hidden_polygons(model, sc.camera.mount_height, sc.workspace)
    rng = np.random.default_rng(3)
    xy = np.column_stack([rng.uniform(sc.workspace[0], sc.workspace[2], 3000),
                          rng.uniform(sc.workspace[1], sc.workspace[3], 3000)])
    looked_up = grid.lookup(xy[:, 0], xy[:, 1])
    exact = model.detectable(np.column_stack([xy, np.full(len(xy), sc.camera.mount_height)]))
    differ = looked_up != exact
    assert differ.mean() < 0.01
    cell = grid.resolution * math.sqrt(2)                 # a cell's diagonal
    for j in range(differ.shape[1]):
        if differ[:, j].any():
            d = shapely.distance(polygons[j].boundary, shapely.points(xy[differ[:, j]]))
            assert d.max() <= cell, (j, d.max())


V1_CASES = [(FOVNAV_V1_ID, "occluded_corridor"), (FOVNAV_V1_ID, "paper_sim"), (FOVNAV_RANDOM_V1_ID, "random"),
            (FOVNAV_PANTILT_V1_ID, "occluded_corridor")]


@pytest.mark.parametrize("env_id, scenario", V1_CASES)
def test_batched_v1_follows_the_pybullet_v1_env_step_by_step(env_id, scenario):
    """Same seed, same actions: within 5 cm and 0.05 rad, and the same ``visible`` for at least
    99.8% of the (step, point) pairs and 99% of the steps. (The two envs' positions differ by
    up to a few mm; a point whose shadow edge or image edge lies between them flips in one env
    only. Measured with these actions: 99.4% of steps identical on occluded_corridor, whose
    shadow edges the robots cross often, 99.7% on paper_sim, 100% on the others.)"""
    n, steps = 8, 200
    kwargs = {} if env_id == FOVNAV_RANDOM_V1_ID else {"scenario": scenario}
    config = RANDOM_V1 if env_id == FOVNAV_RANDOM_V1_ID else {"rna": {"resolution": 0.1}}
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", config=config, **kwargs)
    venv.reset(seed=11)
    rng = np.random.default_rng(2)
    # forward-biased actions, so that robots cross shadow edges instead of spinning in place
    actions = rng.uniform(-1, 1, size=(steps, n, venv.single_action_space.shape[0])).astype(np.float32)
    actions[..., 0] = np.abs(actions[..., 0]) * 0.8
    batched, ended = [], np.full(n, steps)
    for t in range(steps):
        _, _, terminated, truncated, info = venv.step(actions[t])
        batched.append((info["pose"].copy(), info["visible"].copy()))
        ended = np.where((terminated | truncated) & (ended == steps), t, ended)
    venv.close()
    compared = same = pairs = same_pairs = 0
    flips = 0
    for i in range(n):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            single = gym.make(env_id, config=config, **kwargs)
        single.reset(seed=11 + i)
        previous = None
        for t in range(steps):
            _, _, terminated, truncated, info = single.step(actions[t, i])
            if t < ended[i]:
                pose, visible = batched[t][0][i], batched[t][1][i]
                assert math.hypot(*(info["pose"][:2] - pose[:2])) < 0.05
                assert abs(math.remainder(info["pose"][2] - pose[2], 2 * math.pi)) < 0.05
                compared += 1
                same += int(np.array_equal(info["visible"], visible))
                pairs += visible.size
                same_pairs += int((info["visible"] == visible).sum())
                if previous is not None and not np.array_equal(previous, info["visible"]):
                    flips += 1
                previous = info["visible"].copy()
            if terminated or truncated:
                break
        single.close()
    assert compared >= 300 and same_pairs >= 0.998 * pairs and same >= 0.99 * compared, (compared, same, pairs,
                                                                                          same_pairs)
    assert flips > 0                                      # points did come and go: the test can fail


def test_v1_random_layouts_have_boxes_clear_starts_and_a_path():
    from fovgym.planners import RNAPlanner

    env = gym.make(FOVNAV_RANDOM_V1_ID, config=RANDOM_V1)
    try:
        boxes = 0
        for seed in range(12):
            env.reset(seed=seed)
            sc = env.unwrapped.scenario
            boxes += len(sc.obstacles)
            for o in sc.obstacles:
                assert not o.contains(sc.start[:2]) and not o.contains(sc.goal)
            assert env.unwrapped.region.model == "camera"
            RNAPlanner.plan_for(sc, env.unwrapped.region)          # raises NoPathError if none
        assert boxes > 0
    finally:
        env.close()


@pytest.mark.parametrize("env_id", [FOVNAV_PANTILT_V1_ID, "fovgym/FovNavPanTilt-v0"])
def test_a_residual_head_is_the_tracker_plus_the_agent_and_the_batched_env_agrees(env_id):
    """action.head: residual: a zero head action is the tracker (every point of paper_sim stays
    in view driving ahead, where a frozen 'agent' head loses them), and the batched env follows
    the PyBullet env with residual head actions too."""
    def run(mode: str, head: float) -> tuple[list[float], list[np.ndarray]]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            env = gym.make(env_id, scenario="paper_sim", config={"action": {"head": mode}})
        fractions, poses = [], []
        try:
            env.reset(seed=0)
            for _ in range(60):
                _, _, terminated, truncated, info = env.step(np.array([0.6, 0.0, head, -head], np.float32))
                fractions.append(info["visible_fraction"])
                poses.append(np.concatenate([info["pose"], info["pan_tilt"]]))
                if terminated or truncated:
                    break
        finally:
            env.close()
        return fractions, poses

    assert min(run("residual", 0.0)[0]) == 1.0 and min(run("agent", 0.0)[0]) < 0.9
    _, single = run("residual", 0.3)
    venv = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point", scenario="paper_sim",
                        config={"action": {"head": "residual"}})
    venv.reset(seed=0)
    for _t, expected in enumerate(single):
        _, _, terminated, truncated, info = venv.step(np.array([[0.6, 0.0, 0.3, -0.3]], np.float32))
        got = np.concatenate([info["pose"][0], info["pan_tilt"][0]])
        assert (math.hypot(*(got[:2] - expected[:2])) < 0.05
                and abs(math.remainder(got[3] - expected[3], 2 * math.pi)) < 0.05)
    venv.close()
    with pytest.raises(fovgym.ScenarioError, match=r"action\.head"):
        gym.make(env_id, scenario="paper_sim", config={"action": {"head": "tracker"}})
