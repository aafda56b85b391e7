"""``fovgym bench long-run``: N env steps over many resets in one process, with flat memory and
no PyBullet client leak.

Random actions (seeded), resets on termination or truncation. Prints, at the start, at every
``--every`` steps and at the end: steps done, episodes, steps/s, the resident set size (VmRSS
of /proc/self/status) and the number of open PyBullet connections in this process. Fails
(exit status 1) when the RSS grew by more than ``--max-growth-mb`` between the first
checkpoint (after warm-up: caches, allocator pools) and the end, or when any PyBullet
connection is still open after the envs are closed.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from fovgym.bench.measure import BenchmarkFailed, rss_mb

FIXED_ID = "fovgym/FovNav-v0"
RANDOM_ID = "fovgym/FovNavRandom-v0"


def add_arguments(group: "argparse._ArgumentGroup") -> None:
    group.add_argument("--steps", type=int, default=1_000_000, help=f"long-run: steps on {FIXED_ID}")
    group.add_argument("--random", type=int, default=0, metavar="STEPS",
                       help=f"long-run: also this many steps on {RANDOM_ID} (0: skip)")
    group.add_argument("--every", type=int, default=50_000, help="long-run: report every this many steps")
    group.add_argument("--seed", type=int, default=0, help="long-run: seed of the actions and the first reset")
    group.add_argument("--max-growth-mb", type=float, default=50.0,
                       help="long-run: fail when RSS grows more than this from the first checkpoint to the end")


def drive(env_id: str, steps: int, every: int, seed: int, config: dict) -> dict[str, Any]:
    """``steps`` random steps on ``env_id``; prints a line per checkpoint; returns the figures."""
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the ids)
    from fovgym.sim import connected_clients

    env = gym.make(env_id, config=config)
    rng = np.random.default_rng(seed)
    lines: list[dict] = []

    def report(tag: str, done: int, episodes: int, t0: float) -> None:
        elapsed = time.perf_counter() - t0
        rec = {"tag": tag, "steps": done, "episodes": episodes, "elapsed_s": elapsed,
               "steps_per_s": done / elapsed if elapsed > 0 else float("nan"),
               "rss_mb": rss_mb(), "connections": connected_clients()}
        lines.append(rec)
        print(f"{env_id} {tag:>5}: {done:>9,} steps {episodes:>6,} episodes {elapsed:8.1f} s "
              f"{rec['steps_per_s']:7.0f} steps/s  RSS {rec['rss_mb']:7.1f} MB  "
              f"pybullet connections {rec['connections']}", flush=True)

    t0 = time.perf_counter()
    env.reset(seed=seed)
    report("start", 0, 0, t0)
    episodes, done = 0, 0
    n = env.action_space.shape[0]
    try:
        while done < steps:
            chunk = min(every - done % every, steps - done)
            actions = rng.uniform(-1.0, 1.0, size=(chunk, n)).astype(np.float32)
            for a in actions:
                obs, reward, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    episodes += 1
                    env.reset()
            done += chunk
            if not np.isfinite(reward) or not np.all(np.isfinite(obs["state"])):
                raise RuntimeError(f"non-finite reward/observation at step {done}")
            report("ckpt" if done < steps else "end", done, episodes, t0)
    finally:
        env.close()
    after_close = connected_clients()
    print(f"{env_id} after close: pybullet connections {after_close}", flush=True)
    first = lines[1] if len(lines) > 2 else lines[0]
    return {"env_id": env_id, "lines": lines, "after_close": after_close,
            "rss_start_mb": lines[0]["rss_mb"], "rss_warm_mb": first["rss_mb"], "rss_end_mb": lines[-1]["rss_mb"],
            "max_connections": max(r["connections"] for r in lines)}


def verdict(result: dict[str, Any], max_growth_mb: float) -> tuple[str, bool]:
    """(the summary line of one drive, whether it passed)."""
    growth = result["rss_end_mb"] - result["rss_warm_mb"]
    leak = result["after_close"] != 0 or result["max_connections"] > 1
    ok = growth <= max_growth_mb and not leak
    return (f"RSS start {result['rss_start_mb']:.1f} MB, after the first checkpoint {result['rss_warm_mb']:.1f} MB, "
            f"end {result['rss_end_mb']:.1f} MB (growth {growth:+.1f} MB); at most {result['max_connections']} "
            f"pybullet connection(s) open, {result['after_close']} after close" + ("" if ok else "  FAIL"), ok)


def run(args: argparse.Namespace) -> list[tuple[str, str]]:
    """The long run as the command line says; a failed verdict raises
    :class:`fovgym.bench.measure.BenchmarkFailed` carrying the rows."""
    drives = [(FIXED_ID, args.steps), (RANDOM_ID, args.random)]
    rows, failed = [], []
    for env_id, steps in drives:
        if steps > 0:
            line, ok = verdict(drive(env_id, steps, args.every, args.seed, {}), args.max_growth_mb)
            rows.append((f"{env_id}, {steps:,} steps", line))
            if not ok:
                failed.append(env_id)
    if failed:
        raise BenchmarkFailed(rows, f"long run failed on {', '.join(failed)}: memory grew or a PyBullet "
                                    "client leaked")
    return rows
