"""``fovgym bench vector``: the native batched env beside the PyBullet env, in one run."""

from __future__ import annotations

import statistics
import time
from typing import TYPE_CHECKING

from fovgym.bench.measure import ENV_STEPS, env_steps_per_second, make_fovnav, make_fovnav_id, native_steps_per_second

if TYPE_CHECKING:
    import argparse

VECTOR_SIZES = (1, 16, 64, 256)
"""Sub-env counts of the FovNav-v0 rows of ``fovgym bench vector``."""
TRAIN_ENV_ID = "fovgym/FovNavRandom-v0"
TRAIN_CONFIG = {"observation": {"rna": "sdf"}, "layout": {"pool_size": 32}}
"""The env of the training rows: random layouts from a 32-layout pool, the RNA as a signed distance."""
ADAPTER_SIZES = (32, 128, 256)
"""Sub-env counts of the raw env / NativeVecEnv rows."""
PPO_SIZES = (32, 128)
"""Sub-env counts of the SB3 PPO rows (the shipped recipe's 32 and the retuned recipe's 128)."""
PPO_ROLLOUT = 4096
"""Env steps per PPO rollout (n_steps = PPO_ROLLOUT / n_envs)."""
PPO_SETTINGS = {"old (batch 1024, 10 epochs)": {"batch_size": 1024, "n_epochs": 10},
                "new (batch 2048, 8 epochs, fused Adam)": {"batch_size": 2048, "n_epochs": 8, "fused": True}}
"""SB3 PPO settings timed side by side: the shipped recipe's update and the retuned one's."""
PER_CALL_SIZES = (1, 32)
"""Sub-env counts at which the batched step's per-call cost is reported."""
BENCH_STEPS = 200
"""Vector steps per timed repeat of the batched rows."""
RANDOM_VERSION_STEPS = 600
"""Vector steps per timed repeat of the FovNavRandom-v1/-v2 rows: random-action episodes end
within a few steps there, and 200 steps left the v2/v1 ratio varying by +-0.1 between turns
(a sub-env's first layouts are dear)."""


def _ppo_steps_per_second(n_envs: int, batch_size: int, n_epochs: int, fused: bool = False,
                          rollouts: int = 2) -> float:
    """Env steps/s of plain SB3 PPO (no VecNormalize, no callbacks; [64, 64] MLP, 1 torch
    thread) on the training env through NativeVecEnv, over ``rollouts`` rollouts of
    PPO_ROLLOUT env steps, each with its update, after one warm-up rollout."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    import fovgym  # noqa: F401
    from fovgym.rl.sb3_model import without_log_files
    from fovgym.rl.sb3_vec import NativeVecEnv

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        venv = NativeVecEnv(gym.make_vec(TRAIN_ENV_ID, num_envs=n_envs, vectorization_mode="vector_entry_point",
                                         autoreset_mode="SameStep", config=TRAIN_CONFIG))
        n_steps = PPO_ROLLOUT // n_envs
        policy_kwargs = {"net_arch": [64, 64], **({"optimizer_kwargs": {"fused": True}} if fused else {})}
        model = without_log_files(PPO("MultiInputPolicy", venv, n_steps=n_steps, batch_size=batch_size,
                                      n_epochs=n_epochs, seed=0, device="cpu", policy_kwargs=policy_kwargs, verbose=0))
        model.learn(n_steps * n_envs)                       # warm-up rollout and update
        start = time.perf_counter()
        model.learn(rollouts * n_steps * n_envs, reset_num_timesteps=False)
        rate = rollouts * n_steps * n_envs / (time.perf_counter() - start)
        venv.close()
        return rate
    finally:
        torch.set_num_threads(threads)


def _per_call_ms(env_id: str, n_envs: int, config: dict | None = None, steps: int = 300, repeats: int = 3) -> float:
    """Median wall time of one batched step with ``n_envs`` sub-envs, ms."""
    return n_envs / native_steps_per_second(env_id, n_envs, steps, repeats, config, autoreset="SameStep") * 1e3


def _native_kb_per_sub_env(small: int = 16, large: int = 256) -> float:
    """Memory per extra sub-env of the native env, KB: the Python/numpy allocations
    (tracemalloc) live in an env made, reset and stepped 20 times with ``large`` sub-envs,
    less those with ``small``, over (large - small). RSS is too coarse for this: a sub-env
    costs a few KB."""
    import gc
    import tracemalloc

    import gymnasium as gym

    import fovgym  # noqa: F401

    def held(n: int) -> int:
        gc.collect()
        tracemalloc.start()
        venv = gym.make_vec("fovgym/FovNav-v0", num_envs=n, vectorization_mode="vector_entry_point")
        venv.reset(seed=0)
        for _ in range(20):
            venv.step(venv.action_space.sample())
        size, _ = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        venv.close()
        return size

    held(small)                                            # warm caches (region, field, tables)
    return (held(large) - held(small)) / (large - small) / 1024.0


def _prepare_training_pool() -> None:
    """Build (or read from the cache) the training env's layout pool before any timing."""
    from fovgym.envs.config import config_for
    from fovgym.envs.layout_source import prepare_pool
    for env_id in (TRAIN_ENV_ID, TRAIN_ENV_ID.replace("-v0", "-v1"), TRAIN_ENV_ID.replace("-v0", "-v2")):
        prepare_pool(config_for(env_id, "random", TRAIN_CONFIG), progress=False)


def _random_versions(n: int, v0_rate: float) -> list[tuple[str, str]]:
    """FovNavRandom-v1 and -v2 beside -v0 (raw, same-step autoreset, the training config),
    each measured in three turns of :data:`RANDOM_VERSION_STEPS` steps, medians: v2 adds the
    scan, a camera per layout and up to 6 obstacles (target: v2 >= 80% of v1)."""
    ids = [TRAIN_ENV_ID.replace("-v0", f"-v{k}") for k in (1, 2)]
    rates = {i: [] for i in ids}
    for _ in range(3):
        for env_id in ids:
            rates[env_id].append(native_steps_per_second(env_id, n, RANDOM_VERSION_STEPS, config=TRAIN_CONFIG,
                                                         autoreset="SameStep"))
    v1, v2 = (statistics.median(rates[i]) for i in ids)
    return [(f"{ids[0]} raw batched env, {n} sub-envs", f"{v1:,.0f} steps/s"),
            (f"batched FovNavRandom-v1 / v0 at {n} (target >= 0.80)", f"{v1 / v0_rate:.2f}"),
            (f"{ids[1]} raw batched env, {n} sub-envs", f"{v2:,.0f} steps/s"),
            (f"batched FovNavRandom-v2 / v1 at {n} (target >= 0.80)", f"{v2 / v1:.2f}")]


def run(args: "argparse.Namespace | None" = None) -> list[tuple[str, str]]:
    """The native batched env beside the single PyBullet env, in one run: FovNav-v0 at N = 1,
    16, 64, 256 sub-envs; the batched step's per-call cost; on the training env
    (FovNavRandom-v0, 32-layout pool, rna: sdf) the raw env, the SB3 adapter (NativeVecEnv)
    and plain SB3 PPO with their ratios to the raw env; the camera model (v1) beside v0,
    PyBullet and batched; memory per sub-env. Targets (issues #11, #19, #21): >= 100,000
    steps/s at 256 sub-envs and >= 20x the PyBullet env; the per-call cost at 32 sub-envs
    halved (issue #21: 5.2 ms then); the adapter >= 90% of the raw env at 32 and 256; SB3 PPO
    >= 40% of the raw env at the recipe's n_envs; batched v1 >= 80% of v0's steps/s."""
    _prepare_training_pool()
    v1_id = {"fovgym/FovNav-v0": "fovgym/FovNav-v1", TRAIN_ENV_ID: TRAIN_ENV_ID.replace("-v0", "-v1")}
    single = env_steps_per_second(make_fovnav, steps=ENV_STEPS // 4, repeats=3)
    single_v1 = env_steps_per_second(lambda: make_fovnav_id("fovgym/FovNav-v1"), steps=ENV_STEPS // 4, repeats=3)
    rows = [("FovNav-v0, PyBullet env, 1 process (median of 3)", f"{single:,.0f} steps/s"),
            ("FovNav-v1, PyBullet env, 1 process (median of 3)", f"{single_v1:,.0f} steps/s"),
            ("PyBullet env v1 / v0", f"{single_v1 / single:.2f}")]
    rates = {}
    for n in VECTOR_SIZES:
        rates[n] = native_steps_per_second("fovgym/FovNav-v0", n, BENCH_STEPS)
        rows.append((f"FovNav-v0 native batched env, {n} sub-envs", f"{rates[n]:,.0f} steps/s"))
    big = VECTOR_SIZES[-1]
    rows.append((f"native at {big} / PyBullet env (target >= 20x)", f"{rates[big] / single:.1f}x"))
    rows.append((f"native at {big} against the 100,000 steps/s target", f"{rates[big] / 1e5:.0%}"))
    v1_fixed = native_steps_per_second(v1_id["fovgym/FovNav-v0"], big, BENCH_STEPS)
    rows.append((f"FovNav-v1 native batched env, {big} sub-envs", f"{v1_fixed:,.0f} steps/s"))
    rows.append((f"batched FovNav-v1 / v0 at {big} (target >= 0.80)", f"{v1_fixed / rates[big]:.2f}"))
    for n in PER_CALL_SIZES:
        per_call = _per_call_ms(TRAIN_ENV_ID, n, TRAIN_CONFIG)
        rows.append((f"batched step per call, {TRAIN_ENV_ID}, {n} sub-envs", f"{per_call:.2f} ms"))
    raw, adapted = {}, {}
    for n in ADAPTER_SIZES:
        raw[n] = native_steps_per_second(TRAIN_ENV_ID, n, BENCH_STEPS, config=TRAIN_CONFIG, autoreset="SameStep")
        adapted[n] = native_steps_per_second(TRAIN_ENV_ID, n, BENCH_STEPS, config=TRAIN_CONFIG, adapter=True)
        rows.append((f"{TRAIN_ENV_ID} raw batched env (same-step autoreset), {n} sub-envs", f"{raw[n]:,.0f} steps/s"))
        rows.append((f"  {n} sub-envs through NativeVecEnv (ratio to raw; target >= 0.90)",
                     f"{adapted[n]:,.0f} steps/s ({adapted[n] / raw[n]:.2f})"))
    for n in PPO_SIZES:
        for label, kw in PPO_SETTINGS.items():
            ppo = _ppo_steps_per_second(n, **kw)
            rows.append((f"  plain SB3 PPO, {n} envs x {PPO_ROLLOUT // n} steps, {label} (ratio to raw; "
                         "target >= 0.40)", f"{ppo:,.0f} steps/s ({ppo / raw[n]:.2f})"))
    rows += _random_versions(big, raw[big])
    rows.append(("memory per native sub-env (allocations held, 16 -> 256)", f"{_native_kb_per_sub_env():.1f} KB"))
    return rows


