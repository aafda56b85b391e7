"""The native batched env (fovgym.envs.vector): the single env's spaces, seeding like
SyncVectorEnv, trajectories that follow the PyBullet env, exact margins, autoreset modes,
clear errors, and Stable-Baselines3 on top of it (fovgym.rl.sb3_vec)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fovgym
from fovgym.core.errors import ConfigError
from fovgym.envs import (
    ENV_IDS,
    FOVNAV_ID,
    FOVNAV_PANTILT_ID,
    FOVNAV_RANDOM_ID,
    FOVNAV_RANDOM_V1_ID,
    FOVNAV_RANDOM_V2_ID,
)
from fovgym.envs.vector import FovNavVectorEnv
from fovgym.geometry.camera import margins, project

FAST = {"rna": {"resolution": 0.1}}
RANDOM = {"layout": {"pool_size": 8}}


def config_for(env_id: str) -> dict:
    return RANDOM if env_id in (FOVNAV_RANDOM_ID, FOVNAV_RANDOM_V1_ID) else FAST


def make_native(env_id: str, n: int, **kwargs) -> FovNavVectorEnv:
    kwargs.setdefault("config", config_for(env_id))
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_make_vec_gives_the_native_env_with_the_single_env_spaces(env_id):
    venv = make_native(env_id, 4)
    single = gym.make(env_id, config=config_for(env_id))
    try:
        assert isinstance(venv, FovNavVectorEnv) and venv.num_envs == 4
        assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        assert venv.single_observation_space == single.observation_space
        assert venv.single_action_space == single.action_space
        obs, info = venv.reset(seed=0)
        _, single_info = single.reset(seed=0)
        assert set(obs) == set(single.observation_space.spaces)
        assert all(venv.single_observation_space.contains({k: v[i] for k, v in obs.items()}) for i in range(4))
        assert {k for k in info if not k.startswith("_")} == set(single_info)
        assert set(info["rewards"]) >= set(single_info["rewards"])
        assert venv.max_episode_steps == single.spec.max_episode_steps
    finally:
        venv.close()
        single.close()


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_sub_env_i_starts_where_the_single_env_starts_with_seed_s_plus_i(env_id):
    venv = make_native(env_id, 3)
    _, info = venv.reset(seed=40)
    for i in range(3):
        single = gym.make(env_id, config=config_for(env_id))
        _, expected = single.reset(seed=40 + i)
        # the PyBullet env reads its pose back from the engine (float round-off only)
        np.testing.assert_allclose(info["pose"][i], expected["pose"], rtol=0, atol=1e-9)
        assert np.array_equal(info["goal"][i], expected["goal"]), i
        assert venv.scenarios[i].content_hash() == single.unwrapped.scenario.content_hash()
        np.testing.assert_allclose(info["pan_tilt"][i], expected["pan_tilt"], atol=1e-6)
        single.close()


def test_a_full_layout_bank_evicts_a_slot_no_sub_env_reads():
    """One env over a 12-layout pool: the bank holds 10 (2 n + 8), so cycling the pool evicts
    slots; a layout loaded again after eviction gives the same start as the first time."""
    venv = make_native(FOVNAV_RANDOM_ID, 1, config={"layout": {"pool_size": 12}})
    assert venv.unwrapped._bank.capacity == 10
    first = {}
    for seed in list(range(30)) + list(range(30)):
        obs, info = venv.reset(seed=seed)
        key = (seed, venv.scenarios[0].content_hash())
        if key in first:
            np.testing.assert_array_equal(obs["state"], first[key])
        first.setdefault(key, obs["state"].copy())
    assert len({k[1] for k in first}) > 10                         # more layouts than slots were used


CASES = [(FOVNAV_ID, name) for name in fovgym.shipped_scenarios()] + [(FOVNAV_RANDOM_ID, "random"),
                                                                       (FOVNAV_PANTILT_ID, "paper_sim")]


@pytest.mark.parametrize("env_id, scenario", CASES)
def test_batched_trajectories_follow_the_pybullet_env_for_200_steps(env_id, scenario):
    """Same seed, same actions: within 5 cm and 0.05 rad of the PyBullet env (a step after
    either ends its episode is not compared)."""
    n, steps = 2, 200
    kwargs = {} if env_id in (FOVNAV_RANDOM_ID, FOVNAV_RANDOM_V1_ID) else {"scenario": scenario}
    venv = make_native(env_id, n, **kwargs)
    venv.reset(seed=7)
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, size=(steps, n, venv.single_action_space.shape[0])).astype(np.float32)
    poses, ended = [], np.full(n, steps)
    for t in range(steps):
        _, _, terminated, truncated, info = venv.step(actions[t])
        poses.append(info["pose"].copy())
        ended = np.where((terminated | truncated) & (ended == steps), t, ended)
    poses = np.array(poses)
    for i in range(n):
        single = gym.make(env_id, config=config_for(env_id), **kwargs)
        single.reset(seed=7 + i)
        for t in range(steps):
            _, _, terminated, truncated, info = single.step(actions[t, i])
            if t <= ended[i]:
                gap = math.hypot(*(info["pose"][:2] - poses[t, i, :2]))
                turn = abs(math.remainder(info["pose"][2] - poses[t, i, 2], 2 * math.pi))
                assert gap < 0.05 and turn < 0.05, f"sub-env {i} step {t}: {gap:.3f} m, {turn:.3f} rad"
            if terminated or truncated:
                assert t >= ended[i] - 2 and t <= ended[i] + 2, (i, t, ended[i])
                break
        single.close()


def test_margins_are_the_camera_projection_at_the_reported_pose_and_in_rna_the_region():
    venv = make_native(FOVNAV_ID, 8)
    venv.reset(seed=3)
    rng = np.random.default_rng(2)
    region = fovgym.geometry.rna.exact_rna(venv.scenarios[0], resolution=0.1)
    points = venv.scenarios[0].feature_points()
    checked = 0
    for _ in range(40):
        _, _, _, _, info = venv.step(rng.uniform(-1, 1, size=(8, 2)))
        for i in range(8):
            m = margins(venv.camera, project(venv.camera, points, info["camera_centre"][i], *info["pan_tilt"][i]))
            np.testing.assert_allclose(info["margins"][i], [m.left, m.right, m.top, m.bottom], rtol=0, atol=1e-7)
            xy = info["pose"][i, :2]
            if abs(region.signed_distance(xy[None])[0]) > 0.05:           # the grid is exact off the boundary
                assert bool(info["in_rna"][i]) == bool(region.contains(xy[None])[0])
                checked += 1
    assert checked > 100


def test_next_step_autoreset_starts_the_new_episode_on_the_following_step():
    venv = make_native(FOVNAV_ID, 2, max_episode_steps=5)
    venv.reset(seed=0)
    zero = np.zeros((2, 2), np.float32)
    for _ in range(4):
        _, _, terminated, truncated, _ = venv.step(zero)
        assert not truncated.any()
    _, _, terminated, truncated, info = venv.step(zero)
    assert truncated.all() and not terminated.any()
    obs, reward, terminated, truncated, info = venv.step(zero)      # the reset step
    assert np.all(reward == 0.0) and not (terminated | truncated).any()
    assert np.all(info["rewards"]["progress"] == 0.0)


def test_same_step_autoreset_keeps_the_final_observation():
    venv = make_native(FOVNAV_ID, 2, max_episode_steps=3, autoreset_mode="SameStep")
    first, _ = venv.reset(seed=0)
    zero = np.zeros((2, 2), np.float32)
    for _ in range(2):
        venv.step(zero)
    obs, _, _, truncated, info = venv.step(zero)
    assert truncated.all() and info["_final_obs"].all()
    assert info["final_obs"]["state"].shape == obs["state"].shape
    assert not np.allclose(info["final_obs"]["state"], obs["state"])     # obs is the new episode's first
    assert info["final_info"]["pose"].shape == (2, 3) and np.all(info["rewards"]["time"] == 0.0)
    assert np.allclose(obs["state"][:, 4:6], 0.0) and not np.allclose(first["state"], obs["state"])


def test_same_step_autoreset_observes_the_reset_sub_envs_as_a_full_observation_would():
    """The step re-observes only the sub-envs it reset; every row, obs and info, is what a full
    observation of the new state gives (v2: the scan, the camera channel, cameras per layout)."""
    venv = make_native(FOVNAV_RANDOM_V2_ID, 8, max_episode_steps=5, autoreset_mode="SameStep",
                       config={"layout": {"pool_size": 4}})
    venv.reset(seed=3)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (12, 8, 2))
    resets = 0
    for a in actions:
        obs, _, terminated, truncated, info = venv.step(a)
        resets += int((terminated | truncated).sum())
        full, view = venv.unwrapped._observe()
        assert obs.keys() == full.keys() and "scan" in obs
        for key in obs:
            np.testing.assert_array_equal(obs[key], full[key], err_msg=key)
        np.testing.assert_array_equal(info["margins"], view["margins"])
        np.testing.assert_array_equal(info["visible"], view["visible"])
    assert resets >= 8


def test_bad_input_is_named():
    with pytest.raises(ConfigError, match="observation.image.*PyBullet env"):
        make_native(FOVNAV_ID, 2, config={"observation": {"image": True}})
    with pytest.raises(ValueError, match="render_mode"):
        make_native(FOVNAV_ID, 2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="num_envs"):
        FovNavVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="autoreset_mode"):
        make_native(FOVNAV_ID, 2, autoreset_mode="sometimes")
    venv = make_native(FOVNAV_ID, 2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 2)))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        venv.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"sub-envs \[1\]"):
        venv.step(np.array([[0.0, 0.0], [np.nan, 0.0]]))
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"config": {}})


def test_stable_baselines3_ppo_learns_on_the_native_env_through_the_adapter():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from fovgym.rl.sb3_model import without_log_files
    from fovgym.rl.sb3_vec import NativeVecEnv

    venv = NativeVecEnv(make_native(FOVNAV_ID, 8, max_episode_steps=20, autoreset_mode="SameStep"))
    venv.seed(5)
    obs = venv.reset()
    assert obs["state"].shape == (8, 13)
    venv.step_async(np.zeros((8, 2), np.float32))
    _, _, dones, infos = venv.step_wait()
    assert len(infos) == 8 and not dones.any() and "is_success" in infos[0]
    for _ in range(19):
        venv.step_async(np.zeros((8, 2), np.float32))
        _, _, dones, infos = venv.step_wait()
    assert dones.all() and infos[0]["TimeLimit.truncated"] and "terminal_observation" in infos[0]
    assert venv.get_attr("scenario", [0])[0].name == "paper_sim"
    model = PPO("MultiInputPolicy", VecNormalize(venv), n_steps=16, batch_size=64, n_epochs=1, device="cpu", seed=0)
    without_log_files(model).learn(256)
    assert model.num_timesteps == 256
    with pytest.raises(ValueError, match="SameStep"):
        NativeVecEnv(make_native(FOVNAV_ID, 2))
