"""FovNav envs in vector envs and across processes: the same seed gives the same
trajectory in another process; SyncVectorEnv, AsyncVectorEnv and SB3's SubprocVecEnv
(spawn) run them."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from support import TESTS, make_env, trajectory_hash

import fovgym  # noqa: F401  (registers the ids)
from fovgym.envs import FOVNAV_ID, FOVNAV_PANTILT_ID, FOVNAV_RANDOM_ID


@pytest.mark.parametrize("env_id", [FOVNAV_ID, FOVNAV_PANTILT_ID, FOVNAV_RANDOM_ID])
def test_same_seed_same_trajectory_in_one_process(env_id):
    assert trajectory_hash(env_id, 5) == trajectory_hash(env_id, 5)
    assert trajectory_hash(env_id, 5, steps=20) != trajectory_hash(env_id, 6, steps=20)


@pytest.mark.parametrize("env_id", [FOVNAV_ID, FOVNAV_RANDOM_ID])
def test_same_seed_same_trajectory_across_processes(env_id):
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import support; "
            f"print(support.trajectory_hash({env_id!r}, 7))")
    here = str(TESTS)
    out = subprocess.run([sys.executable, "-c", code, here], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == trajectory_hash(env_id, 7)


def _run_vector(vec: gym.vector.VectorEnv, steps: int = 30) -> None:
    obs, infos = vec.reset(seed=0)
    assert vec.single_observation_space.contains({k: v[0] for k, v in obs.items()})
    vec.action_space.seed(0)
    for _ in range(steps):
        obs, rewards, terminated, truncated, infos = vec.step(vec.action_space.sample())
        assert np.all(np.isfinite(rewards)) and rewards.shape == (vec.num_envs,)
        for i in range(vec.num_envs):
            assert vec.single_observation_space.contains({k: v[i] for k, v in obs.items()})
        assert "cost" in infos and infos["cost"].shape == (vec.num_envs,)


def test_sync_vector_env():
    vec = gym.vector.SyncVectorEnv([lambda: make_env(FOVNAV_ID)] * 2)
    try:
        _run_vector(vec)
    finally:
        vec.close()


def test_async_vector_env():
    vec = gym.vector.AsyncVectorEnv([lambda: make_env(FOVNAV_RANDOM_ID)] * 2)
    try:
        _run_vector(vec)
    finally:
        vec.close()


def test_async_vector_env_spawn():
    from functools import partial
    vec = gym.vector.AsyncVectorEnv([partial(make_env, FOVNAV_PANTILT_ID)] * 2, context="spawn")
    try:
        _run_vector(vec, steps=10)
    finally:
        vec.close()


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_sb3_subproc_vec_env_spawn():
    from functools import partial

    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([partial(make_env, FOVNAV_ID)] * 2, start_method="spawn")
    try:
        vec.seed(0)
        obs = vec.reset()
        assert obs["state"].shape == (2, 13)
        for _ in range(20):
            actions = np.stack([vec.action_space.sample() for _ in range(2)])
            obs, rewards, dones, infos = vec.step(actions)
            assert np.all(np.isfinite(rewards)) and len(infos) == 2
            assert all("is_success" in info for info in infos)
    finally:
        vec.close()
