"""What the benchmarks measure with: wall-clock rates of envs (medians of repeats), memory,
and a quiet stdout for PyBullet's C banner. Rates are env steps per second of wall time."""

from __future__ import annotations

import contextlib
import os
import statistics
import sys
import time
from typing import Callable

import numpy as np

ENV_STEPS = 2000
"""Steps per timed repeat of the single-process env benchmarks."""
ENV_REPEATS = 5
"""Timed repeats; the median is reported."""
VEC_ENVS = 4
"""Envs in the SubprocVecEnv benchmark."""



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


def env_steps_per_second(make: Callable[[], object], steps: int = ENV_STEPS, repeats: int = ENV_REPEATS,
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


def make_fovnav(config: dict | None = None) -> object:
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    return gym.make("fovgym/FovNav-v0", scenario="paper_sim", config=config or {})


def make_fovnav_id(env_id: str) -> object:
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    return gym.make(env_id, scenario="paper_sim")


def native_steps_per_second(env_id: str, n_envs: int, steps: int = 200, repeats: int = 3,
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



@contextlib.contextmanager
def quiet_stdout():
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


class BenchmarkFailed(RuntimeError):
    """A benchmark that checks a bound found it broken; ``rows`` are what it measured."""

    def __init__(self, rows: list[tuple[str, str]], message: str) -> None:
        self.rows = rows
        super().__init__(message)
