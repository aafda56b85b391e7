"""FovNav-v0: env checkers, bounds, determinism, config checking, info keys."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import fovgym
from fovgym.envs import FOVNAV_ID, MAX_EPISODE_STEPS
from fovgym.envs.config import default_config, parse_config

INFO_KEYS = ("pose", "pan_tilt", "margins", "visible_fraction", "in_rna", "cost", "is_success", "rewards")


def make(**config) -> gym.Env:
    return gym.make(FOVNAV_ID, scenario="paper_sim", render_mode="rgb_array", config=config)


@pytest.fixture(scope="module")
def env():
    e = make()
    yield e
    e.close()


def test_registered_with_time_limit():
    spec = gym.spec(FOVNAV_ID)
    assert spec.max_episode_steps == MAX_EPISODE_STEPS
    import importlib
    importlib.reload(fovgym.envs)          # registering again is harmless
    fovgym.envs.register_envs()


def test_gymnasium_check_env_no_warnings(env):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)


def test_sb3_check_env_no_warnings(env):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env.unwrapped, warn=True)


def test_random_steps_stay_finite_and_inside_the_space(env):
    space = env.observation_space
    obs, _ = env.reset(seed=3)
    env.action_space.seed(3)
    for _ in range(2000):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert all(np.all(np.isfinite(v)) for v in obs.values())
        assert space.contains(obs), {k: (v.min(), v.max()) for k, v in obs.items()}
        assert np.isfinite(reward)
        if terminated or truncated:
            obs, _ = env.reset()


def test_same_seed_same_trajectory():
    def run() -> np.ndarray:
        e = make()
        try:
            obs, _ = e.reset(seed=11)
            e.action_space.seed(11)
            rows = [obs["state"]]
            for _ in range(60):
                obs, reward, *_ = e.step(e.action_space.sample())
                rows.append(np.append(obs["state"], reward))
            return np.concatenate(rows)
        finally:
            e.close()

    a, b = run(), run()
    np.testing.assert_array_equal(a, b)


def test_seed_changes_the_start(env):
    poses = {tuple(env.reset(seed=s)[1]["pose"].round(6)) for s in range(4)}
    assert len(poses) == 4


def test_info_keys_and_reward_terms(env):
    _, info = env.reset(seed=0)
    assert set(INFO_KEYS) <= set(info)
    _, reward, _, _, info = env.step(np.array([0.5, 0.0], np.float32))
    assert set(INFO_KEYS) <= set(info)
    assert info["pose"].shape == (3,) and info["pan_tilt"].shape == (2,) and info["margins"].shape == (4,)
    assert info["cost"] in (0.0, 1.0)
    assert reward == pytest.approx(sum(info["rewards"].values()))
    assert {"progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision"} <= set(info["rewards"])


def test_tracker_keeps_points_in_view_at_start(env):
    _, info = env.reset(seed=0)
    assert info["visible_fraction"] == 1.0 and info["cost"] == 0.0
    for _ in range(10):
        _, _, _, _, info = env.step(np.array([0.6, 0.2], np.float32))
    assert info["margins"].min() > 0.0


def test_render_is_camera_beside_map(env):
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[1] > img.shape[0]


@pytest.mark.parametrize("config, path", [
    ({"observation": {"rnaa": "none"}}, "observation.rnaa"),
    ({"rewards": {}}, "rewards"),
    ({"reward": {"progres": 1.0}}, "reward.progres"),
])
def test_unknown_config_key_is_named(config, path):
    with pytest.raises(fovgym.ScenarioError, match=path.replace(".", r"\.")) as err:
        parse_config(config)
    assert "allowed keys" in str(err.value)


def test_bad_config_values():
    with pytest.raises(fovgym.ScenarioError, match="observation.rna"):
        parse_config({"observation": {"rna": "grid"}})
    with pytest.raises(fovgym.ScenarioError, match="world"):
        parse_config({"world": {"physics_hz": 25, "control_hz": 10}})
    with pytest.raises(fovgym.ScenarioError, match="unknown key 'bogus'"):
        make(bogus=1)


def test_default_config_round_trips():
    assert parse_config(default_config()) == parse_config(None)
    assert default_config()["world"] == {"physics_hz": 60, "control_hz": 10}


def test_rna_none_removes_rna_keys():
    e = make(observation={"rna": "none"})
    try:
        assert set(e.observation_space.spaces) == {"state"}
        obs, _ = e.reset(seed=0)
        assert set(obs) == {"state"}
    finally:
        e.close()


def test_rna_channels_by_name():
    e = make(observation={"rna": "sdf"}, rna={"method": "analytic"})
    try:
        assert set(e.observation_space.spaces) == {"state", "rna_sdf"}
        assert e.unwrapped.region.method == "analytic"
    finally:
        e.close()


def test_reset_options_config(env):
    _, info = env.reset(seed=0, options={"config": {"reset": {"start_xy_noise": 0.0, "start_yaw_noise": 0.0}}})
    np.testing.assert_allclose(info["pose"][:2], fovgym.load_scenario("paper_sim").start[:2], atol=1e-6)
    with pytest.raises(fovgym.ScenarioError, match="observation"):
        env.reset(options={"config": {"observation": {"rna": "none"}}})
    with pytest.raises(fovgym.ScenarioError, match="unknown key"):
        env.reset(options={"confg": {}})
    env.reset(seed=0, options={"config": {"reset": {"start_xy_noise": 0.1, "start_yaw_noise": 0.2}}})


def test_close_is_idempotent():
    e = make()
    e.close()
    e.close()
    with pytest.raises(RuntimeError, match="closed"):
        e.unwrapped.step(np.zeros(2, np.float32))


def _place(env: gym.Env, x: float, y: float, yaw: float, pan_offset: float = 0.0) -> None:
    """Teleport the robot (after a reset), the head at the best view plus ``pan_offset`` rad."""
    inner = env.unwrapped
    pan, tilt = inner._tracker.target(np.array([x, y, inner.scenario.camera.mount_height]))
    inner.world.reset(x, y, yaw, pan + pan_offset, tilt)
    inner._reset_episode_state(inner.world.state())


def test_success_terminates_with_bonus(env):
    env.reset(seed=0)
    gx, gy = env.unwrapped.scenario.goal
    _place(env, gx, gy - 0.05, 1.57)
    _, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    assert terminated and not truncated and info["is_success"]
    assert info["rewards"]["success"] > 0 and reward > 0


def test_leaving_the_workspace_terminates(env):
    env.reset(seed=0)
    xmin, ymin, xmax, ymax = env.unwrapped.scenario.workspace
    _place(env, xmax - 0.02, 0.0, 0.0)
    _, _, terminated, _, info = env.step(np.array([1.0, 0.0], np.float32))
    assert terminated and info["out_of_workspace"] and info["rewards"]["collision"] < 0


def test_consecutive_out_of_view_terminates_when_enabled():
    e = make(termination={"max_consecutive_out_of_view": 1})
    try:
        e.reset(seed=0)
        x, y, yaw = e.unwrapped.scenario.start
        _place(e, x, y, yaw, pan_offset=np.pi)      # head looking away from the markers
        _, _, terminated, _, info = e.step(np.zeros(2, np.float32))
        assert info["cost"] == 1.0 and info["visible_fraction"] < 1.0
        assert terminated and info["lost_view"]
    finally:
        e.close()


def test_registered_time_limit_truncates(env):
    env.reset(seed=0)
    for k in range(MAX_EPISODE_STEPS):
        _, _, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
        assert not terminated
    assert truncated


def test_wrapped_env_runs_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = make()
        try:
            e.reset(seed=0)
            e.step(e.action_space.sample())
            e.render()
        finally:
            e.close()


def test_tracker_field_is_close_to_best_view(env):
    """The interpolated best-view field loses at most a few px of margin against best_view."""
    from fovgym.camera import margins, project
    from fovgym.visibility import best_view

    inner = env.unwrapped
    sc = inner.scenario
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = sc.workspace
    xy = np.column_stack([rng.uniform(xmin, xmax, 40), rng.uniform(ymin, ymax, 40)])
    centres = np.column_stack([xy, np.full(len(xy), sc.camera.mount_height)])
    best = best_view(sc.camera, sc.feature_points(), centres)
    for (x, y), centre, m_best in zip(xy, centres, best.margin):
        if m_best < 20.0:        # near or inside RNA the best view is ill-conditioned
            continue
        pan, tilt = inner._tracker.target(np.array([x, y, inner.scenario.camera.mount_height]))
        m = margins(sc.camera, project(sc.camera, sc.feature_points(), centre, pan, tilt)).smallest()
        assert m >= m_best - 10.0, (x, y, m, m_best)
