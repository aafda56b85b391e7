"""A fresh random layout made ready, in two or more checkouts side by side:
python scripts/fresh_layout_versions.py CHECKOUT [CHECKOUT ...] [--family v0|v2] [--rounds R].

v0 (default): a fresh layout as the v0 env makes one, the exact region at the layout
resolution and the tracker's best-view field at 0.2 m, layouts 0-8 of pool seed 0 of each
checkout's default layout family (v0 since the first round). v2: a FovNavRandom-v2 layout as
a pool builds it (the region with the camera model, the detectability grid and the view
field), layouts 0-8 of pool seed 7001 (checkouts since v2). Each checkout runs in its own child process
(PYTHONPATH=CHECKOUT, an empty cache folder), the checkouts alternating for R rounds
(default 3); prints each checkout's median seconds per layout and its ratio to the first.
The first round's code is commit a27c4a8 (``git worktree add /tmp/a27 a27c4a8``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CHILD = r"""
import json, statistics, time
try:                                             # the package layout since the layer folders
    from fovgym.control.tracking import BestViewField
    from fovgym.geometry.rna import exact_rna
    from fovgym.layouts import LayoutConfig as Settings, layout_scenario, pool_layout
except ImportError:                              # the first round's flat modules
    from fovgym.tracking import BestViewField
    from fovgym.rna import exact_rna
    from fovgym.layouts import LayoutSettings as Settings, layout_scenario, pool_layout
settings = Settings()
exact_rna(layout_scenario(settings, pool_layout(settings, 99)), resolution=settings.resolution, use_cache=False)
times = []
for index in range(9):
    start = time.perf_counter()
    layout = layout_scenario(settings, pool_layout(settings, index))
    exact_rna(layout, resolution=settings.resolution, use_cache=False)
    BestViewField.compute(layout, 0.2)
    times.append(time.perf_counter() - start)
print(json.dumps(statistics.median(times)))
"""

CHILD_V2 = r"""
import json, statistics, time
from fovgym.envs.config import config_for
try:
    from fovgym.envs.layout_source import prepare_layout
except ImportError:                              # before it was public (69aec95 and older)
    from fovgym.envs.layout_source import _prepare_one
    def prepare_layout(config, index):
        return _prepare_one((config, index))
config = config_for("fovgym/FovNavRandom-v2", "random", {"layout": {"pool_size": 100, "pool_seed": 7001}})
prepare_layout(config, 99)
times = []
for index in range(9):
    start = time.perf_counter()
    prepare_layout(config, index)
    times.append(time.perf_counter() - start)
print(json.dumps(statistics.median(times)))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkouts", nargs="+", help="checkout folders (the first is the reference)")
    parser.add_argument("--family", choices=("v0", "v2"), default="v0")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    child = CHILD if args.family == "v0" else CHILD_V2
    times: dict[str, list[float]] = {c: [] for c in args.checkouts}
    for _ in range(args.rounds):
        for checkout in args.checkouts:
            with tempfile.TemporaryDirectory() as cache:
                env = {**os.environ, "PYTHONPATH": checkout, "FOVGYM_CACHE": cache, "FOVGYM_PROGRESS": "0"}
                out = subprocess.run([sys.executable, "-c", child], env=env, check=True, capture_output=True,
                                     text=True, cwd=cache)
                times[checkout].append(json.loads(out.stdout.splitlines()[-1]))
    first = statistics.median(times[args.checkouts[0]])
    for checkout, values in times.items():
        median = statistics.median(values)
        print(f"{checkout}: {median:.3f} s per fresh {args.family} layout (median of {args.rounds} rounds "
              f"x 9 layouts), {first / median:.2f}x the first")


if __name__ == "__main__":
    main()
