"""Long runs: many random steps over many resets in one process, reporting throughput,
resident memory and open PyBullet clients (``scripts/long_run.py``; docs/reliability.md)."""

from __future__ import annotations

import sys
import time

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401  (registers the ids)
from fovgym.sim import connected_clients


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
