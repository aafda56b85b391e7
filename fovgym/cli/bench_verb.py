"""``fovgym bench``: the one door of the benchmarks (:mod:`fovgym.bench`)."""

from __future__ import annotations

import argparse

from fovgym.cli.parsing import Command


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from fovgym.bench import add_arguments as add

    add(parser)


def run(args: argparse.Namespace, prog: str = "fovgym") -> None:
    from fovgym.bench import run as run_benchmarks

    run_benchmarks(args.names, args)


COMMANDS: dict[str, Command] = {
    "bench": Command("benchmarks: geometry, rna, env, vector, train, long-run", add_arguments, run,
                     "Time the geometry, the regions, the PyBullet env, the batched env, training to quality and a "
                     "long run (medians of repeated calls, ratios measured side by side in one run) and print the "
                     "results. Each benchmark's options are listed under its name."),
}
