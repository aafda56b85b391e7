"""The env on degenerate layouts: observations stay finite and inside their bounds."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401  (registers the envs)

BASE = {
    "camera": {"h_fov": 1.0, "v_fov": 0.8, "width": 320, "height": 240, "mount_height": 0.4},
    "start": [1.5, -1.0, 0.0], "goal": [1.5, 1.0], "workspace": [0.5, -2.0, 3.0, 2.0],
}
LAYOUTS = {
    "edge_on": [{"center": [0.0, 0.0, 0.6], "normal": [0.0, 1.0, 0.0], "size": 0.5}],
    "ceiling": [{"center": [1.5, 0.0, 1.6], "normal": [0.0, 0.0, -1.0], "size": 0.5}],
    "far_away": [{"center": [-1000.0, 0.0, 0.6], "normal": [1.0, 0.0, 0.0], "size": 0.5}],
    "coincident": [{"center": [0.0, 0.0, 0.6], "normal": [1.0, 0.0, 0.0], "size": 0.5,
                    "points": [[0.0, 0.3, 0.6]] * 4}],
    "rna_everywhere": [{"center": [0.0, -1.5, 0.5], "normal": [1.0, 0.0, 0.0], "size": 0.4},
                       {"center": [0.0, 1.5, 0.5], "normal": [1.0, 0.0, 0.0], "size": 0.4},
                       {"center": [3.5, 0.0, 0.5], "normal": [-1.0, 0.0, 0.0], "size": 0.4}],
}


@pytest.mark.parametrize("method", ["exact", "analytic"])
@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_observations_stay_finite_and_in_bounds(name, method):
    scenario = {**BASE, "name": name, "markers": LAYOUTS[name]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fovgym.geometry.scenario.ScenarioWarning)
        env = gym.make("fovgym/FovNav-v0", scenario=scenario,
                       config={"rna": {"method": method, "resolution": 0.1}})
    try:
        obs, info = env.reset(seed=0)
        rng = np.random.default_rng(0)
        for step in range(150):
            for key, value in obs.items():
                assert np.all(np.isfinite(value)), (name, key, step)
            assert env.observation_space.contains(obs), (name, step)
            assert np.isfinite(info["visible_fraction"]) and np.all(np.isfinite(info["margins"]))
            obs, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            if terminated or truncated:
                obs, info = env.reset()
    finally:
        env.close()
