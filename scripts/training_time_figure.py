"""Validation success and steps in view against wall-clock time, one line per training run:

    python scripts/training_time_figure.py "native (32 envs)=runs/ppo/nat32" \
        "PyBullet (4 envs, dummy)=runs/ppo/old_dummy4" --out docs/training_time.png

Each run needs ``fovgym pick RUN_DIR ...`` first (every checkpoint on the same validation
seeds); the x axis is the time each checkpoint was written since the run started.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fovgym.rl.result_figures import training_time_figure


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    parser.add_argument("--out", type=Path, default=Path("docs/training_time.png"))
    parser.add_argument("--title", default="")
    args = parser.parse_args(argv)
    runs = {}
    for item in args.runs:
        label, sep, run = item.partition("=")
        if not sep:
            parser.error(f"expected LABEL=RUN_DIR, got {item!r}")
        if not (Path(run) / "pick" / "pick.json").is_file():
            parser.error(f"{run}: no pick/pick.json; run fovgym pick {run} first")
        runs[label] = Path(run)
    print(training_time_figure(runs, args.out, args.title))
    return 0


if __name__ == "__main__":
    sys.exit(main())
