"""FovNav-v2: the ids, the observation it adds, the random family's variety, and goals the
RNA planner reaches with every point in view."""

from __future__ import annotations

import warnings
from collections.abc import Iterable

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.envs import DEFAULT_ENV_ID, FOVNAV_PANTILT_V2_ID, FOVNAV_RANDOM_V2_ID, FOVNAV_V2_ID
from fovgym.envs.common import CAMERA_CHANNEL
from fovgym.envs.config import config_for
from fovgym.layouts import layout_scenario, pool_layout
from fovgym.planners import RNAPlanner

V2_IDS = (FOVNAV_V2_ID, FOVNAV_PANTILT_V2_ID, FOVNAV_RANDOM_V2_ID)
SMALL_POOL = {"layout": {"pool_size": 4}}


def _make(env_id: str, **kwargs):
    config = SMALL_POOL if env_id == FOVNAV_RANDOM_V2_ID else None
    return gym.make(env_id, config=config, **kwargs)


@pytest.mark.parametrize("env_id", V2_IDS)
def test_v2_ids_pass_the_checkers_and_carry_scan_and_camera(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = _make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                 # the newest version: no "out of date" notice
        check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    obs, _ = env.reset(seed=1)
    assert obs["scan"].shape == (32,) and obs["scan"].dtype == np.float32
    assert np.all((obs["scan"] >= 0.0) & (obs["scan"] <= 3.0))
    cam = env.unwrapped.scenario.camera
    np.testing.assert_allclose(obs["camera"], [cam.h_fov, cam.v_fov, cam.mount_height, *cam.tilt_limits], rtol=1e-6)
    env.close()


def test_v2_is_the_default_id_and_scan_can_be_switched_off():
    assert DEFAULT_ENV_ID == FOVNAV_V2_ID
    env = gym.make(FOVNAV_V2_ID, config={"observation": {"scan": False, "camera": False}})
    obs, _ = env.reset(seed=0)
    assert "scan" not in obs and "camera" not in obs
    env.close()
    env = gym.make(FOVNAV_V2_ID, config={"observation": {"scan": {"beams": 8, "max_range": 1.5}}})
    obs, _ = env.reset(seed=0)
    assert obs["scan"].shape == (8,) and obs["scan"].max() <= 1.5
    env.close()
    with pytest.raises(fovgym.ScenarioError, match="observation.scan.beams"):
        gym.make(FOVNAV_V2_ID, config={"observation": {"scan": {"beams": 2}}})
    assert len(CAMERA_CHANNEL) == 5


def test_the_random_family_varies_cameras_markers_and_obstacles():
    """The first 40 layouts of FovNavRandom-v2's default pool (the draws alone: the regions
    are not needed to see the variety)."""
    settings = config_for(FOVNAV_RANDOM_V2_ID, "random", {}).layout
    h_fov, mounts, markers, boxes, points = set(), set(), set(), [], set()
    for index in range(40):
        sc = layout_scenario(settings, pool_layout(settings, index), f"pool-{index}")
        h_fov.add(round(sc.camera.h_fov, 6))
        mounts.add(round(sc.camera.mount_height, 6))
        markers.add(len(sc.markers))
        boxes.append(len(sc.obstacles))
        points.update(int(m.points) for m in sc.markers)
    assert len(h_fov) >= 5 and len(mounts) >= 3
    assert markers == {1, 2, 3} and points == {4, 5, 9}
    assert min(boxes) == 0 and max(boxes) >= 4


def _planner_episodes(seeds: Iterable[int]) -> list[tuple[int, bool, int]]:
    """(seed, reached the goal, steps with a point out of view) of the RNA planner on fresh
    FovNavRandom-v2 layouts (one per seed)."""
    env = gym.make(FOVNAV_RANDOM_V2_ID, config={"layout": {"pool_size": None}})
    out = []
    try:
        for seed in seeds:
            obs, info = env.reset(seed=seed)
            planner = RNAPlanner(env.unwrapped)
            planner.reset()
            lost, done = 0, False
            while not done:
                obs, _, terminated, truncated, info = env.step(planner.act(obs))
                lost += int(info["cost"] > 0)
                done = terminated or truncated
            out.append((seed, bool(info["is_success"]), lost))
    finally:
        env.close()
    return out


def test_the_rna_planner_solves_sampled_v2_layouts():
    """Six layouts, plus seeds 142 and 174: their starts lie close enough to a box for the
    chassis to touch it while turning onto the path unless the contact guard steps in."""
    episodes = _planner_episodes([*range(1000, 1006), 142, 174])
    assert all(ok and lost == 0 for _, ok, lost in episodes), episodes


@pytest.mark.slow  # 200 fresh layouts and episodes, ~4 min; `python -m pytest -m slow` runs it
def test_the_rna_planner_solves_200_sampled_v2_layouts():
    episodes = _planner_episodes(range(200))
    failed = [e for e in episodes if not (e[1] and e[2] == 0)]
    assert not failed, failed
