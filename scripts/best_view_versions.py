"""best_view now against an earlier commit's, side by side in one process:
python scripts/best_view_versions.py [COMMIT] [REPEATS].

COMMIT (default 69aec95, the last numpy solver, BEST_VIEW_VERSION 3) is read with ``git show``
into a module of its own; both solve the same 19,000 random centres of paper_sim (10 points,
as ``fovgym bench geometry``) in alternating repeats (default 5), and the answers are compared
centre by centre. Prints the medians, their ratio and the largest margin differences (px).
"""

from __future__ import annotations

import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fovgym.geometry.scenario import load_scenario
from fovgym.geometry.visibility import best_view

ROOT = Path(__file__).resolve().parents[1]


def load_best_view(commit: str):
    """best_view as committed in ``commit`` (fovgym/geometry/visibility.py)."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:fovgym/geometry/visibility.py"],
                            check=True, capture_output=True, text=True).stdout
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"visibility_{commit}.py"
        path.write_text(source)
        spec = importlib.util.spec_from_file_location(f"visibility_{commit}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    return module.best_view


def main() -> None:
    commit = sys.argv[1] if len(sys.argv) > 1 else "69aec95"
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    old_best_view = load_best_view(commit)
    sc = load_scenario("paper_sim")
    cam, points = sc.camera, sc.feature_points()
    rng = np.random.default_rng(0)
    m = 19_000
    centres = np.column_stack([rng.uniform(-1, 5, m), rng.uniform(-3, 5, m), np.full(m, cam.mount_height)])
    best_view(cam, points, centres[:2])
    old_best_view(cam, points, centres[:2])
    times = {"now": [], commit: []}
    for _ in range(repeats):
        for name, solve in (("now", best_view), (commit, old_best_view)):
            start = time.perf_counter()
            answer = solve(cam, points, centres)
            times[name].append(time.perf_counter() - start)
            if name == "now":
                new = answer
            else:
                old = answer
    now, before = statistics.median(times["now"]), statistics.median(times[commit])
    diff = new.margin - old.margin
    print(f"best_view, 10 points, {m} centres, median of {repeats} side by side")
    print(f"  {commit}: {m / before:,.0f} centres/s")
    print(f"  now: {m / now:,.0f} centres/s ({before / now:.2f}x)")
    print(f"  margin now - {commit}: min {diff.min():+.4f} px, max {diff.max():+.4f} px; "
          f"feasibility differs at {int(np.sum(new.feasible != old.feasible))} centres")


if __name__ == "__main__":
    main()
