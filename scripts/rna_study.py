"""Fidelity study of the paper's analytic RNA and of the conservative region (issue 15).

For every layout: the exact RNA (best_view on a grid, cached on disk), the paper's
(Ma et al.) analytic RNA and the conservative one (fovgym.geometry.rna.conservative); in front of
the markers (fovgym.geometry.rna.fidelity): the exact area each misses, the area ratio, the
time per region; the analytic misses split by which construction step loses them:

* ``coupling``: outside the exact RNH and the exact RNV: each constraint alone can be
  met, both at once cannot (the paper's RNA = RNH u RNV leaves these out);
* ``one_box``: inside the exact RNH of a layout whose markers face different ways
  (normals more than 15 deg apart): the single box about the mean normal misses them;
* ``rnh_box``: inside the exact RNH otherwise (the box and prism of RNH, e.g. for an
  inclined marker);
* ``rnv_box``: inside the exact RNV but not the exact RNH (the RNV box).

Then the RNA planner is run with each region (env ``rna.method`` analytic / exact /
conservative) on a documented subset: the shipped scenarios and, per family, the
layouts where the analytic region misses most (start and goal drawn across the exact
region), a few seeds each. Outputs: docs/rna_study.json, docs/rna_study.md (tables) and
one figure per failure class, docs/rna_fail_<class>.png.

    python scripts/rna_study.py            # 220 layouts + shipped, planner subset, 1 worker
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
import shapely

from fovgym.core.atomic_files import write_json_atomic, write_text_atomic
from fovgym.figures.region_maps import save_figure
from fovgym.geometry.rna import analytic_rna, exact_rna
from fovgym.geometry.rna.conservative import conservative_rna
from fovgym.geometry.rna.fidelity import fidelity, front_of_markers
from fovgym.geometry.scenario import Scenario, load_scenario, shipped_scenarios
from fovgym.layouts import DEFAULT_CAMERA, Layout, LayoutConfig, layout_scenario, marker_normal, pool_layout

FAMILIES = ("random", "perpendicular", "obtuse", "narrow")
CLASSES = ("coupling", "one_box", "rnh_box", "rnv_box")
CLASS_TEXT = {
    "coupling": "both constraints together (outside exact RNH and RNV)",
    "one_box": "one box for markers facing different ways",
    "rnh_box": "RNH box / prism (inclined markers)",
    "rnv_box": "RNV box",
}
MISS_FLOOR = 0.005
"""m^2: a layout whose analytic region misses less than this counts as covered."""
SPREAD_DEG = 15.0


# ---------------------------------------------------------------------------- layouts
def _marker(rng: np.random.Generator, xy, inward, alpha: float, height: float) -> dict:
    size = float(rng.uniform(0.2, 0.5))
    return {"center": [float(xy[0]), float(xy[1]), float(height)],
            "normal": marker_normal(np.asarray(inward, float), float(rng.uniform(-0.2, 0.2)), alpha).tolist(),
            "size": size, "points": 5}


def family_layout(family: str, index: int) -> Scenario:
    """Layout ``index`` of a family (deterministic in (family, index))."""
    settings = LayoutConfig()
    if family == "random":
        return layout_scenario(settings, pool_layout(settings, index), f"random-{index}")
    rng = np.random.default_rng([15, FAMILIES.index(family), index])
    xmin, ymin, _, _ = settings.workspace
    if family == "perpendicular":
        # two markers on the walls x = xmin and y = ymin, near their shared corner
        a = _marker(rng, (xmin, ymin + rng.uniform(0.5, 1.6)), (1.0, 0.0),
                    math.radians(rng.uniform(75, 105)), rng.uniform(0.4, 1.4))
        b = _marker(rng, (xmin + rng.uniform(0.5, 1.6), ymin), (0.0, 1.0),
                    math.radians(rng.uniform(75, 105)), rng.uniform(0.4, 1.4))
        return layout_scenario(settings, Layout(markers=[a, b]), f"perpendicular-{index}")
    if family == "obtuse":
        # two markers on one wall leaning forward past vertical, one of them high
        y0 = rng.uniform(-1.5, 0.5)
        a = _marker(rng, (xmin, y0), (1.0, 0.0), math.radians(rng.uniform(100, 130)), rng.uniform(0.3, 0.8))
        b = _marker(rng, (xmin, y0 + rng.uniform(0.7, 1.5)), (1.0, 0.0), math.radians(rng.uniform(100, 130)),
                    rng.uniform(1.2, 1.6))
        return layout_scenario(settings, Layout(markers=[a, b]), f"obtuse-{index}")
    if family == "narrow":
        h_fov = float(rng.uniform(0.5, 0.85))
        v_fov = 2.0 * math.atan(math.tan(h_fov / 2) * DEFAULT_CAMERA.height / DEFAULT_CAMERA.width)
        narrow = replace(settings, camera=replace(DEFAULT_CAMERA, h_fov=h_fov, v_fov=v_fov))
        return layout_scenario(narrow, pool_layout(narrow, 1000 + index), f"narrow-{index}")
    raise ValueError(f"family: expected one of {FAMILIES}, got {family!r}")


def normal_spread_deg(sc: Scenario) -> float:
    """Largest angle between two markers' normals, degrees."""
    n = np.array([m.normal / np.linalg.norm(m.normal) for m in sc.markers])
    return float(np.degrees(np.arccos(np.clip(n @ n.T, -1, 1))).max())


# ---------------------------------------------------------------------------- regions
def miss_classes(sc: Scenario, exact, analytic, front) -> dict[str, float]:
    """Areas (m^2) of the exact RNA in front that the analytic region misses, by class."""
    missed = shapely.difference(shapely.intersection(exact.rna, front), analytic.rna)
    in_h = shapely.intersection(missed, exact.rnh)
    in_v = shapely.difference(shapely.intersection(missed, exact.rnv), exact.rnh)
    coupled = shapely.difference(missed, shapely.union(exact.rnh, exact.rnv))
    box = "one_box" if len(sc.markers) > 1 and normal_spread_deg(sc) > SPREAD_DEG else "rnh_box"
    out = {c: 0.0 for c in CLASSES}
    out.update({"coupling": coupled.area, box: in_h.area, "rnv_box": in_v.area})
    return {k: float(v) for k, v in out.items()}


def _best_time(fn, sc, repeats: int = 3) -> float:
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn(sc)
        best = min(best, time.perf_counter() - t)
    return best


COARSE_CELL = 0.05
"""m, the faster setting of conservative_rna reported beside the default (min_cell 0.025)."""


def _coarse(sc: Scenario, exact, front) -> dict:
    def build(s):
        return conservative_rna(s, min_cell=COARSE_CELL)
    f = fidelity(build(sc), exact, sc, front)
    return {"area": f.candidate, "missed": f.missed, "coverage": f.coverage, "ratio": f.ratio,
            "ms": 1e3 * _best_time(build, sc)}


def study_layout(job: tuple[str, str, int, float]) -> dict:
    """Region metrics of one layout (runs in a worker)."""
    family, name, index, resolution = job
    sc = load_scenario(name) if family == "shipped" else family_layout(family, index)
    exact = exact_rna(sc, resolution=resolution)
    analytic, cons = analytic_rna(sc), conservative_rna(sc)
    front = front_of_markers(sc)
    fa, fc = fidelity(analytic, exact, sc, front), fidelity(cons, exact, sc, front)
    classes = miss_classes(sc, exact, analytic, front)
    return {"family": family, "name": sc.name, "index": index, "resolution": resolution,
            "markers": len(sc.markers), "normal_spread_deg": normal_spread_deg(sc),
            "h_fov": sc.camera.for_planning().h_fov, "exact_area": fa.exact,
            "exact_whole": float(exact.rna.area),
            "analytic": {"area": fa.candidate, "missed": fa.missed, "coverage": fa.coverage, "ratio": fa.ratio,
                         "ms": 1e3 * _best_time(analytic_rna, sc)},
            "conservative": {"area": fc.candidate, "missed": fc.missed, "coverage": fc.coverage, "ratio": fc.ratio,
                             "whole_missed": float(shapely.difference(exact.rna, cons.rna).area),
                             "ms": 1e3 * _best_time(conservative_rna, sc)},
            "conservative_coarse": _coarse(sc, exact, front),
            "classes": classes,
            "class": max(classes, key=classes.get) if fa.missed >= MISS_FLOOR else "none"}


# ---------------------------------------------------------------------------- planner
def crossing_start_goal(sc: Scenario, exact, seed: int) -> tuple[np.ndarray, np.ndarray] | None:
    """A start and goal in front of the markers, 0.3 m clear of the exact RNA and of the
    workspace edges, >= 2.5 m apart, whose straight segment crosses the exact RNA."""
    rng = np.random.default_rng([15, seed])
    xmin, ymin, xmax, ymax = sc.workspace
    front = front_of_markers(sc)
    shapely.prepare(front)
    pts = np.column_stack([rng.uniform(xmin + 0.3, xmax - 0.3, 600), rng.uniform(ymin + 0.3, ymax - 0.3, 600)])
    pts = pts[shapely.contains_xy(front, pts[:, 0], pts[:, 1]) & (exact.signed_distance(pts) > 0.3)]
    for k in range(0, len(pts) - 1, 2):
        s, g = pts[k], pts[k + 1]
        if np.hypot(*(g - s)) >= 2.5 and shapely.intersects(shapely.LineString([s, g]), exact.rna):
            return s, g
    return None


def run_planner(job: tuple[str, str, int, float, str, int]) -> dict:
    """One episode of the RNA planner planning with region ``method``."""
    import gymnasium as gym

    import fovgym  # noqa: F401  (registers the envs)
    from fovgym.planners import NoPathError, RNAPlanner

    family, name, index, resolution, method, seed = job
    sc = load_scenario(name) if family == "shipped" else family_layout(family, index)
    data = sc.to_dict()
    if family != "shipped":
        pair = crossing_start_goal(sc, exact_rna(sc, resolution=resolution), seed)
        if pair is None:
            return {"family": family, "name": sc.name, "method": method, "seed": seed, "skipped": True}
        data["start"] = [float(pair[0][0]), float(pair[0][1]), float(math.atan2(*(pair[1] - pair[0])[::-1]))]
        data["goal"] = [float(v) for v in pair[1]]
    env = gym.make("fovgym/FovNav-v0", scenario=data,
                   config={"rna": {"method": method, "resolution": resolution}})
    try:
        planner = RNAPlanner(env.unwrapped)
        obs, info = env.reset(seed=seed)
        margins, costs, error = [], [], ""
        try:
            while True:
                obs, _, terminated, truncated, info = env.step(planner.act(obs))
                margins.append(float(np.min(info["margins"])))
                costs.append(float(info["cost"]))
                if terminated or truncated:
                    break
        except NoPathError as exc:
            error = str(exc)
        success = bool(info.get("is_success", False)) and not error
    finally:
        env.close()
    return {"family": family, "name": sc.name, "method": method, "seed": seed, "skipped": False,
            "success": success, "error": error, "steps": len(costs),
            "all_in_view": bool(costs) and max(costs) == 0.0 and not error,
            # the camera starts at the scenario's start view and slews to the best one on
            # the first step; later steps are where the path matters
            "in_view_after_first_step": bool(costs) and max(costs[1:], default=0.0) == 0.0 and not error,
            "steps_in_view": float(np.mean(np.array(costs) == 0.0)) if costs else float("nan"),
            "min_margin": min(margins) if margins else float("nan")}


# ---------------------------------------------------------------------------- tables
def _pct(x: float) -> str:
    return f"{100 * x:.1f}%"


def region_table(rows: list[dict]) -> str:
    lines = ["| family | layouts | analytic: covers (mean / min) | layouts missing > 0.005 m² | "
             "missed m² (mean / max) | conservative: covers (min) | area ratio (median / max) | "
             "ms (median / max) analytic, conservative | conservative with 5 cm cells: covers (min), "
             "ratio (median / max), ms (median / max) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for family in ("shipped", *FAMILIES, "all"):
        sel = [r for r in rows if family in ("all", r["family"])]
        if not sel:
            continue
        ca = np.array([r["analytic"]["coverage"] for r in sel])
        mi = np.array([r["analytic"]["missed"] for r in sel])
        cc = np.array([r["conservative"]["coverage"] for r in sel])
        ra = np.array([r["conservative"]["ratio"] for r in sel if r["exact_area"] > 0.01])
        ta = np.array([r["analytic"]["ms"] for r in sel])
        tc = np.array([r["conservative"]["ms"] for r in sel])
        k = [r["conservative_coarse"] for r in sel]
        kc = np.array([x["coverage"] for x in k])
        kr = np.array([x["ratio"] for x, r in zip(k, sel) if r["exact_area"] > 0.01])
        kt = np.array([x["ms"] for x in k])
        lines.append(f"| {family} | {len(sel)} | {_pct(ca.mean())} / {_pct(ca.min())} "
                     f"| {int((mi >= MISS_FLOOR).sum())} | "
                     f"{mi.mean():.3f} / {mi.max():.3f} | {100 * cc.min():.3f}% | "
                     f"{np.median(ra):.2f} / {ra.max():.2f} | {np.median(ta):.1f} / {ta.max():.1f}, "
                     f"{np.median(tc):.1f} / {tc.max():.1f} | {100 * kc.min():.3f}%, "
                     f"{np.median(kr):.2f} / {kr.max():.2f}, {np.median(kt):.1f} / {kt.max():.1f} |")
    return "\n".join(lines)


def shipped_table(rows: list[dict]) -> str:
    """The region table's conservative rows: the shipped scenarios."""
    lines = ["| scenario | RNA exact (in front) | analytic (in front) | conservative (in front) | "
             "exact covered in front: analytic / conservative | whole exact RNA covered by the conservative | "
             "area ratio conservative / exact (in front) | conservative ms |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["family"] != "shipped":
            continue
        a, c = r["analytic"], r["conservative"]
        whole = 1.0 - c["whole_missed"] / r["exact_whole"] if r["exact_whole"] > 0 else 1.0
        lines.append(f"| {r['name']} | {r['exact_area']:.2f} | {a['area']:.2f} | {c['area']:.2f} | "
                     f"{_pct(a['coverage'])} / {100 * c['coverage']:.2f}% | {100 * whole:.2f}% | "
                     f"{c['ratio']:.2f} | {c['ms']:.1f} |")
    return "\n".join(lines)


def class_table(rows: list[dict]) -> str:
    lines = ["| failure class | layouts (largest share) | missed m² (total) | worst layout |", "|---|---|---|---|"]
    for c in CLASSES:
        total = sum(r["classes"][c] for r in rows)
        worst = max(rows, key=lambda r: r["classes"][c])
        count = sum(r["class"] == c for r in rows)
        lines.append(f"| {CLASS_TEXT[c]} | {count} | {total:.2f} | {worst['name']} ({worst['classes'][c]:.3f} m²) |")
    return "\n".join(lines)


def planner_table(episodes: list[dict]) -> str:
    lines = ["| layouts | region planned around | episodes | success | all points in view every step | "
             "... every step after the first | steps in view | smallest margin (px) |",
             "|---|---|---|---|---|---|---|---|"]
    done = [e for e in episodes if not e["skipped"]]
    skipped = sorted({e["name"] for e in episodes if e["skipped"]})
    for group in ("shipped", *FAMILIES, "all layouts"):
        sel = [e for e in done if group in ("all layouts", e["family"])]
        for method in ("analytic", "exact", "conservative"):
            m = [e for e in sel if e["method"] == method]
            if not m:
                continue
            margins = [e["min_margin"] for e in m if math.isfinite(e["min_margin"])]
            lines.append(f"| {group} | {method} | {len(m)} | {sum(e['success'] for e in m)} | "
                         f"{sum(e['all_in_view'] for e in m)} | {sum(e['in_view_after_first_step'] for e in m)} | "
                         f"{_pct(float(np.nanmean([e['steps_in_view'] for e in m])))} | "
                         f"{min(margins):.1f} |")
    if skipped:
        lines.append(f"\nNo start and goal across the exact RNA (0.3 m clear of it, >= 2.5 m apart, in front of "
                     f"the markers) found for {len(skipped)} layouts, left out: {', '.join(skipped)}.")
    return "\n".join(lines)


# ---------------------------------------------------------------------------- figures
def _rings(geom):
    for poly in shapely.get_parts(geom):
        if poly.geom_type == "Polygon" and not poly.is_empty:
            yield np.asarray(poly.exterior.coords)
            for hole in poly.interiors:
                yield np.asarray(hole.coords)


def class_figure(row: dict, cls: str, path: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    sc = load_scenario(row["name"]) if row["family"] == "shipped" else family_layout(row["family"], row["index"])
    exact = exact_rna(sc, resolution=row["resolution"])
    analytic, cons = analytic_rna(sc), conservative_rna(sc)
    front = front_of_markers(sc)
    missed = shapely.difference(shapely.intersection(exact.rna, front), analytic.rna)
    part = {"coupling": shapely.difference(missed, shapely.union(exact.rnh, exact.rnv)),
            "rnv_box": shapely.difference(shapely.intersection(missed, exact.rnv), exact.rnh)}.get(
        cls, shapely.intersection(missed, exact.rnh))
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=110)
    for poly in shapely.get_parts(exact.rna):
        if poly.geom_type == "Polygon":
            ax.fill(*poly.exterior.xy, color="#f4b6b6", lw=0)
    for poly in shapely.get_parts(part):
        if poly.geom_type == "Polygon" and poly.area > 1e-6:
            ax.fill(*poly.exterior.xy, color="#b30000", lw=0)
    for geom, colour, ls, lw in ((exact.rnh, "#1f77b4", ":", 1.2), (exact.rnv, "#9467bd", ":", 1.2),
                                 (analytic.rna, "black", "--", 1.5), (cons.rna, "#2ca02c", "-", 1.5)):
        for ring in _rings(geom):
            ax.plot(ring[:, 0], ring[:, 1], color=colour, ls=ls, lw=lw)
    for marker in sc.markers:                 # the plates seen from above (often just outside the workspace)
        corners = marker.corners()[:, :2]
        rel = corners - corners.mean(axis=0)
        corners = corners[np.argsort(np.arctan2(rel[:, 1], rel[:, 0]))]
        ax.fill(corners[:, 0], corners[:, 1], color="#1f3b99", alpha=0.8, lw=1.5, ec="#1f3b99")
    xmin, ymin, xmax, ymax = sc.workspace
    ax.set_xlim(xmin - 0.4, xmax + 0.4)
    ax.set_ylim(ymin - 0.4, ymax + 0.4)
    ax.plot([xmin, xmax, xmax, xmin, xmin], [ymin, ymin, ymax, ymax, ymin], color="0.5", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{CLASS_TEXT[cls]}\n{sc.name}: analytic misses {row['classes'][cls]:.2f} m² of this class, "
                 f"covers {_pct(row['analytic']['coverage'])}", fontsize=9)
    handles = [Patch(color="#f4b6b6", label="exact RNA"), Patch(color="#b30000", label="missed: this class"),
               plt.Line2D([], [], color="#1f77b4", ls=":", label="exact RNH"),
               plt.Line2D([], [], color="#9467bd", ls=":", label="exact RNV"),
               plt.Line2D([], [], color="black", ls="--", label="analytic RNA (paper)"),
               plt.Line2D([], [], color="#2ca02c", label="conservative RNA"),
               Patch(color="#1f3b99", label="markers (top view)"), plt.Line2D([], [], color="0.5", label="workspace")]
    ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.9)
    fig.tight_layout()
    return save_figure(fig, path)


# ---------------------------------------------------------------------------- main
def _map(fn, jobs: list, workers: int) -> list:
    """fn over jobs in this process (1 worker) or a pool of 2."""
    if workers <= 1:
        return [fn(job) for job in jobs]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(fn, jobs, chunksize=2))


STUDY_INTRO = ("Written by `python scripts/rna_study.py` (this page is its output, with `docs/rna_study.json` and "
               "the `docs/rna_fail_*.png` figures; the same command, settings in the JSON's `settings`). What the "
               "columns mean and what the tables say: [Geometry](geometry.md#the-fidelity-study).")
"""The paragraph under the title of docs/rna_study.md (a page of the docs site)."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=120, help="layouts of the default generator")
    parser.add_argument("--perpendicular", type=int, default=40, help="two markers on perpendicular walls")
    parser.add_argument("--obtuse", type=int, default=30, help="two forward-leaning markers, one high")
    parser.add_argument("--narrow", type=int, default=30, help="generator layouts with apertures 0.5-0.85 rad")
    parser.add_argument("--resolution", type=float, default=0.1, help="m, exact grid of the random layouts")
    parser.add_argument("--planner-layouts", type=int, default=10,
                        help="per family, the layouts where the analytic region misses most")
    parser.add_argument("--seeds", type=int, default=3, help="planner episodes per layout and region")
    parser.add_argument("--workers", type=int, default=1, choices=(1, 2))
    parser.add_argument("--out", type=Path, default=Path("docs"))
    args = parser.parse_args(argv)
    for name in ("random", "perpendicular", "obtuse", "narrow", "planner_layouts", "seeds"):
        if getattr(args, name) < 0:
            parser.error(f"--{name.replace('_', '-')}: expected a count >= 0, got {getattr(args, name)}")
    if not (math.isfinite(args.resolution) and args.resolution > 0):
        parser.error(f"--resolution: expected a positive number of metres, got {args.resolution}")

    jobs = [("shipped", n, 0, 0.05) for n in shipped_scenarios()]
    for family in FAMILIES:
        jobs += [(family, "", i, args.resolution) for i in range(getattr(args, family))]
    start = time.perf_counter()
    rows = _map(study_layout, jobs, args.workers)
    print(f"regions: {len(rows)} layouts in {time.perf_counter() - start:.0f} s", flush=True)

    chosen = [r for r in rows if r["family"] == "shipped"]
    for family in FAMILIES:
        worst = sorted((r for r in rows if r["family"] == family and r["analytic"]["missed"] >= MISS_FLOOR),
                       key=lambda r: -r["analytic"]["missed"])
        chosen += worst[:args.planner_layouts]
    pjobs = [(r["family"], r["name"] if r["family"] == "shipped" else "", r["index"], r["resolution"], m, s)
             for r in chosen for m in ("analytic", "exact", "conservative") for s in range(args.seeds)]
    start = time.perf_counter()
    episodes = _map(run_planner, pjobs, args.workers)
    print(f"planner: {len(episodes)} episodes in {time.perf_counter() - start:.0f} s", flush=True)

    figures = {}
    for c in CLASSES:
        worst = max(rows, key=lambda r: r["classes"][c])
        if worst["classes"][c] >= MISS_FLOOR:
            figures[c] = str(class_figure(worst, c, args.out / f"rna_fail_{c}.png"))
    # the planner's verdict per layout: does the conservative plan keep everything in view
    # wherever the exact plan does?
    by_key = {(e["name"], e["method"], e["seed"]): e for e in episodes if not e["skipped"]}
    regressions = [k for k in by_key if k[1] == "exact" and by_key[k]["all_in_view"]
                   and not by_key.get((k[0], "conservative", k[2]), {}).get("all_in_view", False)]
    regressions_after_first = [k for k in by_key if k[1] == "exact" and by_key[k]["in_view_after_first_step"]
                               and not by_key.get((k[0], "conservative", k[2]), {}).get("in_view_after_first_step",
                                                                                        False)]
    tables = {"regions": region_table(rows), "shipped": shipped_table(rows), "classes": class_table(rows),
              "planner": planner_table(episodes)}
    write_json_atomic(args.out / "rna_study.json", {
        "command": "python scripts/rna_study.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "settings": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
        "layouts": rows, "episodes": episodes, "figures": figures, "tables": tables,
        "conservative_not_in_view_where_exact_is": [list(k) for k in regressions],
        "conservative_not_in_view_after_first_step_where_exact_is": [list(k) for k in regressions_after_first]})
    text = "\n\n".join([
        "# The fidelity study: tables", STUDY_INTRO,
        "## The regions by layout family", tables["regions"],
        "## The shipped scenarios, in front of the markers", tables["shipped"],
        "## Failure classes", tables["classes"],
        "## The RNA planner with each region", tables["planner"]]) + "\n"
    write_text_atomic(args.out / "rna_study.md", text)
    print(text)
    print("conservative plans losing a point where the exact plan does not:", regressions or "none")
    print("... after the first step:", regressions_after_first or "none")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
