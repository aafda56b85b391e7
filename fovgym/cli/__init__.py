"""The ``fovgym`` command: demo, rna, bench, train, eval, pick, ship, dataset, imitate, study, report.

Each verb lives in a module of this package (:mod:`fovgym.cli.geometry_verbs`,
:mod:`fovgym.cli.bench_verb`, :mod:`fovgym.cli.rl_verbs`) as a
:class:`fovgym.cli.parsing.Command`. Heavy modules (PyBullet, torch, SB3) are imported by
the verbs that use them, so ``fovgym --help`` starts fast and prints nothing but the help.
Every mistake in the arguments or the inputs is one line ``fovgym: ...`` on stderr with exit
status 2; a benchmark that finds a bound broken exits with status 1.
"""

from __future__ import annotations

import argparse
import sys

import fovgym
from fovgym.cli import bench_verb, geometry_verbs, rl_verbs
from fovgym.cli.parsing import ArgumentParser, Command, expected_errors

DESCRIPTION = ("fovgym: field-of-view-constrained navigation. A robot with a pan-tilt camera drives to a goal "
               "while keeping every marker point in view; RNA is the ground region where no pan/tilt can. "
               "Run 'fovgym COMMAND --help' for a command's arguments.")

COMMANDS: dict[str, Command] = {**geometry_verbs.COMMANDS, **bench_verb.COMMANDS, **rl_verbs.COMMANDS}
"""Sub-commands by name."""


def build_parsers() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    """The ``fovgym`` parser and each sub-command's parser by name."""
    parser = ArgumentParser(prog="fovgym", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"fovgym {fovgym.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    return parser, {name: command.add_to(sub, name) for name, command in COMMANDS.items()}


def main(argv: list[str] | None = None) -> int:
    from fovgym.bench.measure import BenchmarkFailed

    parser, verbs = build_parsers()
    args, unknown = parser.parse_known_args(argv)
    if unknown:                                   # the sub-command's usage, not fovgym's
        verbs[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        COMMANDS[args.command].run(args, "fovgym")
    except BenchmarkFailed as exc:
        print(f"fovgym: {exc}", file=sys.stderr)
        return 1
    except expected_errors() as exc:
        print(f"fovgym: {exc}", file=sys.stderr)
        return 2
    return 0
