"""Benchmarks (``fovgym bench geometry|rna|env|vector``): medians measured side by side in one run.

Run as ``fovgym bench geometry`` or ``python -m fovgym.bench geometry``. Targets from the
issues: best_view >= 50,000 centres/s for 10 points and <= 1 ms for one centre; analytic_rna
<= 5 ms; exact_rna at 5 cm on paper_sim <= 0.5 s cold and a fresh random layout (region and
tracker field) <= 0.3 s; FovNav-v0 >= 5x the steps/s of panda-gym's PandaReach-v3 without
rendering, <= 250 MB RSS per env; the native batched env >= 100,000 steps/s at 256 sub-envs
and >= 20x the PyBullet env.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import time
from typing import Callable

import numpy as np

from fovgym.bench.train import bench_train
from fovgym.geometry.camera import margins, project
from fovgym.core.errors import ConfigError
from fovgym.geometry.scenario import load_scenario
from fovgym.core.timing import median_seconds
from fovgym.geometry.visibility import best_view


def rss_mb() -> float:
    """Resident set size of this process, MB (Linux /proc; else the peak from getrusage)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0


def bench_geometry(repeats: int = 5) -> list[tuple[str, str]]:
    """project + margins; best_view over 19,000 random centres (6 m x 8 m at 5 cm) and
    for one centre at a time (target issue #12: >= 50,000 centres/s, <= 1 ms)."""
    sc = load_scenario("paper_sim")
    points = sc.feature_points()                                  # 10 points
    cam = sc.camera
    centre = np.array([2.2, -1.8, cam.mount_height])
    t_project = median_seconds(lambda: margins(cam, project(cam, points, centre, 1.9, 0.2)), 2000)
    rng = np.random.default_rng(0)
    m = 19_000                                                    # 6 m x 8 m at 5 cm
    centres = np.column_stack([rng.uniform(-1, 5, m), rng.uniform(-3, 5, m), np.full(m, cam.mount_height)])
    t_best = median_seconds(lambda: best_view(cam, points, centres), repeats)
    singles = iter(np.tile(centres[:200], (20, 1)))
    best_view(cam, points, centres[0])                            # warm (hull of the points)
    t_one = median_seconds(lambda: best_view(cam, points, next(singles)), 400)
    return [("project + margins, 10 points (median)", f"{t_project * 1e6:.1f} us"),
            (f"best_view, 10 points, {m} centres (median of {repeats})", f"{t_best:.2f} s"),
            ("best_view throughput (target >= 50,000 centres/s)", f"{m / t_best:,.0f} centres/s"),
            ("best_view, one centre per call (median of 400; target <= 1 ms)", f"{t_one * 1e3:.2f} ms")]


def bench_rna(repeats: int = 3) -> list[tuple[str, str]]:
    """analytic and exact regions of paper_sim; a fresh random layout made ready as the
    env makes it (exact region at the layout resolution and the tracker's best-view
    field), target issue #12: exact_rna cold <= 0.5 s, random layout <= 0.3 s."""
    from fovgym.envs.head import RANDOM_FIELD_RESOLUTION
    from fovgym.layouts import LayoutSettings, draw_layout, layout_scenario
    from fovgym.geometry.rna import analytic_rna, exact_rna
    from fovgym.control.tracking import BestViewField

    sc = load_scenario("paper_sim")                               # 6 m x 8 m workspace
    t_analytic = median_seconds(lambda: analytic_rna(sc), 50)
    t_cold = median_seconds(lambda: exact_rna(sc, resolution=0.05, use_cache=False), repeats)
    exact_rna(sc, resolution=0.05)
    from fovgym.geometry.rna import exact as exact_module
    t_memory = median_seconds(lambda: exact_rna(sc, resolution=0.05), 50)

    def from_disk():
        exact_module._MEMORY.clear()
        exact_rna(sc, resolution=0.05)

    t_disk = median_seconds(from_disk, 20)
    settings = LayoutSettings()
    rng = np.random.default_rng(12)
    layouts = 9

    def fresh_layout():
        layout = layout_scenario(settings, draw_layout(rng, settings))
        exact_rna(layout, resolution=settings.resolution, use_cache=False)
        BestViewField.compute(layout, RANDOM_FIELD_RESOLUTION)

    t_layout = median_seconds(fresh_layout, layouts)
    return [("analytic_rna paper_sim (median)", f"{t_analytic * 1e3:.2f} ms"),
            (f"exact_rna 5 cm cold (median of {repeats}; target <= 0.5 s)", f"{t_cold:.2f} s"),
            ("exact_rna from the on-disk cache (median)", f"{t_disk * 1e3:.2f} ms"),
            ("exact_rna from the in-process cache (median)", f"{t_memory * 1e6:.1f} us"),
            (f"fresh random layout: exact region + best-view field (median of {layouts}; "
             "target <= 0.3 s)", f"{t_layout:.2f} s")]


# ---------------------------------------------------------------------------- env
ENV_STEPS = 2000
"""Steps per timed repeat of the single-process env benchmarks."""
ENV_REPEATS = 5
"""Timed repeats; the median is reported."""
VEC_ENVS = 4
"""Envs in the SubprocVecEnv benchmark."""


def _env_steps_per_second(make: Callable[[], object], steps: int = ENV_STEPS, repeats: int = ENV_REPEATS,
                          seed: int = 0) -> float:
    """Median env steps/s of one env (random actions drawn up front, resets included)."""
    env = make()
    try:
        env.reset(seed=seed)
        actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps,) + env.action_space.shape)
        actions = actions.astype(env.action_space.dtype)
        rates = []
        for _ in range(repeats + 1):                       # the first repeat warms up
            t = time.perf_counter()
            for a in actions:
                _, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    env.reset()
            rates.append(steps / (time.perf_counter() - t))
        return statistics.median(rates[1:])
    finally:
        env.close()


def _make_fovnav(config: dict | None = None) -> object:
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    return gym.make("fovgym/FovNav-v0", scenario="paper_sim", config=config or {})


def _make_fovnav_id(env_id: str) -> object:
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    return gym.make(env_id, scenario="paper_sim")


def _make_image_fovnav() -> object:
    return _make_fovnav({"observation": {"image": True, "image_width": 64, "image_height": 64}})


def _vec_steps_per_second(n_envs: int = VEC_ENVS, steps: int = ENV_STEPS // 2, repeats: int = 3) -> float:
    """Median total env steps/s of ``n_envs`` FovNav-v0 in SB3's SubprocVecEnv (spawn)."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([_make_fovnav] * n_envs, start_method="spawn")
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

    warm = _make_fovnav()
    warm.reset(seed=0)
    gc.collect()
    before = rss_mb()
    envs = []
    for i in range(count):
        env = _make_fovnav()
        env.reset(seed=i)
        for _ in range(10):
            env.step(env.action_space.sample())
        envs.append(env)
    gc.collect()
    grown = (rss_mb() - before) / count
    for env in envs + [warm]:
        env.close()
    return grown


@contextlib.contextmanager
def _quiet_stdout():
    """Silence file descriptor 1 (PyBullet's C code prints its connection options there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _make_panda() -> object:
    import gymnasium as gym
    with _quiet_stdout():
        import panda_gym  # noqa: F401  (registers PandaReach-v3)
        return gym.make("PandaReach-v3")


def _panda_steps_per_second() -> float | None:
    """Median steps/s of panda-gym's PandaReach-v3, or None when panda-gym is missing."""
    try:
        with _quiet_stdout():
            import panda_gym  # noqa: F401  (registers PandaReach-v3)
    except ImportError:
        return None
    return _env_steps_per_second(_make_panda)


def bench_env() -> list[tuple[str, str]]:
    """FovNav-v0 steps/s (no rendering; 64x64 image observations; 4 envs in SubprocVecEnv)
    beside PandaReach-v3 measured in the same run, and RSS per env."""
    plain = _env_steps_per_second(_make_fovnav)
    panda = _panda_steps_per_second()
    image = _env_steps_per_second(_make_image_fovnav, steps=ENV_STEPS // 4)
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


def _native_steps_per_second(env_id: str, n_envs: int, steps: int = BENCH_STEPS, repeats: int = 3,
                             config: dict | None = None, adapter: bool = False,
                             autoreset: str = "NextStep") -> float:
    """Median total steps/s of the native batched env with ``n_envs`` sub-envs (random
    actions drawn up front; finished sub-envs autoreset on the next step), or, with
    ``adapter``, of the same env through :class:`fovgym.rl.sb3_vec.NativeVecEnv` (same-step
    autoreset, SB3's conventions). ``autoreset``: the raw env's mode."""
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", config=config or {},
                        autoreset_mode="SameStep" if adapter else autoreset)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, n_envs, venv.single_action_space.shape[0]))
    if adapter:
        from fovgym.rl.sb3_vec import NativeVecEnv
        vec = NativeVecEnv(venv)
        vec.seed(0)
        vec.reset()
        actions = actions.astype(np.float32)
        step = vec.step
    else:
        venv.reset(seed=0)
        step = venv.step
    rates = []
    for _ in range(repeats + 1):                           # the first repeat warms up
        start = time.perf_counter()
        for a in actions:
            step(a)
        rates.append(steps * n_envs / (time.perf_counter() - start))
    venv.close()
    return statistics.median(rates[1:])


def _ppo_steps_per_second(n_envs: int, batch_size: int, n_epochs: int, fused: bool = False,
                          rollouts: int = 2) -> float:
    """Env steps/s of plain SB3 PPO (no VecNormalize, no callbacks; [64, 64] MLP, 1 torch
    thread) on the training env through NativeVecEnv, over ``rollouts`` rollouts of
    PPO_ROLLOUT env steps, each with its update, after one warm-up rollout."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    import fovgym  # noqa: F401
    from fovgym.rl.sb3_vec import NativeVecEnv

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        venv = NativeVecEnv(gym.make_vec(TRAIN_ENV_ID, num_envs=n_envs, vectorization_mode="vector_entry_point",
                                         autoreset_mode="SameStep", config=TRAIN_CONFIG))
        n_steps = PPO_ROLLOUT // n_envs
        policy_kwargs = {"net_arch": [64, 64], **({"optimizer_kwargs": {"fused": True}} if fused else {})}
        model = PPO("MultiInputPolicy", venv, n_steps=n_steps, batch_size=batch_size, n_epochs=n_epochs, seed=0,
                    device="cpu", policy_kwargs=policy_kwargs, verbose=0)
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
    return n_envs / _native_steps_per_second(env_id, n_envs, steps, repeats, config, autoreset="SameStep") * 1e3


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
    for env_id in (TRAIN_ENV_ID, TRAIN_ENV_ID.replace("-v0", "-v1")):
        prepare_pool(config_for(env_id, "random", TRAIN_CONFIG), progress=False)


def bench_vector() -> list[tuple[str, str]]:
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
    single = _env_steps_per_second(_make_fovnav, steps=ENV_STEPS // 4, repeats=3)
    single_v1 = _env_steps_per_second(lambda: _make_fovnav_id("fovgym/FovNav-v1"), steps=ENV_STEPS // 4, repeats=3)
    rows = [("FovNav-v0, PyBullet env, 1 process (median of 3)", f"{single:,.0f} steps/s"),
            ("FovNav-v1, PyBullet env, 1 process (median of 3)", f"{single_v1:,.0f} steps/s"),
            ("PyBullet env v1 / v0", f"{single_v1 / single:.2f}")]
    rates = {}
    for n in VECTOR_SIZES:
        rates[n] = _native_steps_per_second("fovgym/FovNav-v0", n)
        rows.append((f"FovNav-v0 native batched env, {n} sub-envs", f"{rates[n]:,.0f} steps/s"))
    big = VECTOR_SIZES[-1]
    rows.append((f"native at {big} / PyBullet env (target >= 20x)", f"{rates[big] / single:.1f}x"))
    rows.append((f"native at {big} against the 100,000 steps/s target", f"{rates[big] / 1e5:.0%}"))
    v1_fixed = _native_steps_per_second(v1_id["fovgym/FovNav-v0"], big)
    rows.append((f"FovNav-v1 native batched env, {big} sub-envs", f"{v1_fixed:,.0f} steps/s"))
    rows.append((f"batched FovNav-v1 / v0 at {big} (target >= 0.80)", f"{v1_fixed / rates[big]:.2f}"))
    for n in PER_CALL_SIZES:
        rows.append((f"batched step per call, {TRAIN_ENV_ID}, {n} sub-envs", f"{_per_call_ms(TRAIN_ENV_ID, n, TRAIN_CONFIG):.2f} ms"))
    raw, adapted = {}, {}
    for n in ADAPTER_SIZES:
        raw[n] = _native_steps_per_second(TRAIN_ENV_ID, n, config=TRAIN_CONFIG, autoreset="SameStep")
        adapted[n] = _native_steps_per_second(TRAIN_ENV_ID, n, config=TRAIN_CONFIG, adapter=True)
        rows.append((f"{TRAIN_ENV_ID} raw batched env (same-step autoreset), {n} sub-envs", f"{raw[n]:,.0f} steps/s"))
        rows.append((f"  {n} sub-envs through NativeVecEnv (ratio to raw; target >= 0.90)", f"{adapted[n]:,.0f} steps/s "
                     f"({adapted[n] / raw[n]:.2f})"))
    for n in PPO_SIZES:
        for label, kw in PPO_SETTINGS.items():
            ppo = _ppo_steps_per_second(n, **kw)
            rows.append((f"  plain SB3 PPO, {n} envs x {PPO_ROLLOUT // n} steps, {label} (ratio to raw; "
                         "target >= 0.40)", f"{ppo:,.0f} steps/s ({ppo / raw[n]:.2f})"))
    random_v1 = _native_steps_per_second(v1_id[TRAIN_ENV_ID], big, config=TRAIN_CONFIG, autoreset="SameStep")
    rows.append((f"{v1_id[TRAIN_ENV_ID]} raw batched env, {big} sub-envs", f"{random_v1:,.0f} steps/s"))
    rows.append((f"batched FovNavRandom-v1 / v0 at {big} (target >= 0.80)", f"{random_v1 / raw[big]:.2f}"))
    rows.append(("memory per native sub-env (allocations held, 16 -> 256)", f"{_native_kb_per_sub_env():.1f} KB"))
    return rows


BENCHES: dict[str, Callable[[], list[tuple[str, str]]]] = {
    "geometry": bench_geometry,
    "rna": bench_rna,
    "env": bench_env,
    "vector": bench_vector,
    "train": bench_train,                         # time to quality: fovgym/bench/train.py
}


def run(names: list[str]) -> None:
    """Run the benchmarks ``names`` (keys of :data:`BENCHES`) and print their results."""
    unknown = [name for name in names if name not in BENCHES]
    if unknown:
        raise ConfigError("bench", ", ".join(unknown), f"unknown benchmark; choose from {', '.join(BENCHES)}")
    for name in names:
        print(f"## {name}")
        for label, value in BENCHES[name]():
            print(f"{label:60s} {value}", flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m fovgym.bench")
    parser.add_argument("names", nargs="*", default=list(BENCHES), help=f"any of {', '.join(BENCHES)}")
    run(parser.parse_args(argv).names)


if __name__ == "__main__":
    main()
