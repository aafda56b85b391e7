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

from fovgym.soak import run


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
