"""``fovgym bench geometry`` and ``fovgym bench rna``: the camera, the best view and the regions
(no env). Targets from the issues: best_view >= 50,000 centres/s for 10 points, <= 1 ms
for one centre and >= 450x the whole-circle brute-force search it is tested against
(fovgym.testing.brute_force); analytic_rna <= 5 ms; exact_rna at 5 cm on paper_sim <= 0.5 s
cold and a fresh random layout (region and tracker field) <= 0.3 s."""

from __future__ import annotations

import statistics
import time
from typing import TYPE_CHECKING

import numpy as np

from fovgym.core.timing import median_seconds
from fovgym.geometry.camera import margins, project
from fovgym.geometry.scenario import load_scenario
from fovgym.geometry.visibility import best_view

if TYPE_CHECKING:
    import argparse


def geometry_rows(args: "argparse.Namespace | None" = None, repeats: int = 5) -> list[tuple[str, str]]:
    """project + margins; best_view over 19,000 random centres (6 m x 8 m at 5 cm), side by
    side with the brute-force reference on 4 of them in each repeat, and for one centre at a
    time (targets: issue #12 >= 50,000 centres/s and <= 1 ms; issue #33 >= 450x the reference)."""
    from fovgym.testing.brute_force import brute_force_margin

    sc = load_scenario("paper_sim")
    points = sc.feature_points()                                  # 10 points
    cam = sc.camera
    centre = np.array([2.2, -1.8, cam.mount_height])
    t_project = median_seconds(lambda: margins(cam, project(cam, points, centre, 1.9, 0.2)), 2000)
    rng = np.random.default_rng(0)
    m = 19_000                                                    # 6 m x 8 m at 5 cm
    centres = np.column_stack([rng.uniform(-1, 5, m), rng.uniform(-3, 5, m), np.full(m, cam.mount_height)])
    best_view(cam, points, centres[:2])                           # warm (the compiled solve, the hull)
    per_centre, reference, ratios = [], [], []
    for rep in range(repeats):                                    # side by side, alternating
        start = time.perf_counter()
        best_view(cam, points, centres)
        per_centre.append((time.perf_counter() - start) / m)
        start = time.perf_counter()
        for c in centres[4 * rep:4 * rep + 4]:
            brute_force_margin(cam, points, c)
        reference.append((time.perf_counter() - start) / 4)
        ratios.append(reference[-1] / per_centre[-1])
    singles = iter(np.tile(centres[:200], (20, 1)))
    t_one = median_seconds(lambda: best_view(cam, points, next(singles)), 400)
    return [("project + margins, 10 points (median)", f"{t_project * 1e6:.1f} us"),
            (f"best_view, 10 points, {m} centres (median of {repeats})", f"{m * np.median(per_centre):.2f} s"),
            ("best_view throughput (target >= 50,000 centres/s)", f"{1 / np.median(per_centre):,.0f} centres/s"),
            (f"brute-force reference, whole circle (median of {repeats} x 4)",
             f"{1 / np.median(reference):,.1f} centres/s"),
            ("best_view / reference, side by side (median ratio; target >= 450x)", f"{np.median(ratios):,.0f}x"),
            ("best_view, one centre per call (median of 400; target <= 1 ms)", f"{t_one * 1e3:.2f} ms")]


def rna_rows(args: "argparse.Namespace | None" = None, repeats: int = 3) -> list[tuple[str, str]]:
    """analytic and exact regions of paper_sim; a fresh random layout made ready as the
    env makes it (exact region at the layout resolution and the tracker's best-view
    field), target issue #12: exact_rna cold <= 0.5 s, random layout <= 0.3 s."""
    from fovgym.control.tracking import BestViewField
    from fovgym.envs.head import RANDOM_FIELD_RESOLUTION
    from fovgym.geometry.rna import analytic_rna, exact_rna
    from fovgym.layouts import LayoutConfig, draw_layout, layout_scenario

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
    settings = LayoutConfig()
    rng = np.random.default_rng(12)
    layouts = 9

    def fresh_layout():
        layout = layout_scenario(settings, draw_layout(rng, settings))
        exact_rna(layout, resolution=settings.resolution, use_cache=False)
        BestViewField.compute(layout, RANDOM_FIELD_RESOLUTION)

    t_layout = median_seconds(fresh_layout, layouts)
    t_v2, pool_rate = fresh_v2_layouts()
    return [("analytic_rna paper_sim (median)", f"{t_analytic * 1e3:.2f} ms"),
            (f"exact_rna 5 cm cold (median of {repeats}; target <= 0.5 s)", f"{t_cold:.2f} s"),
            ("exact_rna from the on-disk cache (median)", f"{t_disk * 1e3:.2f} ms"),
            ("exact_rna from the in-process cache (median)", f"{t_memory * 1e6:.1f} us"),
            (f"fresh random layout: exact region + best-view field (median of {layouts}; "
             "target <= 0.3 s)", f"{t_layout:.2f} s"),
            (f"fresh v2 layout as a pool builds it (median of {V2_LAYOUTS})", f"{t_v2:.2f} s"),
            (f"v2 pool, {V2_POOL} layouts cold with 2 workers", f"{pool_rate:.2f} layouts/s"),
            ("  so a pool of 4,096 v2 layouts (extrapolated)", f"{4096 / pool_rate / 60:.1f} min")]


V2_LAYOUTS = 5
V2_POOL = 16


def fresh_v2_layouts() -> tuple[float, float]:
    """(median s per fresh FovNavRandom-v2 layout, v2 layouts/s of a cold pool build with 2
    worker processes): each layout as ``prepare_pool`` makes it (the region with the camera
    model, the detectability grid and the view field), into an empty cache folder."""
    import os
    import tempfile
    from unittest import mock

    from fovgym.envs.config import config_for
    from fovgym.envs.layout_source import prepare_layout, prepare_pool

    def config(seed: int, size: int):
        return config_for("fovgym/FovNavRandom-v2", "random", {"layout": {"pool_size": size, "pool_seed": seed}})

    # cold: an empty cache folder for this process and the pool's workers, which inherit it
    with tempfile.TemporaryDirectory() as folder, mock.patch.dict(os.environ, {"FOVGYM_CACHE": folder}):
        single = config(7001, V2_LAYOUTS)
        t_layout = statistics.median(median_seconds(lambda i=i: prepare_layout(single, i), 1)
                                     for i in range(V2_LAYOUTS))
        t_pool = median_seconds(lambda: prepare_pool(config(7002, V2_POOL), workers=2, progress=False), 1)
    return t_layout, V2_POOL / t_pool



