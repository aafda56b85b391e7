"""``fovgym bench env``: the PyBullet env FovNav-v0 (plain, with image observations, 4 envs in
SB3's SubprocVecEnv) beside panda-gym's PandaReach-v3 measured in the same run (the ``bench``
extra), and the memory per env. Target: FovNav-v0 >= 5x PandaReach-v3's steps/s, <= 250 MB
per env."""

from __future__ import annotations

import statistics
import time
from typing import TYPE_CHECKING

import numpy as np

from fovgym.bench.measure import ENV_REPEATS, ENV_STEPS, env_steps_per_second, make_fovnav, quiet_stdout, rss_mb

if TYPE_CHECKING:
    import argparse

VEC_ENVS = 4
"""Envs in the SubprocVecEnv benchmark."""


def _make_image_fovnav() -> object:
    return make_fovnav({"observation": {"image": True, "image_width": 64, "image_height": 64}})


def _vec_steps_per_second(n_envs: int = VEC_ENVS, steps: int = ENV_STEPS // 2, repeats: int = 3) -> float:
    """Median total env steps/s of ``n_envs`` FovNav-v0 in SB3's SubprocVecEnv (spawn)."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([make_fovnav] * n_envs, start_method="spawn")
    try:
        vec.seed(0)
        vec.reset()
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1.0, 1.0, (steps, n_envs, 2)).astype(np.float32)
        rates = []
        for _ in range(repeats + 1):
            t = time.perf_counter()
            for a in actions:
                vec.step(a)                                 # SB3 resets finished envs itself
            rates.append(steps * n_envs / (time.perf_counter() - t))
        return statistics.median(rates[1:])
    finally:
        vec.close()


def _mb_per_env(count: int = 8) -> float:
    """RSS growth per additional FovNav-v0 (made, reset and stepped), MB, after one warm env."""
    import gc

    warm = make_fovnav()
    warm.reset(seed=0)
    gc.collect()
    before = rss_mb()
    envs = []
    for i in range(count):
        env = make_fovnav()
        env.reset(seed=i)
        for _ in range(10):
            env.step(env.action_space.sample())
        envs.append(env)
    gc.collect()
    grown = (rss_mb() - before) / count
    for env in envs + [warm]:
        env.close()
    return grown


def _make_panda() -> object:
    import gymnasium as gym
    with quiet_stdout():
        import panda_gym  # noqa: F401  (registers PandaReach-v3)
        return gym.make("PandaReach-v3")


def _panda_steps_per_second() -> float | None:
    """Median steps/s of panda-gym's PandaReach-v3, or None when panda-gym is missing."""
    try:
        with quiet_stdout():
            import panda_gym  # noqa: F401  (registers PandaReach-v3)
    except ImportError:
        return None
    return env_steps_per_second(_make_panda)


def run(args: "argparse.Namespace | None" = None) -> list[tuple[str, str]]:
    """FovNav-v0 steps/s (no rendering; 64x64 image observations; 4 envs in SubprocVecEnv)
    beside PandaReach-v3 measured in the same run, and RSS per env."""
    plain = env_steps_per_second(make_fovnav)
    panda = _panda_steps_per_second()
    image = env_steps_per_second(_make_image_fovnav, steps=ENV_STEPS // 4)
    vec = _vec_steps_per_second()
    mb = _mb_per_env()
    rows = [(f"FovNav-v0, 1 process, no rendering (median of {ENV_REPEATS})", f"{plain:,.0f} steps/s")]
    if panda is None:
        rows.append(("PandaReach-v3", "panda-gym not installed: pip install -e '.[bench]' for the ratio"))
    else:
        rows.append((f"PandaReach-v3, 1 process (median of {ENV_REPEATS})", f"{panda:,.0f} steps/s"))
        rows.append(("FovNav-v0 / PandaReach-v3 (target >= 5x)", f"{plain / panda:.1f}x"))
    rows.append(("FovNav-v0 with 64x64 image observations", f"{image:,.0f} steps/s"))
    rows.append((f"FovNav-v0, {VEC_ENVS} envs in SubprocVecEnv (spawn), total", f"{vec:,.0f} steps/s"))
    rows.append(("memory per FovNav-v0 env (RSS growth, target <= 250 MB)", f"{mb:.1f} MB"))
    return rows


