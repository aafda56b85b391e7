"""Benchmarks (``fovgym bench geometry|rna``): medians measured side by side in one run.

Run as ``fovgym bench geometry`` or ``python -m fovgym.bench geometry``. Targets from the
issues: best_view >= 10,000 centres/s for 10 points; analytic_rna <= 5 ms; exact_rna at
5 cm over 6 m x 8 m <= 2 s cold and <= 10 ms from the cache.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable

import numpy as np

from fovgym.camera import margins, project
from fovgym.scenario import load_scenario
from fovgym.visibility import best_view


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_geometry(repeats: int = 5) -> list[tuple[str, str]]:
    sc = load_scenario("paper_sim")
    points = sc.feature_points()                                  # 10 points
    cam = sc.camera
    centre = np.array([2.2, -1.8, cam.mount_height])
    t_project = median_seconds(lambda: margins(cam, project(cam, points, centre, 1.9, 0.2)), 2000)
    rng = np.random.default_rng(0)
    m = 19_000                                                    # 6 m x 8 m at 5 cm
    centres = np.column_stack([rng.uniform(-1, 5, m), rng.uniform(-3, 5, m), np.full(m, cam.mount_height)])
    t_best = median_seconds(lambda: best_view(cam, points, centres), repeats)
    return [("project + margins, 10 points (median)", f"{t_project * 1e6:.1f} us"),
            (f"best_view, 10 points, {m} centres (median of {repeats})", f"{t_best:.2f} s"),
            ("best_view throughput", f"{m / t_best:,.0f} centres/s")]


def bench_rna(repeats: int = 3) -> list[tuple[str, str]]:
    from fovgym.rna import analytic_rna, exact_rna

    sc = load_scenario("paper_sim")                               # 6 m x 8 m workspace
    t_analytic = median_seconds(lambda: analytic_rna(sc), 50)
    t_cold = median_seconds(lambda: exact_rna(sc, resolution=0.05, use_cache=False), repeats)
    exact_rna(sc, resolution=0.05)
    from fovgym.rna import exact as exact_module
    t_memory = median_seconds(lambda: exact_rna(sc, resolution=0.05), 50)

    def from_disk():
        exact_module._MEMORY.clear()
        exact_rna(sc, resolution=0.05)

    t_disk = median_seconds(from_disk, 20)
    return [("analytic_rna paper_sim (median)", f"{t_analytic * 1e3:.2f} ms"),
            (f"exact_rna 5 cm cold (median of {repeats})", f"{t_cold:.2f} s"),
            ("exact_rna from the on-disk cache (median)", f"{t_disk * 1e3:.2f} ms"),
            ("exact_rna from the in-process cache (median)", f"{t_memory * 1e6:.1f} us")]


BENCHES: dict[str, Callable[[], list[tuple[str, str]]]] = {
    "geometry": bench_geometry,
    "rna": bench_rna,
}


def run(names: list[str]) -> None:
    for name in names:
        if name not in BENCHES:
            raise SystemExit(f"unknown benchmark {name!r}; choose from {', '.join(BENCHES)}")
        print(f"## {name}")
        for label, value in BENCHES[name]():
            print(f"{label:55s} {value}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m fovgym.bench")
    parser.add_argument("names", nargs="*", default=list(BENCHES), help=f"any of {', '.join(BENCHES)}")
    run(parser.parse_args(argv).names)


if __name__ == "__main__":
    main()
