"""Studies: a grid of recipe variants x training seeds, each a full fovgym training run,
run as Ray Tune trials (``fovgym study --config study``; the shipped ``configs/study.yaml``).

A trial trains one (variant, seed) with :func:`fovgym.rl.train.train` (its checkpoints,
resume and ``summary.json``), then evaluates the final model with
:func:`fovgym.rl.evaluate.evaluate` on the study's validation set and on each evaluation
set (test seeds, unseen layouts, ``paper_sim``, ...). Ray is imported only to run a study;
reading a study's config or results (:mod:`fovgym.rl.report`) needs no Ray.

Study directory (``--study-dir``, default ``runs/study/<name>``)::

    study.yaml                       the study config used (after --set overrides)
    recipes/<variant>.yaml           each variant's full training config (without the seed)
    trials/<variant>/seed_<k>/       a fovgym run directory (config.yaml, checkpoints/, ...)
        eval/<set>/summary.json      the evaluation of its final model on each set
        worker.json                  host and pid of the process running it (each start)
        trial.json                   written last: the trial's metrics (a finished trial)
    baselines/<set>/summary.json     the planners (rna_planner, straight) on each set
    tune/                            Ray Tune's experiment state (what --resume restores)
    study.json                       trial status, metrics and the shipped-seed pick
    report/                          fovgym report: tables, report.json, profile.png

Fault tolerance: a failed trial is retried up to ``max_failures`` times; a retry (or a
trial restarted by a resumed study) continues its run from the newest complete checkpoint
and skips the evaluations already written. ``fovgym study --resume STUDY_DIR`` restores
the Tune experiment after a killed driver (``Tuner.restore``): finished trials are never
rerun (Tune keeps them terminated, and a trial with ``trial.json`` returns its stored
result at once). Every file is written atomically.

Multi-node: ``--address HEAD:6379`` (see ``docs/scaling.md``); the study directory must be
on a filesystem every node sees, and fovgym must be installed on every node.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from fovgym.errors import ConfigError
from fovgym.atomic_files import write_json_atomic, write_text_atomic
from fovgym.schema import Section, option, plain, read_dataclass

SOURCE = "study config"
DEFAULT_STUDY = "study"
"""The shipped study ``fovgym study`` uses by default (``configs/study.yaml``)."""
DEFAULT_STUDIES = Path("runs") / "study"
STUDY_FILE = "study.yaml"
TRIAL_FILE = "trial.json"
WORKER_FILE = "worker.json"
TUNE_NAME = "tune"
VALIDATION = "validation"
"""Name of the validation set (the shipped-seed pick uses it, the report does not)."""
BASELINES = ("rna_planner", "straight")


# ---------------------------------------------------------------------------- config
@dataclass(frozen=True)
class EvalSet:
    """One evaluation set: a scenario (``random``: random layouts), seeds and env overrides.

    Attributes:
        scenario: scenario name or YAML path, or ``random``.
        seeds: episode seeds, e.g. ``10000-10099`` or ``1,2,3``.
        env_config: evaluation env overrides (e.g. ``{layout: {pool_seed: 1}}``).
    """

    scenario: str = option("random", "scenario name, YAML path or 'random'")
    seeds: str = option("10000-10099", "episode seeds, e.g. 10000-10099 or 1,2,3")
    env_config: dict = option(factory=dict, doc="evaluation env overrides")

    def seed_list(self) -> list[int]:
        from fovgym.rl.evaluate import parse_seeds
        return parse_seeds(self.seeds)


def _check_seeds(sec: Section, key: str, value: str) -> None:
    from fovgym.rl.evaluate import parse_seeds
    try:
        if not parse_seeds(value):
            raise ValueError
    except ValueError:
        raise sec.fail(key, f"expected seeds like 10000-10099 or 1,2,3, got {value!r}") from None


def _read_eval_set(sec: Section, key: str, default: Any) -> EvalSet:
    sub = sec.section(key, {})
    value = read_dataclass(sub, default if isinstance(default, EvalSet) else EvalSet())
    _check_seeds(sub, "seeds", value.seeds)
    return value


def _read_sets(sec: Section, key: str, default: Any) -> dict[str, EvalSet]:
    raw = sec.raw(key, {k: plain(v) for k, v in default.items()})
    if not isinstance(raw, Mapping) or not raw:
        raise sec.fail(key, "expected a non-empty mapping of set names to {scenario, seeds, env_config}")
    inner = Section(raw, sec.source, sec.key_path(key), sec.error)
    out = {}
    for name in raw:
        if name == VALIDATION:
            raise inner.fail(str(name), f"{VALIDATION!r} is the validation set: give it as evaluation.validation")
        out[str(name)] = _read_eval_set(inner, name, None)
    inner.done()
    return out


def _read_variants(sec: Section, key: str, default: Any) -> dict[str, tuple[str, ...]]:
    raw = sec.raw(key, {k: list(v) for k, v in default.items()})
    if not isinstance(raw, Mapping) or not raw:
        raise sec.fail(key, "expected a non-empty mapping of variant names to lists of key.path=value overrides")
    out = {}
    for name, overrides in raw.items():
        path = sec.key_path(f"{key}.{name}")
        if not isinstance(name, str) or not name or any(not (c.isalnum() or c in "-_") for c in name):
            raise sec.error(sec.source, path, "expected a variant name of letters, digits, - and _")
        if overrides is None:
            overrides = []
        if isinstance(overrides, str) or not isinstance(overrides, Sequence) or \
                any(not isinstance(o, str) or "=" not in o for o in overrides):
            raise sec.error(sec.source, path, f"expected a list of key.path=value overrides, got {overrides!r}")
        out[name] = tuple(overrides)
    return out


def _read_strings(sec: Section, key: str, default: Any) -> tuple[str, ...]:
    raw = sec.sequence(key, list(default))
    if any(not isinstance(v, str) for v in raw):
        raise sec.fail(key, f"expected a list of strings, got {raw!r}")
    return tuple(raw)


def _read_pairs(sec: Section, key: str, default: Any) -> tuple[tuple[str, str], ...]:
    raw = sec.sequence(key, [list(p) for p in default])
    for i, pair in enumerate(raw):
        if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2 or \
                any(not isinstance(v, str) for v in pair):
            raise sec.error(sec.source, sec.key_path(f"{key}[{i}]"), f"expected [variant, other], got {pair!r}")
    return tuple((str(a), str(b)) for a, b in raw)


def _read_seeds(sec: Section, key: str, default: Any) -> tuple[int, ...]:
    raw = sec.sequence(key, list(default))
    if not raw or any(isinstance(v, bool) or not isinstance(v, int) or v < 0 for v in raw) or \
            len(set(raw)) != len(raw):
        raise sec.fail(key, f"expected a non-empty list of distinct integers >= 0, got {raw!r}")
    return tuple(int(v) for v in raw)


@dataclass(frozen=True)
class EvaluationSettings:
    """How each trial's final model is evaluated.

    Attributes:
        validation: the set the shipped seed is picked on (never reported as a result).
        sets: the reported sets, by name.
        baselines: planners evaluated once per set beside the trials.
    """

    validation: EvalSet = option(EvalSet("random", "20000-20099", {"layout": {"pool_seed": 2}}),
                                 "validation set (shipped-seed pick)", reader=_read_eval_set)
    sets: dict = option(factory=lambda: {"test": EvalSet()}, doc="reported sets by name", reader=_read_sets)
    baselines: tuple[str, ...] = option(BASELINES, "planners evaluated beside the trials", reader=_read_strings)


@dataclass(frozen=True)
class ReportSettings:
    """What ``fovgym report`` computes.

    Attributes:
        comparisons: ``[variant, other]`` pairs: probability that ``variant`` improves on
            ``other``.
        confidence: confidence level of the intervals.
        resamples: bootstrap resamples per interval.
    """

    comparisons: tuple = option((), "[variant, other] pairs for the probability of improvement",
                                reader=_read_pairs)
    confidence: float = option(0.95, "confidence level", lo=0.5, hi=1.0, hi_open=True)
    resamples: int = option(2000, "bootstrap resamples per interval", lo=100)


@dataclass(frozen=True)
class StudyConfig:
    """A study (``configs/study.yaml``).

    Attributes:
        name: study name (default directory ``runs/study/<name>``).
        recipe: base training recipe, a shipped name or a YAML path.
        overrides: ``key.path=value`` overrides applied to every variant (before its own).
        variants: variant name -> its overrides of the recipe.
        seeds: training seeds (each variant is trained once per seed).
        cpus_per_trial: CPUs Ray reserves per trial.
        max_failures: retries of a failed trial.
        max_concurrent: trials at once (0: as many as the CPUs allow).
        evaluation: see :class:`EvaluationSettings`.
        report: see :class:`ReportSettings`.
    """

    name: str = option("study", "study name")
    recipe: str = option("ppo", "base recipe: shipped name or YAML path")
    overrides: tuple[str, ...] = option((), "overrides applied to every variant", reader=_read_strings)
    variants: dict = option(factory=lambda: {"ppo": ()}, doc="variant name -> overrides", reader=_read_variants)
    seeds: tuple[int, ...] = option((0,), "training seeds", reader=_read_seeds)
    cpus_per_trial: float = option(1.0, "CPUs reserved per trial", lo=0.0, lo_open=True)
    max_failures: int = option(2, "retries of a failed trial", lo=0)
    max_concurrent: int = option(0, "trials at once (0: as the CPUs allow)", lo=0)
    evaluation: EvaluationSettings = option(factory=EvaluationSettings, doc="per-trial evaluation")
    report: ReportSettings = option(factory=ReportSettings, doc="fovgym report settings")

    def __post_init__(self) -> None:
        for i, (a, b) in enumerate(self.report.comparisons):
            for name in (a, b):
                if name not in self.variants and name not in self.evaluation.baselines:
                    raise ConfigError(SOURCE, f"report.comparisons[{i}]", f"unknown variant {name!r}; "
                                      f"variants: {', '.join(self.variants)}")

    def to_dict(self) -> dict[str, Any]:
        return plain(self)


def parse_study_config(data: Mapping[str, Any] | None = None, source: str = SOURCE) -> StudyConfig:
    """A :class:`StudyConfig` from a nested dict; an unknown key raises ConfigError naming its path."""
    return read_dataclass(Section({} if data is None else data, source, error=ConfigError), StudyConfig())


def load_study(name_or_path: "str | Path | None" = None, overrides: Sequence[str] = ()) -> StudyConfig:
    """Read a study (shipped name such as ``study`` or a YAML path) with ``key.path=value`` overrides."""
    from fovgym.rl.recipe import read_config_yaml
    data, source = read_config_yaml(DEFAULT_STUDY if name_or_path is None else name_or_path, overrides)
    return parse_study_config(data, source=source)


def variant_recipe(study: StudyConfig, variant: str, seed: int | None = None):
    """The :class:`~fovgym.rl.recipe.TrainConfig` of ``variant`` (with ``seed`` if given):
    the base recipe, then the study's overrides, then the variant's."""
    from fovgym.rl.recipe import load_recipe
    extra = [f"name={variant}" if seed is None else f"name={variant}_seed{seed}", "progress_bar=false"]
    if seed is not None:
        extra.append(f"seed={seed}")
    return load_recipe(study.recipe, [*study.overrides, *study.variants[variant], *extra])


# ---------------------------------------------------------------------------- layout
def trial_dir(study_dir: Path, variant: str, seed: int) -> Path:
    return Path(study_dir) / "trials" / variant / f"seed_{seed}"


def read_study_dir(study_dir: "str | Path") -> StudyConfig:
    """The config of the study in ``study_dir``.

    Raises:
        ConfigError: ``study_dir`` is missing or holds no ``study.yaml``.
    """
    study_dir = Path(study_dir)
    if not study_dir.is_dir():
        raise ConfigError("study_dir", str(study_dir), "no such study directory")
    path = study_dir / STUDY_FILE
    if not path.is_file():
        raise ConfigError("study_dir", str(study_dir), f"no {STUDY_FILE}: not a study directory "
                          "(fovgym study --config ... --study-dir DIR makes one)")
    return load_study(path)


def read_trial(study_dir: Path, variant: str, seed: int) -> dict | None:
    """The stored result of a finished trial, or None."""
    path = trial_dir(study_dir, variant, seed) / TRIAL_FILE
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def read_baseline(study_dir: Path, set_name: str) -> dict[str, dict] | None:
    """Per-planner summary rows of a set, or None when not evaluated yet."""
    path = Path(study_dir) / "baselines" / set_name / "summary.json"
    try:
        return {row["policy"]: row for row in json.loads(path.read_text())["summary"]}
    except (OSError, ValueError, KeyError):
        return None


# ---------------------------------------------------------------------------- one trial
def _evaluated(out: Path, seeds: Sequence[int]) -> dict | None:
    """The stored evaluation in ``out`` if it covers ``seeds``, else None."""
    try:
        data = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    return data if data.get("meta", {}).get("seeds") == list(seeds) else None


def _evaluate_set(policies: Sequence[str], ev: EvalSet, out: Path, env_id: str) -> list[dict]:
    from fovgym.rl.evaluate import evaluate
    seeds = ev.seed_list()
    done = _evaluated(out, seeds)
    if done is not None:
        return list(done["summary"])
    result = evaluate(policies, scenarios=[ev.scenario], seeds=seeds, out=out, env_id=env_id,
                      env_config=ev.env_config, figures=False, verbose=False)
    return result.rows


def run_trial_dir(study: StudyConfig, variant: str, seed: int, study_dir: Path) -> dict:
    """Train and evaluate one (variant, seed) in its trial directory; resumable at every
    step (see the module doc). Returns the trial's result (also ``trial.json``)."""
    from fovgym.rl.checkpoints import CONFIG_FILE, latest_checkpoint
    from fovgym.rl.train import train

    done = read_trial(study_dir, variant, seed)
    if done is not None:
        return done
    t0 = time.perf_counter()
    stored = Path(study_dir) / "recipes" / f"{variant}.yaml"      # the recipe the driver checked
    if stored.is_file():
        from fovgym.rl.recipe import load_recipe
        cfg = load_recipe(stored, [f"name={variant}_seed{seed}", f"seed={seed}"])
    else:
        cfg = variant_recipe(study, variant, seed)
    run = trial_dir(study_dir, variant, seed)
    resume = latest_checkpoint(run) is not None
    if not resume and (run / CONFIG_FILE).exists():
        shutil.rmtree(run)          # killed before its first checkpoint: nothing to keep
    worker = {"host": socket.gethostname(), "pid": os.getpid(), "started": time.time(), "resume": resume}
    write_json_atomic(run / WORKER_FILE, worker)     # where the trial runs now (provenance, tests)
    trained = train(cfg, run, resume=resume, command=f"fovgym study: {variant} seed {seed}")
    sets = {VALIDATION: study.evaluation.validation, **study.evaluation.sets}
    metrics = {}
    for name, ev in sets.items():
        rows = _evaluate_set([f"{variant}={run}"], ev, run / "eval" / name, cfg.env.id)
        metrics[name] = {k: v for k, v in rows[0].items() if k != "policy"}
    result = {"variant": variant, "seed": seed, "num_timesteps": trained.num_timesteps, "worker": worker,
              "resumed_from": trained.resumed_from, "train_steps_per_s": round(trained.steps_per_s, 1),
              "wall_time_s": round(time.perf_counter() - t0, 2), "metrics": metrics}
    write_json_atomic(run / TRIAL_FILE, result)
    return result


def tune_trial(config: dict, study: dict, study_dir: str, cwd: str | None = None) -> None:
    """Ray Tune function trainable: one (variant, seed) of the study; reports its metrics
    flat (``<set>/<metric>``). Runs in the driver's working directory ``cwd`` when that
    exists on the node (Tune starts trials in their own folders), so relative scenario
    paths mean what they meant to the driver."""
    from ray import tune
    if cwd is not None and Path(cwd).is_dir():
        os.chdir(cwd)
    cfg = parse_study_config(study)
    result = run_trial_dir(cfg, config["variant"], int(config["seed"]), Path(study_dir))
    flat = {f"{s}/{k}": v for s, row in result["metrics"].items() for k, v in row.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)}
    tune.report({**flat, "num_timesteps": result["num_timesteps"], "trial_wall_time_s": result["wall_time_s"]})


# ---------------------------------------------------------------------------- the study
def require_ray(what: str):
    """``import ray``, or a ConfigError saying that ``what`` needs the ``[ray]`` extra."""
    try:
        import ray
    except ImportError:
        raise ConfigError(what, "", "needs Ray: pip install 'fovgym[ray]' (in a venv of its own: ray[rllib] "
                          "pins gymnasium)") from None
    return ray


def median_seed(scores: Mapping[int, float]) -> int:
    """The seed to ship: the one whose validation score is the median of the variant's seeds
    (not the best, so the shipped policy is typical of the recipe). With an even count the
    lower of the two middle scores; ties between equal scores go to the smaller seed."""
    if not scores:
        raise ValueError("median_seed: no scores")
    ordered = sorted(scores.items(), key=lambda kv: (kv[1], kv[0]))
    return ordered[(len(ordered) - 1) // 2][0]


VALIDATION_SCORE = "success_in_view_rate"
"""The validation score of the shipped-seed pick (as ``fovgym pick``'s first key)."""


def study_status(study: StudyConfig, study_dir: Path) -> dict[str, Any]:
    """Trial status and metrics, and per variant the shipped seed (median validation score)."""
    trials, shipped = [], {}
    for variant in study.variants:
        scores = {}
        for seed in study.seeds:
            result = read_trial(study_dir, variant, seed)
            trials.append({"variant": variant, "seed": seed, "finished": result is not None,
                           **({"metrics": result["metrics"], "wall_time_s": result["wall_time_s"]} if result else {})})
            if result is not None:
                scores[seed] = float(result["metrics"][VALIDATION][VALIDATION_SCORE])
        if scores:
            seed = median_seed(scores)
            shipped[variant] = {"seed": seed, "validation_score": scores[seed], "scores": scores,
                                "rule": f"median {VALIDATION} {VALIDATION_SCORE} over seeds (lower middle "
                                        "for an even count), not the best"}
    return {"name": study.name, "trials": trials, "finished": sum(t["finished"] for t in trials),
            "total": len(trials), "shipped": shipped}


def evaluate_baselines(study: StudyConfig, study_dir: Path) -> None:
    """The planners on every reported set, once per study (skipped when stored)."""
    if not study.evaluation.baselines:
        return
    env_id = variant_recipe(study, next(iter(study.variants))).env.id
    for name, ev in study.evaluation.sets.items():
        _evaluate_set(list(study.evaluation.baselines), ev, Path(study_dir) / "baselines" / name, env_id)


def _prepare(study: StudyConfig, study_dir: Path) -> None:
    """Write study.yaml and each variant's recipe; checks every variant's recipe first."""
    recipes = {v: variant_recipe(study, v) for v in study.variants}      # ConfigError before any trial
    write_text_atomic(study_dir / STUDY_FILE, yaml.safe_dump(study.to_dict(), sort_keys=False))
    for variant, cfg in recipes.items():
        write_text_atomic(study_dir / "recipes" / f"{variant}.yaml", yaml.safe_dump(cfg.to_dict(), sort_keys=False))


@dataclass
class StudyResult:
    """What :func:`run_study` did: the study directory, status and wall time, s."""

    study_dir: Path
    status: dict
    wall_time_s: float
    ray_init_s: float
    errors: list = field(default_factory=list)


def run_study(study: StudyConfig | None, study_dir: "str | Path | None" = None, resume: bool = False,
              address: str | None = None, num_cpus: int | None = None, verbose: int = 1) -> StudyResult:
    """Run (or, with ``resume``, restore) a study on Ray Tune; see the module doc.

    Args:
        study: the config (None with ``resume``: the study directory's own).
        study_dir: where the study lives (default ``runs/study/<name>``).
        resume: restore the Tune experiment in ``study_dir`` (errored trials are retried).
        address: Ray cluster address (``HEAD:6379`` or ``auto``); None starts a local instance.
        num_cpus: CPUs of a local instance (None: Ray's default, all cores).
        verbose: Tune's verbosity (0-3).

    Raises:
        FileExistsError: a fresh study into a directory that already holds one.
        ConfigError: with ``resume``, a missing study directory or study.yaml.
    """
    ray = require_ray("fovgym study")
    from ray import tune

    if resume:
        if study_dir is None:
            raise ConfigError("study", "--resume", "give the study directory to resume")
        stored = read_study_dir(study_dir)
        study = study if study is not None else stored
    if study is None:
        raise ConfigError("study", "--config", "no study config")
    study_dir = Path(study_dir if study_dir is not None else DEFAULT_STUDIES / study.name).resolve()
    experiment = study_dir / TUNE_NAME
    if not resume and (study_dir / STUDY_FILE).exists():
        raise FileExistsError(f"{study_dir} already holds a study; pass --resume {study_dir} or another --study-dir")
    study_dir.mkdir(parents=True, exist_ok=True)
    if not resume:
        _prepare(study, study_dir)

    t0 = time.perf_counter()
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": verbose > 1}
        if address is not None:
            kwargs["address"] = address
        elif num_cpus is not None:
            kwargs["num_cpus"] = num_cpus
        ray.init(**kwargs)
    ray_init_s = time.perf_counter() - t0
    try:
        trainable = tune.with_resources(
            tune.with_parameters(tune_trial, study=study.to_dict(), study_dir=str(study_dir), cwd=os.getcwd()),
            {"cpu": study.cpus_per_trial})
        if resume and tune.Tuner.can_restore(str(experiment)):
            tuner = tune.Tuner.restore(str(experiment), trainable, resume_unfinished=True, resume_errored=True)
        else:
            tuner = tune.Tuner(
                trainable,
                param_space={"variant": tune.grid_search(list(study.variants)),
                             "seed": tune.grid_search(list(study.seeds))},
                tune_config=tune.TuneConfig(max_concurrent_trials=study.max_concurrent or None),
                run_config=tune.RunConfig(name=TUNE_NAME, storage_path=str(study_dir), verbose=verbose,
                                          failure_config=tune.FailureConfig(max_failures=study.max_failures)))
        grid = tuner.fit()
        errors = [str(r.error) for r in grid if r.error is not None]
        evaluate_baselines(study, study_dir)
    finally:
        if started_here:
            ray.shutdown()
    status = study_status(study, study_dir)
    status["wall_time_s"] = round(time.perf_counter() - t0, 2)
    status["ray_init_s"] = round(ray_init_s, 2)
    status["errors"] = errors
    write_json_atomic(study_dir / "study.json", status)
    return StudyResult(study_dir, status, time.perf_counter() - t0, ray_init_s, errors)


__all__ = ["EvalSet", "EvaluationSettings", "ReportSettings", "StudyConfig", "StudyResult", "evaluate_baselines",
           "load_study", "median_seed", "parse_study_config", "read_baseline", "read_study_dir", "read_trial",
           "run_study", "run_trial_dir", "study_status", "trial_dir", "tune_trial", "variant_recipe"]
