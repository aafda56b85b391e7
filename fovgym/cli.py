"""The ``fovgym`` command: demo, rna, bench, train, eval."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from types import ModuleType
from typing import Callable

import numpy as np

from fovgym.errors import ScenarioError

DEFAULT_SCENARIO = "paper_sim"
REPO = Path(__file__).resolve().parent.parent
"""The source checkout holding ``agents/`` (train_ppo, evaluate) next to the package."""


def agents_module(name: str) -> ModuleType:
    """``agents.<name>`` from the source checkout (the agents live outside the package).

    Raises:
        ScenarioError: when this fovgym does not sit in a checkout with ``agents/<name>.py``
            (install it with ``pip install -e .`` from the repository).
    """
    if not (REPO / "agents" / f"{name}.py").is_file():
        raise ScenarioError("fovgym", name, f"needs the repository's agents/{name}.py next to the package "
                            f"(looked in {REPO / 'agents'}); run from a source checkout installed with "
                            "pip install -e .")
    if str(REPO) not in sys.path:
        sys.path.insert(0, str(REPO))
    return importlib.import_module(f"agents.{name}")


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
    evaluate = agents_module("evaluate")
    policies = ["straight", "rna_planner"] + [f"shipped:{n}" for n in evaluate.shipped_policies()]
    if len(policies) == 2:
        print("no shipped PPO policy in fovgym/policies/: comparing the planners only")
    seeds = evaluate.parse_seeds(args.seeds)
    print(f"\npolicies on {args.scenario}, seeds {args.seeds} (env rna.resolution {args.resolution} m):")
    result = evaluate.evaluate(policies, scenarios=[args.scenario], seeds=seeds, out=args.out,
                               env_config={"rna": {"resolution": args.resolution}}, resolution=args.resolution)
    print(evaluate.markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")


def _region_outputs(sc, out: Path, resolution: float) -> None:
    from fovgym.plots import rna_map
    from fovgym.report import RegionReport, compare_regions, report_dict, write_json_atomic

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


def cmd_train(args: argparse.Namespace) -> None:
    """PPO training (agents/train_ppo.py)."""
    agents_module("train_ppo").run_from_args(args)


def cmd_eval(args: argparse.Namespace) -> None:
    """Policy evaluation (agents/evaluate.py)."""
    agents_module("evaluate").run_from_args(args)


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
    p.add_argument("names", nargs="*", default=["geometry", "rna", "env"])


def _agents_arguments(module: str) -> Callable[[argparse.ArgumentParser, str], None]:
    def add(p: argparse.ArgumentParser, name: str) -> None:
        try:
            agents_module(module).add_arguments(p)
        except ScenarioError:
            pass                                  # reported when the command runs
    return add


COMMANDS: dict[str, tuple[Callable[[argparse.Namespace], None], str,
                          Callable[[argparse.ArgumentParser, str], None]]] = {
    "demo": (cmd_demo, "paper_sim: regions, then straight line vs RNA planner vs shipped PPO", _region_arguments),
    "rna": (cmd_rna, "analytic vs exact RNA report and figure", _region_arguments),
    "bench": (cmd_bench, "benchmarks: geometry, rna, env", _bench_arguments),
    "train": (cmd_train, "train PPO (agents/train_ppo.py --config configs/ppo.yaml)", _agents_arguments("train_ppo")),
    "eval": (cmd_eval, "evaluate policies on the same seeds (agents/evaluate.py)", _agents_arguments("evaluate")),
}
"""Sub-commands: (handler, help, adds the sub-command's arguments)."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fovgym", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (_, help_text, add_arguments) in COMMANDS.items():
        add_arguments(sub.add_parser(name, help=help_text), name)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        COMMANDS[args.command][0](args)
    except (ScenarioError, FileNotFoundError, FileExistsError) as exc:
        print(f"fovgym: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
