"""The ``fovgym`` command: demo, rna, bench, train, eval, pick, ship, study, report.

Heavy modules (PyBullet, torch, SB3) are imported by the commands that use them, so
``fovgym --help`` starts fast and prints nothing but the help.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

import numpy as np

from fovgym.rl import commands as rl_commands

DEFAULT_SCENARIO = "paper_sim"


def cmd_demo(args: argparse.Namespace) -> None:
    """Default scenario: feature points, the best view from the start, both regions, then the
    straight line, the RNA planner and the shipped PPO policy on the same seeds (table and
    figures in ``--out``)."""
    from fovgym.camera import margins, project
    from fovgym.scenario import load_scenario
    from fovgym.visibility import best_view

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
    from fovgym.rl.evaluate import evaluate
    from fovgym.rl.policy import shipped_policies
    from fovgym.rl.seeds import parse_seeds
    from fovgym.rl.summary import markdown_table

    policies = ["straight", "rna_planner"] + [f"shipped:{n}" for n in shipped_policies()]
    if len(policies) == 2:
        print("no shipped PPO policy in fovgym/policies/: comparing the planners only")
    print(f"\npolicies on {args.scenario}, seeds {args.seeds} (env rna.resolution {args.resolution} m):")
    result = evaluate(policies, scenarios=[args.scenario], seeds=parse_seeds(args.seeds), out=args.out,
                      env_config={"rna": {"resolution": args.resolution}}, resolution=args.resolution)
    print(markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")


def _region_outputs(sc, out: Path, resolution: float) -> None:
    from fovgym.region_maps import rna_map
    from fovgym.atomic_files import write_json_atomic
    from fovgym.rna.accuracy import RegionReport, compare_regions, report_dict

    report, exact, analytic = compare_regions(sc, resolution)
    print()
    print(RegionReport.ROW_HEADER)
    print(report.row())
    print(f"straight start-goal line inside the exact RNA: {report.straight_in_exact_rna_m:.2f} m")
    line = np.array([sc.start[:2], sc.goal])
    figure = rna_map(sc, exact, analytic, out / f"rna_{sc.name}.png", paths={"straight line": line})
    write_json_atomic(out / f"rna_{sc.name}.json", report_dict(report))
    print(f"wrote {figure} and {out / f'rna_{sc.name}.json'}")


def cmd_rna(args: argparse.Namespace) -> None:
    """Accuracy report: analytic against exact RNA, with the Fig. 8(a)-like map."""
    from fovgym.scenario import load_scenario, shipped_scenarios

    names = shipped_scenarios() if args.scenario == "all" else [args.scenario]
    for name in names:
        _region_outputs(load_scenario(name), Path(args.out), args.resolution)


def cmd_bench(args: argparse.Namespace) -> None:
    from fovgym.bench import run

    run(args.names)


def _region_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--scenario", default=DEFAULT_SCENARIO,
                   help="shipped name, YAML path" + (", or 'all'" if name == "rna" else ""))
    p.add_argument("--out", default=f"runs/{name}", help="output folder")
    p.add_argument("--resolution", type=float, default=0.05, help="exact-region grid, m")
    if name == "demo":
        p.add_argument("--seeds", default="10000-10004",
                       help="episode seeds of the policy comparison (default: 5 of the held-out evaluation "
                            "seeds; '' skips the comparison)")


def _bench_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("names", nargs="*", default=["geometry", "rna", "env", "vector"],
                   help="any of geometry, rna, env, vector (default: all)")


def _rl_command(name: str) -> tuple[Callable[[argparse.Namespace], None], str,
                                      Callable[[argparse.ArgumentParser, str], None]]:
    command = rl_commands.COMMANDS[name]
    return (lambda args: command.run(args, "fovgym"), command.help,
            lambda parser, _: command.add_arguments(parser))


COMMANDS: dict[str, tuple[Callable[[argparse.Namespace], None], str,
                          Callable[[argparse.ArgumentParser, str], None]]] = {
    "demo": (cmd_demo, "paper_sim: regions, then straight line vs RNA planner vs shipped PPO", _region_arguments),
    "rna": (cmd_rna, "analytic vs exact RNA report and figure", _region_arguments),
    "bench": (cmd_bench, "benchmarks: geometry, rna, env, vector", _bench_arguments),
    **{name: _rl_command(name) for name in rl_commands.COMMANDS},
}
"""Sub-commands: (handler, help, adds the sub-command's arguments)."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fovgym", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (_, help_text, add_arguments) in COMMANDS.items():
        add_arguments(sub.add_parser(name, help=help_text), name)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        COMMANDS[args.command][0](args)
    except rl_commands.EXPECTED_ERRORS as exc:
        print(f"fovgym: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
