"""The geometry verbs: ``fovgym demo`` (the main job: a scenario's geometry, regions, then the
planners and the shipped policies on the same seeds) and ``fovgym rna`` (the paper's region
against the exact one)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fovgym.cli.parsing import Command

DEFAULT_SCENARIO = "paper_sim"


def cmd_demo(args: argparse.Namespace, prog: str = "fovgym") -> None:
    """Default scenario: feature points, the best view from the start, both regions, then the
    straight line, the RNA planner and the shipped PPO policy on the same seeds (table and
    figures in ``--out``)."""
    from fovgym.geometry.camera import margins, project
    from fovgym.geometry.scenario import load_scenario
    from fovgym.geometry.visibility import best_view

    sc = load_scenario(args.scenario)
    cam = sc.camera
    points = sc.feature_points()
    print(f"scenario {sc.name}: {sc.description}")
    print(f"camera: theta {cam.h_fov} rad, phi {cam.v_fov} rad, {cam.width}x{cam.height} px, "
          f"h_c {cam.mount_height} m, tilt limits {cam.tilt_limits}")
    print(f"{len(points)} feature points (world, m):")
    for p in points:
        print(f"  ({p[0]: .3f}, {p[1]: .3f}, {p[2]: .3f})")
    centre = np.array([sc.start[0], sc.start[1], cam.mount_height])
    bv = best_view(cam, points, centre)
    m = margins(cam, project(cam, points, centre, bv.pan[0], bv.tilt[0]))
    print(f"best view from the start {sc.start[:2]}: pan {bv.pan[0]:.4f} rad, tilt {bv.tilt[0]:.4f} rad, "
          f"margins left {m.left:.1f} right {m.right:.1f} top {m.top:.1f} bottom {m.bottom:.1f} px")
    _region_outputs(sc, Path(args.out), args.resolution)
    if args.seeds:
        _demo_policies(args)


def _demo_policies(args: argparse.Namespace) -> None:
    from fovgym.envs import DEFAULT_ENV_ID
    from fovgym.rl.evaluate import evaluate
    from fovgym.rl.policy_specs import default_policies
    from fovgym.rl.seeds import parse_seeds
    from fovgym.rl.summary import markdown_table

    policies = default_policies(DEFAULT_ENV_ID)
    if len(policies) == 2:
        print(f"no shipped {DEFAULT_ENV_ID} policy in fovgym/policies/: comparing the planners only")
    print(f"\npolicies on {args.scenario} in {DEFAULT_ENV_ID}, seeds {args.seeds} (env rna.resolution "
          f"{args.resolution} m):", flush=True)
    result = evaluate(policies, scenarios=[args.scenario], seeds=parse_seeds(args.seeds), out=args.out,
                      env_id=DEFAULT_ENV_ID, env_config={"rna": {"resolution": args.resolution}},
                      resolution=args.resolution)
    print(markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")


def _region_outputs(sc, out: Path, resolution: float) -> None:
    from fovgym.control.paths import NoPathError
    from fovgym.core.atomic_files import write_json_atomic
    from fovgym.figures.region_maps import camera_model_map, rna_map
    from fovgym.geometry.rna.accuracy import RegionReport, compare_regions, report_dict
    from fovgym.planners import RNAPlanner

    report, exact, analytic, camera = compare_regions(sc, resolution)
    print()
    print(RegionReport.ROW_HEADER)
    print(report.row())
    print(f"straight start-goal line inside the exact RNA: {report.straight_in_exact_rna_m:.2f} m "
          f"(FOV-only model, v0 ids), {report.straight_in_camera_rna_m:.2f} m (camera model, v1 ids)")
    print(f"RNA area: {report.exact_rna:.2f} m² FOV-only (the paper's model), {report.camera_rna:.2f} m² under the "
          f"camera model (+{report.camera_rna - report.exact_rna:.2f} m² where some point is undetectable)")
    line = np.array([sc.start[:2], sc.goal])
    figure = rna_map(sc, exact, analytic, out / f"rna_{sc.name}.png", paths={"straight line": [line]})
    paths = {"straight line": [line]}
    try:
        paths["rna_planner"] = [RNAPlanner.plan_for(sc, camera).points]
    except NoPathError as err:
        print(f"no RNA-planner path under the camera model: {err}")
    camera_figure = camera_model_map(sc, exact, camera, out / f"rna_camera_{sc.name}.png", paths=paths,
                                     names={"rna_planner": "RNA planner (camera-model region)"})
    write_json_atomic(out / f"rna_{sc.name}.json", report_dict(report))
    print(f"wrote {figure}, {camera_figure} and {out / f'rna_{sc.name}.json'}")


def cmd_rna(args: argparse.Namespace, prog: str = "fovgym") -> None:
    """Accuracy report: analytic against exact RNA, with the Fig. 8(a)-like map."""
    from fovgym.geometry.scenario import load_scenario, shipped_scenarios

    names = shipped_scenarios() if args.scenario == "all" else [args.scenario]
    for name in names:
        _region_outputs(load_scenario(name), Path(args.out), args.resolution)


def _region_arguments(name: str):
    def add(p: argparse.ArgumentParser) -> None:
        every = ", or 'all' (every shipped scenario)" if name == "rna" else ""
        p.add_argument("--scenario", default=DEFAULT_SCENARIO, help="shipped name or YAML path" + every)
        p.add_argument("--out", default=f"runs/{name}", help="output folder")
        p.add_argument("--resolution", type=float, default=0.05, help="exact-region grid step, m")
        if name == "demo":
            p.add_argument("--seeds", default="10000-10004",
                           help="episode seeds of the policy comparison, 5 of the held-out evaluation seeds; "
                                "'' skips the comparison")
    return add




COMMANDS: dict[str, Command] = {
    "demo": Command("paper_sim: regions, then straight line vs RNA planner vs shipped PPO", _region_arguments("demo"),
                    cmd_demo,
                    "Run fovgym on one scenario: print its feature points and the best pan/tilt and pixel margins "
                    "from the start, compute the analytic and the exact RNA, run the straight line, the RNA "
                    "planner and the shipped PPO policies on --seeds, print their table and write the region map, "
                    "the trajectories and the margins over time into --out."),
    "rna": Command("analytic vs exact RNA report and figure", _region_arguments("rna"), cmd_rna,
                   "Compare the paper's analytic RNA with the exact one: areas, IoU, the straight line's length "
                   "inside RNA and timings, printed and written with the region map (rna_<scenario>.json and "
                   ".png) into --out."),
}
