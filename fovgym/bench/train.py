"""Time to quality (``fovgym bench train``): the wall time a training recipe needs, on this
machine, to reach validation success >= 95% with >= 99% of steps in view on unseen layouts.

Each (recipe, seed) trains in a fresh process (``fovgym bench train JOB RECIPE SEED``)
from a warm disk cache: the parent builds every layout pool first (training pools and the
validation pool), so pool building is not timed. The clock starts in the child before the
envs and the model are built and runs during training only: validation checks stop it.

Every ``check_seconds`` of training (at the end of a rollout) the policy is screened on the
validation set in the native batched env (:class:`NativeValidation`: all episodes at once,
a few seconds); when the screen passes the bar, the same episodes run in the PyBullet env
(:class:`PyBulletValidation`, the evaluation ``fovgym eval`` and ``fovgym pick`` do), and
the first PyBullet pass is the time to quality. A run that reaches ``max_steps`` without
one is "not reached". The validation set is the project's (:mod:`fovgym.rl.validation`):
seeds 20000.. on 32 layouts of the env's default family that no run trains on
(``layout: {pool_seed: 2}``), with the recipe's observation settings.

Outputs in ``--out`` (default ``runs/bench_train``), each written atomically:
``runs/<recipe>_s<seed>.json`` per run (rewritten after every check, ``done`` at the end, so
a stopped bench resumes with the runs it finished), ``results.json`` (every run and the
medians and ratio) and, with ``--figure``, the figure of validation against training time.

``recipe_r2`` keeps the recipe of commit 3a624bc (32 envs x 128 steps, 10 epochs, lr 3e-4)
to compare with the shipped ``ppo`` recipe.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import yaml

from fovgym.core.atomic_files import write_json_atomic
from fovgym.core.errors import ConfigError
from fovgym.rl.validation import (
    VALIDATION_EPISODES,
    VALIDATION_FIRST_SEED,
    VALIDATION_LAYOUT,
    BatchedValidation,
    PyBulletValidation,
    SB3Actor,
    validation_config,
)

if TYPE_CHECKING:
    from fovgym.rl.recipe import RecipeConfig

DEFAULT_OUT = Path("runs") / "bench_train"


@dataclass(frozen=True)
class QualityBar:
    """Validation quality to reach: success rate and fraction of steps with every point in view."""

    success: float = 0.95
    in_view: float = 0.99

    def met(self, success: float, in_view: float) -> bool:
        return success >= self.success and in_view >= self.in_view


@dataclass(frozen=True)
class BenchRecipe:
    """A recipe of the bench: a recipe file (shipped name or path) and overrides of it."""

    name: str
    recipe: str
    overrides: tuple[str, ...] = ()
    description: str = ""


RECIPE_R2_OVERRIDES = (
    "total_timesteps=1500000", "n_envs=32", "vec_env=native", "torch_threads=1",
    "ppo.learning_rate=0.0003", "ppo.n_steps=128", "ppo.batch_size=1024", "ppo.n_epochs=10",
    "ppo.gamma=0.99", "ppo.gae_lambda=0.95", "ppo.clip_range=0.2", "ppo.ent_coef=0.0", "ppo.vf_coef=0.5",
    "ppo.max_grad_norm=0.5", "ppo.net_arch=[64, 64]", "ppo.log_std_init=-0.5",
    "normalize.norm_obs=true", "normalize.norm_reward=true", "normalize.clip_obs=10.0", "normalize.clip_reward=10.0",
)
"""Every training key of ``configs/ppo.yaml`` at commit 3a624bc, now ``configs/ppo_v0.yaml`` (its env
section is that recipe's)."""

RECIPES: dict[str, BenchRecipe] = {
    "ppo": BenchRecipe("ppo", "ppo", (), "the default recipe (configs/ppo.yaml, FovNavRandom-v2)"),
    "ppo_v0": BenchRecipe("ppo_v0", "ppo_v0", (), "the v0 recipe (configs/ppo_v0.yaml, FovNavRandom-v0)"),
    "recipe_r2": BenchRecipe("recipe_r2", "ppo_v0", RECIPE_R2_OVERRIDES,
                             "the recipe of commit 3a624bc: 32 envs x 128 steps, 10 epochs, lr 3e-4"),
}
"""The recipes ``fovgym bench train`` can time, by name."""


@dataclass(frozen=True)
class TrainBenchConfig:
    """What ``fovgym bench train`` runs.

    Attributes:
        seeds: {recipe name: training seeds}; runs go seed by seed, recipes in turn.
        max_steps: step cap of every run (env steps); past it a run is "not reached".
        check_seconds: training seconds between validation checks.
        episodes: validation episodes per check (seeds 20000, 20001, ...).
        bar: the quality to reach.
        overrides: ``key=value`` overrides applied to every recipe after its own.
        recipe_files: {recipe name: recipe file} replacing a recipe's base file.
        validation_layout: the validation episodes' ``layout`` section.
        out: output folder.
    """

    seeds: dict[str, tuple[int, ...]] = field(default_factory=lambda: {"ppo": (0, 1, 2, 3, 4)})
    max_steps: int = 2_000_000
    check_seconds: float = 10.0
    episodes: int = VALIDATION_EPISODES
    bar: QualityBar = QualityBar()
    overrides: tuple[str, ...] = ()
    recipe_files: dict[str, str] = field(default_factory=dict)
    validation_layout: dict[str, Any] = field(default_factory=lambda: dict(VALIDATION_LAYOUT))
    out: Path = DEFAULT_OUT

    def recipe(self, name: str) -> BenchRecipe:
        from fovgym.core.errors import ConfigError
        if name not in RECIPES:
            raise ConfigError("bench train", name, f"unknown recipe; choose from {', '.join(RECIPES)}")
        found = RECIPES[name]
        return replace(found, recipe=self.recipe_files[name]) if name in self.recipe_files else found

    def config(self, name: str, seed: int) -> "RecipeConfig":
        """The training config of recipe ``name`` with ``seed``."""
        from fovgym.rl.recipe import load_recipe
        r = self.recipe(name)
        return load_recipe(r.recipe, [*r.overrides, *self.overrides, f"seed={seed}", "progress_bar=false"])

    def jobs(self) -> list[tuple[str, int]]:
        """(recipe, seed) in run order: first seeds of every recipe, then second seeds, ..."""
        for name in self.seeds:
            self.recipe(name)
        longest = max((len(s) for s in self.seeds.values()), default=0)
        return [(name, seeds[k]) for k in range(longest) for name, seeds in self.seeds.items() if k < len(seeds)]

    def to_dict(self) -> dict[str, Any]:
        return {"seeds": {k: list(v) for k, v in self.seeds.items()}, "max_steps": self.max_steps,
                "check_seconds": self.check_seconds, "episodes": self.episodes, "bar": asdict(self.bar),
                "overrides": list(self.overrides), "recipe_files": dict(self.recipe_files),
                "validation_layout": dict(self.validation_layout),
                "out": str(self.out)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "TrainBenchConfig":
        return cls(seeds={k: tuple(v) for k, v in data["seeds"].items()}, max_steps=data["max_steps"],
                   check_seconds=data["check_seconds"], episodes=data["episodes"], bar=QualityBar(**data["bar"]),
                   overrides=tuple(data["overrides"]), recipe_files=dict(data["recipe_files"]),
                   validation_layout=dict(data["validation_layout"]), out=Path(data["out"]))


# ---------------------------------------------------------------------------- one run (child process)
def run_one(settings: TrainBenchConfig, name: str, seed: int, path: Path) -> dict[str, Any]:
    """Train recipe ``name`` with ``seed`` until the bar is met (a PyBullet pass) or
    ``max_steps``; write the run's record to ``path`` after every check. Run it in a fresh
    process (the bench's parent does)."""
    start = time.perf_counter()
    import torch

    import fovgym  # noqa: F401  (registers the envs)
    from fovgym.rl.sb3_model import build_model, normalize_envs, without_log_files, wrap_envs
    from fovgym.rl.training_envs import make_vec_env

    cfg = settings.config(name, seed)
    record: dict[str, Any] = {"recipe": name, "seed": seed, "done": False, "reached": False,
                              "config": cfg.to_dict(), "checks": [], "import_s": round(time.perf_counter() - start, 2)}
    clock0 = time.perf_counter()                     # the timed part starts here
    if cfg.torch_threads > 0:
        torch.set_num_threads(cfg.torch_threads)
    venv = make_vec_env(cfg)
    venv, _ = wrap_envs(cfg, venv, None)
    venv = normalize_envs(cfg, venv)
    model = without_log_files(build_model(cfg, venv, path.parent / "tb"))   # logs are not part of what is timed
    record["setup_s"] = round(time.perf_counter() - clock0, 2)
    val_config = validation_config(cfg, settings.validation_layout)
    screen = BatchedValidation(cfg.env.id, val_config, settings.episodes)
    clock = TrainingClock(clock0)
    check = quality_callback(settings, cfg.env.id, val_config, screen, record, path, clock)
    try:
        model.learn(settings.max_steps, callback=check, progress_bar=False)
        record.update(done=True, steps=int(model.num_timesteps), training_s=round(clock.training_seconds(), 2),
                      steps_per_s=round(model.num_timesteps / max(clock.training_seconds(), 1e-9), 1),
                      checks_s=round(clock.paused, 2), process_s=round(time.perf_counter() - start, 2))
        write_json_atomic(path, record)
    finally:
        venv.close()
        screen.close()
        check.close()
    return record


class TrainingClock:
    """Training seconds since ``start`` (``time.perf_counter``), less the time spent in checks."""

    def __init__(self, start: float) -> None:
        self.start, self.paused = start, 0.0

    def training_seconds(self) -> float:
        return time.perf_counter() - self.start - self.paused


def quality_callback(settings: TrainBenchConfig, env_id: str, val_config: dict[str, Any], screen: BatchedValidation,
                  record: dict[str, Any], path: Path, clock: TrainingClock) -> Any:
    """The SB3 callback that validates every ``check_seconds`` of training, at the end of a
    rollout: the native screen, then (once it passes) the PyBullet episodes; the first
    PyBullet pass of the bar stops training and is the time to quality. Each check goes into
    ``record`` (written to ``path``) and off ``clock``."""
    from stable_baselines3.common.callbacks import BaseCallback

    bar = settings.bar

    class QualityCheck(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next_check = settings.check_seconds
            self.stop = False
            self.full: list[PyBulletValidation] = []       # made at the first screen pass

        def _on_step(self) -> bool:
            return not self.stop

        def _on_rollout_end(self) -> None:
            t = clock.training_seconds()
            if t < self.next_check:
                return
            self.next_check = t + settings.check_seconds
            check_start = time.perf_counter()
            stats = self.model.get_vec_normalize_env()
            actor = SB3Actor(self.model, stats)
            s, v = screen.run(actor)
            entry: dict[str, Any] = {"training_s": round(t, 2), "steps": int(self.model.num_timesteps),
                                     "native_success": s, "native_in_view": v}
            if bar.met(s, v):
                if not self.full:
                    self.full.append(PyBulletValidation(env_id, val_config, settings.episodes))
                ps, pv = self.full[0].run(actor)
                entry.update(pybullet_success=ps, pybullet_in_view=pv)
                if bar.met(ps, pv):
                    self.stop = True
                    record.update(reached=True, time_to_quality_s=round(t, 2),
                                  steps_to_quality=int(self.model.num_timesteps))
            entry["check_s"] = round(time.perf_counter() - check_start, 2)
            record["checks"].append(entry)
            write_json_atomic(path, record)
            clock.paused += time.perf_counter() - check_start

        def close(self) -> None:
            for env in self.full:
                env.close()

    return QualityCheck()


# ---------------------------------------------------------------------------- the bench (parent)
def warm_caches(settings: TrainBenchConfig) -> float:
    """Build every layout pool the bench uses into the disk cache (not timed); seconds taken."""
    from fovgym.envs.config import config_for
    from fovgym.envs.layout_source import prepare_pool

    t0 = time.perf_counter()
    for name, seeds in settings.seeds.items():
        if not seeds:
            continue
        cfg = settings.config(name, seeds[0])
        for env_config in (cfg.env.config, validation_config(cfg, settings.validation_layout)):
            env_cfg = config_for(cfg.env.id, "random", env_config)
            pool = env_cfg.layout.pool_size if env_cfg.layout is not None else None
            prepare_pool(env_cfg, workers=2 if pool is not None and pool >= 64 else 1, progress=False)
    return time.perf_counter() - t0


def run_path(out: Path, name: str, seed: int) -> Path:
    return out / "runs" / f"{name}_s{seed}.json"


def _read(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def summarise_runs(runs: Sequence[dict[str, Any]], settings: TrainBenchConfig) -> dict[str, Any]:
    """Per recipe: seconds to quality per seed, the median (None if any seed did not reach),
    steps/s; and the ratio of the medians (recipe_r2 over ppo_v0, the old and the new v0
    recipe) when both exist."""
    recipes: dict[str, Any] = {}
    for name in settings.seeds:
        mine = [r for r in runs if r["recipe"] == name]
        times = [r.get("time_to_quality_s") if r.get("reached") else None for r in mine]
        recipes[name] = {
            "seeds": [r["seed"] for r in mine], "time_to_quality_s": times,
            "steps_to_quality": [r.get("steps_to_quality") for r in mine],
            "median_s": statistics.median(times) if times and None not in times else None,
            "steps_per_s": [r.get("steps_per_s") for r in mine],
        }
    old, new = recipes.get("recipe_r2", {}).get("median_s"), recipes.get("ppo_v0", {}).get("median_s")
    return {"recipes": recipes, "ratio_recipe_r2_over_ppo_v0": round(old / new, 2) if old and new else None}


def run_bench(settings: TrainBenchConfig, verbose: bool = True) -> dict[str, Any]:
    """Warm the caches, run every (recipe, seed) not yet done in a fresh process, and write
    ``results.json``; returns its content."""
    out = settings.out
    out.mkdir(parents=True, exist_ok=True)
    warm_s = warm_caches(settings)
    job_path = out / "bench.json"
    write_json_atomic(job_path, settings.to_dict())
    runs = []
    for name, seed in settings.jobs():
        path = run_path(out, name, seed)
        found = _read(path)
        if found is None or not found.get("done"):
            if verbose:
                print(f"bench train: {name} seed {seed} ...", file=sys.stderr, flush=True)
            subprocess.run([sys.executable, "-m", "fovgym.bench.train", str(job_path), name, str(seed)],
                           check=True, env={**os.environ, "FOVGYM_PROGRESS": "0"})
            found = _read(path)
            if found is None or not found.get("done"):
                raise RuntimeError(f"bench train: {name} seed {seed} wrote no complete result to {path}")
        runs.append(found)
        if verbose:
            print(f"bench train: {name} seed {seed}: {_outcome(found)}", file=sys.stderr, flush=True)
    results = {"settings": settings.to_dict(), "warm_caches_s": round(warm_s, 1),
               "summary": summarise_runs(runs, settings), "runs": runs}
    write_json_atomic(out / "results.json", results)
    return results


def _outcome(run: dict[str, Any]) -> str:
    if run.get("reached"):
        return (f"{run['time_to_quality_s']:.0f} s to quality ({run['steps_to_quality']:,} steps, "
                f"{run['steps_per_s']:,.0f} steps/s)")
    return f"not reached in {run.get('steps', 0):,} steps ({run.get('training_s', 0):.0f} s)"


def result_rows(results: dict[str, Any]) -> list[tuple[str, str]]:
    """The bench's printed rows."""
    s = results["settings"]
    bar = s["bar"]
    rows = [("quality bar (validation, unseen layouts)",
             f"success >= {bar['success']:.0%}, steps in view >= {bar['in_view']:.0%}, {s['episodes']} episodes"),
            ("layout pools warmed first (not timed)", f"{results['warm_caches_s']:.0f} s")]
    for run in results["runs"]:
        rows.append((f"{run['recipe']} seed {run['seed']}", _outcome(run)))
    summary = results["summary"]
    for name, rec in summary["recipes"].items():
        med = rec["median_s"]
        rows.append((f"{name}: median time to quality over {len(rec['seeds'])} seeds",
                     f"{med:.0f} s" if med is not None else "not reached by every seed"))
    ratio = summary["ratio_recipe_r2_over_ppo_v0"]
    if ratio is not None:
        rows.append(("recipe_r2 / ppo_v0 median time to quality (target >= 4x)", f"{ratio:.1f}x"))
    return rows


# ---------------------------------------------------------------------------- figure
def time_to_quality_figure(results: dict[str, Any], path: Path) -> Path:
    """Validation success and steps in view against training seconds, per run; lines the native
    screen, dots the PyBullet checks; the bar dashed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fovgym.core.atomic_files import atomic_write

    bar = results["settings"]["bar"]
    colours = {"recipe_r2": "tab:grey", "ppo_v0": "tab:blue", "ppo": "tab:green"}
    names = {"recipe_r2": "old v0 recipe (recipe_r2)", "ppo_v0": "v0 recipe (ppo_v0)", "ppo": "v2 recipe (ppo)"}
    styles = ["-", "--", ":", "-."]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    keys = (("success", "validation success rate", bar["success"]), ("in_view", "fraction of steps all in view",
                                                                      bar["in_view"]))
    for ax, (key, label, level) in zip(axes, keys):
        for run in results["runs"]:
            checks = run["checks"]
            colour = colours.get(run["recipe"], None)
            t = [c["training_s"] for c in checks]
            tag = f"{names.get(run['recipe'], run['recipe'])}, seed {run['seed']}"
            tag += f": {run['time_to_quality_s']:.0f} s" if run.get("reached") else ": not reached"
            line, = ax.plot(t, [c[f"native_{key}"] for c in checks], styles[run["seed"] % len(styles)],
                            color=colour, lw=1.4, label=tag)
            full = [c for c in checks if f"pybullet_{key}" in c]
            ax.plot([c["training_s"] for c in full], [c[f"pybullet_{key}"] for c in full], "o",
                    color=line.get_color(), ms=5)
            if run.get("reached"):
                ax.axvline(run["time_to_quality_s"], color=line.get_color(), lw=0.6, alpha=0.5)
        ax.axhline(level, color="k", ls="--", lw=0.8)
        ax.text(ax.get_xlim()[0], level, f"  bar {level:.0%}", va="bottom", ha="left", fontsize=8)
        ax.set_xlabel("training wall time, s (validation checks excluded)")
        ax.set_ylabel(label)
        lowest = min((c[f"native_{key}"] for r in results["runs"] for c in r["checks"]), default=0.0)
        ax.set_ylim(max(0.0, min(0.8, lowest - 0.02)) if key == "in_view" else 0.0, 1.005)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right")
    last = VALIDATION_FIRST_SEED + results["settings"]["episodes"] - 1
    env_ids = ", ".join(sorted({run["config"]["env"]["id"].removeprefix("fovgym/") for run in results["runs"]}))
    fig.suptitle(f"Time to quality on {env_ids}: validation (seeds {VALIDATION_FIRST_SEED}-{last}, "
                 "unseen layouts) against training time\nlines: native-env screen; circles: PyBullet checks "
                 "(the first PyBullet pass of both bars ends a run)", fontsize=10)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110))
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- command line
def _seeds(items: Sequence[str]) -> dict[str, tuple[int, ...]]:
    from fovgym.rl.seeds import parse_seeds
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise ConfigError("--seeds", item, "expected RECIPE=SEEDS, e.g. ppo=0-2")
        out[name] = tuple(parse_seeds(text))
    return out


def add_arguments(group: "argparse._ArgumentGroup") -> None:
    """The options of ``fovgym bench train``."""
    group.add_argument("--seeds", nargs="+", metavar="RECIPE=SEEDS",
                       help=f"train: recipes ({', '.join(RECIPES)}) and their seeds (default: ppo=0-4)")
    group.add_argument("--max-steps", type=int, default=TrainBenchConfig.max_steps, help="train: step cap per run")
    group.add_argument("--check-seconds", type=float, default=TrainBenchConfig.check_seconds,
                       help="train: training seconds between validation checks")
    group.add_argument("--bar", type=float, nargs=2, metavar=("SUCCESS", "IN_VIEW"),
                       default=(QualityBar.success, QualityBar.in_view),
                       help="train: validation success rate and fraction of steps in view to reach")
    group.add_argument("--episodes", type=int, default=TrainBenchConfig.episodes, help="train: validation episodes")
    group.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="train: override a key of every recipe (repeatable)")
    group.add_argument("--recipe-file", action="append", default=[], metavar="RECIPE=PATH",
                       help="train: train RECIPE from another recipe file (its overrides still apply)")
    group.add_argument("--validation-layout", type=yaml.safe_load, default=dict(VALIDATION_LAYOUT),
                       help="train: layout section of the validation episodes")
    group.add_argument("--out", type=Path, default=DEFAULT_OUT, help="train: output folder")
    group.add_argument("--figure", type=Path, help="train: also write the figure here")


def settings_from(args: argparse.Namespace) -> TrainBenchConfig:
    """The bench settings of parsed ``fovgym bench train`` options."""
    files = dict(item.partition("=")[::2] for item in args.recipe_file)
    return TrainBenchConfig(max_steps=args.max_steps, check_seconds=args.check_seconds, episodes=args.episodes,
                              bar=QualityBar(*args.bar), overrides=tuple(args.overrides), recipe_files=files,
                              validation_layout=args.validation_layout, out=args.out,
                              **({"seeds": _seeds(args.seeds)} if args.seeds else {}))


def run(args: argparse.Namespace) -> list[tuple[str, str]]:
    """``fovgym bench train``: the bench as the options say; the figure with ``--figure``."""
    results = run_bench(settings_from(args))
    rows = result_rows(results)
    if args.figure:
        rows.append(("figure", str(time_to_quality_figure(results, args.figure))))
    return rows


def _child(argv: list[str]) -> int:
    """One (recipe, seed) of the bench in this fresh process: ``BENCH_JSON RECIPE SEED``."""
    bench_json, name, seed = argv
    # the recipes train on the v0 ids on purpose (the times compare recipes, not ids):
    # Gymnasium's "out of date" warning would repeat twice per run
    warnings.filterwarnings("ignore", message=".*is out of date.*", category=DeprecationWarning)
    settings = TrainBenchConfig.from_dict(json.loads(Path(bench_json).read_text()))
    run_one(settings, name, int(seed), run_path(settings.out, name, int(seed)))
    return 0


if __name__ == "__main__":      # the bench's child process (run_bench starts it)
    sys.exit(_child(sys.argv[1:]))
