"""Benchmarks, all behind one door: ``fovgym bench NAME ...``. Each reports medians and ratios
measured side by side in one run (the machine's speed varies from day to day, so only a
ratio taken in one run compares).

============  ================================================================================
name          what it measures (module)
============  ================================================================================
geometry      project + margins, best_view throughput and latency (:mod:`fovgym.bench.geometry`)
rna           the analytic and exact regions, a fresh random layout (:mod:`fovgym.bench.geometry`)
env           the PyBullet env beside PandaReach-v3, memory per env (:mod:`fovgym.bench.env`)
vector        the native batched env beside the PyBullet env, the SB3 adapter, PPO (:mod:`fovgym.bench.vector`)
train         time to quality of the training recipes, seed by seed (:mod:`fovgym.bench.train`)
long-run      a million steps in one process: flat memory, no client leak (:mod:`fovgym.bench.long_run`)
============  ================================================================================

``fovgym bench`` with no name runs geometry, rna, env and vector; train (about 25 min) and
long-run (about 20 min) run when named.
"""

from __future__ import annotations

import argparse
import importlib
from dataclasses import dataclass
from typing import Callable

from fovgym.bench.measure import BenchmarkFailed
from fovgym.core.errors import ConfigError


@dataclass(frozen=True)
class Benchmark:
    """One benchmark: a one-line summary, ``module:function`` that runs it (parsed options in,
    rows of (label, value) out) and, when it has options, ``module:function`` adding them."""

    summary: str
    runner: str
    options: str | None = None

    def _load(self, path: str) -> Callable:
        module, _, name = path.partition(":")
        return getattr(importlib.import_module(module), name)

    def run(self, args: argparse.Namespace) -> list[tuple[str, str]]:
        return self._load(self.runner)(args)

    def add_options(self, parser: argparse.ArgumentParser, name: str) -> None:
        if self.options is not None:
            self._load(self.options)(parser.add_argument_group(f"options of {name}"))


BENCHMARKS: dict[str, Benchmark] = {
    "geometry": Benchmark("the camera and the best view", "fovgym.bench.geometry:geometry_rows"),
    "rna": Benchmark("the regions and a fresh random layout", "fovgym.bench.geometry:rna_rows"),
    "env": Benchmark("the PyBullet env beside PandaReach-v3", "fovgym.bench.env:run"),
    "vector": Benchmark("the native batched env, the SB3 adapter and PPO", "fovgym.bench.vector:run"),
    "train": Benchmark("time to quality of the recipes (~25 min)", "fovgym.bench.train:run",
                       "fovgym.bench.train:add_arguments"),
    "long-run": Benchmark("N steps in one process: memory and PyBullet clients (~20 min)",
                          "fovgym.bench.long_run:run", "fovgym.bench.long_run:add_arguments"),
}
"""Every benchmark by name."""
DEFAULT = ("geometry", "rna", "env", "vector")
"""What ``fovgym bench`` runs when no name is given."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The names and every benchmark's options (each group says whose they are)."""
    lines = "; ".join(f"{name}: {b.summary}" for name, b in BENCHMARKS.items())
    parser.add_argument("names", nargs="*", default=list(DEFAULT), metavar="NAME",
                        help=f"benchmarks to run (default: {' '.join(DEFAULT)}). {lines}")
    for name, bench in BENCHMARKS.items():
        bench.add_options(parser, name)


def run(names: list[str], args: argparse.Namespace | None = None) -> list[tuple[str, list[tuple[str, str]]]]:
    """Run the benchmarks ``names`` in order, printing each one's rows as they come; returns
    them. ``args``: the parsed options (default: every benchmark's defaults).

    Raises:
        ConfigError: an unknown name, naming the known ones.
    """
    unknown = [name for name in names if name not in BENCHMARKS]
    if unknown:
        raise ConfigError("bench", ", ".join(unknown), f"unknown benchmark; choose from {', '.join(BENCHMARKS)}")
    if args is None:
        parser = argparse.ArgumentParser()
        add_arguments(parser)
        args = parser.parse_args(list(names))
    results = []
    for name in names:
        print(f"## {name}", flush=True)
        try:
            rows = BENCHMARKS[name].run(args)
        except BenchmarkFailed as failed:
            _print_rows(failed.rows)
            raise
        _print_rows(rows)
        results.append((name, rows))
    return results


def _print_rows(rows: list[tuple[str, str]]) -> None:
    for label, value in rows:
        print(f"{label:60s} {value}", flush=True)
