"""Long run (issue 6): N env steps over many resets in one process, with flat memory and
no PyBullet client leak.

    python scripts/long_run.py                       # 1,000,000 steps on fovgym/FovNav-v0
    python scripts/long_run.py --steps 200000 --random 100000

Random actions (seeded), resets on termination or truncation. Prints, at the start, at
every ``--every`` steps and at the end: steps done, episodes, steps/s, the resident set
size (VmRSS of /proc/self/status) and the number of open PyBullet connections in this
process. Exits with status 1 when the RSS grew by more than ``--max-growth-mb`` between
the first checkpoint (after warm-up: caches, allocator pools) and the end, or when any
PyBullet connection is still open after the envs are closed.
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401  (registers the ids)
from fovgym.bench import rss_mb
from fovgym.sim import connected_clients


def run(env_id: str, steps: int, every: int, seed: int, config: dict) -> dict:
    """``steps`` random steps on ``env_id``; prints a line per checkpoint; returns the figures."""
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="steps on fovgym/FovNav-v0 (default 1,000,000)")
    parser.add_argument("--random", type=int, default=0, metavar="STEPS",
                        help="also this many steps on fovgym/FovNavRandom-v0 (default 0: skip)")
    parser.add_argument("--every", type=int, default=50_000, help="report every this many steps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-growth-mb", type=float, default=50.0,
                        help="fail when RSS grows more than this from the first checkpoint to the end")
    args = parser.parse_args(argv)
    runs = []
    if args.steps > 0:
        runs.append(run("fovgym/FovNav-v0", args.steps, args.every, args.seed, {}))
    if args.random > 0:
        runs.append(run("fovgym/FovNavRandom-v0", args.random, args.every, args.seed, {}))
    ok = True
    for r in runs:
        growth = r["rss_end_mb"] - r["rss_warm_mb"]
        leak = r["after_close"] != 0 or r["max_connections"] > 1
        print(f"{r['env_id']}: RSS start {r['rss_start_mb']:.1f} MB, after the first checkpoint "
              f"{r['rss_warm_mb']:.1f} MB, end {r['rss_end_mb']:.1f} MB (growth {growth:+.1f} MB); "
              f"at most {r['max_connections']} pybullet connection(s) open, {r['after_close']} after close"
              + ("  FAIL" if growth > args.max_growth_mb or leak else ""))
        ok = ok and growth <= args.max_growth_mb and not leak
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
