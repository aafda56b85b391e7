"""Command lines of the RL library: ``fovgym train|eval|pick|ship|study|report`` and the scripts in ``agents/``
(train_ppo, evaluate, pick_checkpoint, ship_policy) share these parsers and runners.

Each command is a :class:`Command`: its help, how it adds its arguments and how it runs
parsed arguments. :func:`script_main` runs one as a script: exit status 0, or 2 with a
one-line ``prog: message`` on stderr for bad input (:class:`fovgym.errors.ConfigError`,
missing or existing files, bad values).

The modules behind a command are imported when it runs (recipes and studies bring shapely
and scipy, training and evaluation PyBullet, torch, SB3 and Ray), so ``fovgym --help``
starts fast and ``fovgym report`` loads neither PyBullet nor torch nor Ray.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import yaml

from fovgym.errors import ConfigError
from fovgym.rl.policy import SHIPPED
from fovgym.rl.runs import CONFIG_FILE
from fovgym.rl.seeds import parse_seeds
from fovgym.rl.summary import markdown_table
from fovgym.rl.validation import VALIDATION_SEEDS

EXPECTED_ERRORS = (ConfigError, FileNotFoundError, FileExistsError, ValueError)
"""Errors reported as one line (exit status 2) instead of a traceback."""


@dataclass(frozen=True)
class Command:
    """One command: help text, argument adder and runner of the parsed arguments (which
    also gets the program name the command was started as, for provenance)."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace, str], Any]


def _env_config(text: str | None, flag: str = "--env-config") -> dict | None:
    if not text:
        return None
    value = yaml.safe_load(text)
    if not isinstance(value, dict):
        raise ConfigError(flag, "", f"expected a mapping of config sections as YAML/JSON text, got {text!r}")
    return value


def command_line(prog: str) -> str:
    """The command line that started this process, as ``prog args...`` (for provenance):
    ``prog`` names the program (``fovgym``, ``python agents/train_ppo.py``), the arguments
    (the sub-command included) are this process's."""
    return " ".join([prog, *(shlex.quote(a) for a in sys.argv[1:])])


# ---------------------------------------------------------------------------- train
def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="ppo",
                        help="training recipe: a shipped name (ppo) or a YAML path (default ppo)")
    parser.add_argument("--run-dir", default=None, help="run directory (default runs/ppo/<name>)")
    parser.add_argument("--resume", metavar="RUN_DIR", default=None,
                        help="continue the run in RUN_DIR from its last complete checkpoint")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config key, e.g. env.config.observation.rna=none (repeatable)")
    parser.add_argument("--steps", type=int, default=None, help="override total_timesteps")
    parser.add_argument("--seed", type=int, default=None, help="override seed")
    parser.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--engine", choices=("sb3", "rllib"), default=None,
                        help="training library (default: the recipe's engine, sb3); rllib needs the [ray] extra")
    parser.add_argument("--address", default=None,
                        help="engine rllib: Ray cluster address (HEAD:6379 or auto; default a local Ray instance)")


def run_train(args: argparse.Namespace, prog: str = "fovgym"):
    """Train as the command line says (``--resume`` reads the run's own config.yaml)."""
    from fovgym.rl.recipe import EngineKind, load_recipe     # shapely, scipy (the shield's geometry)

    overrides = list(args.overrides)
    for key, value in (("total_timesteps", args.steps), ("seed", args.seed), ("n_envs", args.n_envs)):
        if value is not None:
            overrides.append(f"{key}={value}")
    if args.no_progress:
        overrides.append("progress_bar=false")
    if getattr(args, "engine", None) is not None:
        overrides.append(f"engine={args.engine}")
    command = command_line(prog)
    if args.resume is not None:
        run_dir = Path(args.resume)
        if not (run_dir / CONFIG_FILE).is_file():
            raise FileNotFoundError(f"--resume {run_dir}: no {CONFIG_FILE} (is it a training run directory?)")
        cfg, run_dir, resume = load_recipe(run_dir / CONFIG_FILE, overrides), run_dir, True
    else:
        cfg, run_dir, resume = load_recipe(args.config, overrides), args.run_dir, False
    if cfg.engine is EngineKind.RLLIB:
        from fovgym.rl.rllib.trainer import train_rllib
        result = train_rllib(cfg, run_dir, resume=resume, command=command, address=getattr(args, "address", None))
    else:
        from fovgym.rl.train import train           # SB3 and torch
        result = train(cfg, run_dir, resume=resume, command=command)
    print(f"{result.run_dir}: {result.num_timesteps} steps ({result.steps_this_run} in this run, "
          f"{result.wall_time_s:.1f} s, {result.steps_per_s:.0f} steps/s)"
          + (f", resumed from {result.resumed_from}" if result.resumed_from is not None else ""))
    return result


# ---------------------------------------------------------------------------- eval
def add_eval_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("policies", nargs="*", default=None,
                        help="policy specs: rna_planner, straight, shipped[:name], a PPO run dir or .zip, "
                             "each optionally label=spec (default: rna_planner straight and the shipped policies)")
    parser.add_argument("--scenario", action="append", default=None,
                        help="scenario name, YAML path or 'random' (repeatable; default paper_sim)")
    parser.add_argument("--seeds", default="10000-10019", help="seeds, e.g. 0-9 or 1,2,3 (default: held-out 10000-10019)")
    parser.add_argument("--env", default="fovgym/FovNav-v0", help="env id")
    parser.add_argument("--env-config", default=None, help="env config overrides as YAML/JSON text")
    parser.add_argument("--safety-margin", type=float, default=None, help="RNA planner safety margin, m")
    parser.add_argument("--out", default="runs/eval", help="output folder")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--gif", action="store_true",
                        help="also write camera_<scenario>_<policy>.gif (camera view and map, first seed)")


def run_eval(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.evaluate import evaluate                 # PyBullet and the planners
    from fovgym.rl.policy_specs import default_policies

    planner_kwargs = {} if args.safety_margin is None else {"safety_margin": args.safety_margin}
    result = evaluate(args.policies or default_policies(), scenarios=args.scenario or ["paper_sim"],
                      seeds=parse_seeds(args.seeds), out=args.out, env_id=args.env,
                      env_config=_env_config(args.env_config), planner_kwargs=planner_kwargs,
                      figures=not args.no_figures, gif=args.gif)
    print(markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")
    return result


# ---------------------------------------------------------------------------- pick, ship
def add_pick_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, help="training run directory (holds config.yaml, checkpoints/)")
    parser.add_argument("--seeds", default=VALIDATION_SEEDS, help="validation seeds (default 20000-20099)")
    parser.add_argument("--env-config", default=None, help="evaluation env overrides as YAML/JSON text")


def run_pick(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.pick import pick                          # PyBullet and the planners

    chosen = pick(args.run_dir, parse_seeds(args.seeds), _env_config(args.env_config))
    print(markdown_table(chosen["rows"]), end="")
    n = chosen["num_timesteps"]
    print(f"pick: step {n} -> fovgym ship {args.run_dir} --name NAME --which step:{n}")
    return chosen


def add_ship_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--name", required=True, help="policy name (file stem in fovgym/policies/)")
    parser.add_argument("--which", default="best", help="final, best, latest or step:N (default best)")
    parser.add_argument("--out", type=Path, default=SHIPPED, help="folder (default: the package's policies/)")
    parser.add_argument("--notes", default="", help="free text stored with the policy")


def run_ship(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.ship import ship                          # SB3 and torch

    info = ship(args.run_dir, args.name, args.which, args.out, args.notes)
    print(f"shipped {args.out / args.name}.zip ({info['trained']['num_timesteps']} steps, {args.which})")
    return info


# ---------------------------------------------------------------------------- study, report
def add_study_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="study",
                        help="study config: a shipped name (study) or a YAML path (default study)")
    parser.add_argument("--study-dir", default=None, help="study directory (default runs/study/<name>)")
    parser.add_argument("--resume", metavar="STUDY_DIR", default=None,
                        help="restore the study in STUDY_DIR after a stop (finished trials are not rerun)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a study key, e.g. seeds=[0,1] (repeatable)")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address (HEAD:6379 or auto; default: a local Ray instance)")
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default all)")
    parser.add_argument("--verbose", type=int, default=1, help="Ray Tune verbosity 0-3 (default 1)")


def run_study_command(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.study.config import load_study           # shapely, scipy
    from fovgym.rl.study.report import make_report
    from fovgym.rl.study.results import read_study_dir
    from fovgym.rl.study.runner import run_study             # Ray, SB3, PyBullet

    if args.resume is not None:
        study = read_study_dir(args.resume)
        if args.overrides:
            raise ConfigError("--set", "", "a resumed study keeps its own study.yaml; --set applies to new studies")
        result = run_study(study, args.resume, resume=True, address=args.address, num_cpus=args.num_cpus,
                           verbose=args.verbose)
    else:
        result = run_study(load_study(args.config, args.overrides), args.study_dir, address=args.address,
                           num_cpus=args.num_cpus, verbose=args.verbose)
    status = result.status
    print(f"{result.study_dir}: {status['finished']}/{status['total']} trials finished "
          f"({result.wall_time_s:.1f} s, Ray start {result.ray_init_s:.1f} s)")
    for error in result.errors:
        print(f"trial error: {error}", file=sys.stderr)
    report = make_report(result.study_dir)
    print(f"wrote {', '.join(str(p) for p in report.outputs.values())}")
    return result


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study_dir", type=Path, help="study directory (holds study.yaml, trials/)")
    parser.add_argument("--no-figure", action="store_true", help="skip the performance-profile figure")


def run_report(args: argparse.Namespace, prog: str = "fovgym"):
    from fovgym.rl.study.report import make_report           # scipy; matplotlib for the figure

    report = make_report(args.study_dir, figure=not args.no_figure)
    print(report.markdown, end="")
    print(f"wrote {', '.join(str(p) for p in report.outputs.values())}")
    return report


COMMANDS: dict[str, Command] = {
    "train": Command("train PPO on a recipe (default: the shipped configs/ppo.yaml)", add_train_arguments, run_train),
    "eval": Command("evaluate policies and planners on the same seeds", add_eval_arguments, run_eval),
    "pick": Command("pick a run's checkpoint on validation seeds", add_pick_arguments, run_pick),
    "ship": Command("copy a trained policy into fovgym/policies/", add_ship_arguments, run_ship),
    "study": Command("variants x training seeds as Ray Tune trials (needs the [ray] extra)",
                     add_study_arguments, run_study_command),
    "report": Command("interval estimates and performance profiles of a study", add_report_arguments, run_report),
}


def script_main(name: str, prog: str, argv: list[str] | None = None) -> int:
    """Run command ``name`` as the script ``prog`` (the ``agents/*.py`` entry points)."""
    command = COMMANDS[name]
    parser = argparse.ArgumentParser(prog=prog, description=command.help)
    command.add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        command.run(args, f"python agents/{prog}.py")
    except EXPECTED_ERRORS as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2
    return 0
