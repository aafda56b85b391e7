"""Studies: a grid of recipe variants x training seeds, each a full fovgym training run,
run as Ray Tune trials (``fovgym study --config study``; the shipped ``configs/study.yaml``).

A trial trains one (variant, seed) with :func:`fovgym.rl.train.train` (its checkpoints,
resume and ``summary.json``), then evaluates the final model with
:func:`fovgym.rl.evaluate.evaluate` on the study's validation set and on each evaluation
set (test seeds, unseen layouts, ``paper_sim``, ...). Ray is imported only to run a study;
reading a study's config or results (:mod:`fovgym.rl.study.report`) needs no Ray.

Study directory (``--study-dir``, default ``runs/study/<name>``): :mod:`fovgym.rl.study.results`.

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
from typing import Sequence

import yaml

from fovgym.core.atomic_files import write_json_atomic, write_text_atomic
from fovgym.core.errors import ConfigError
from fovgym.rl.checkpoints import latest_checkpoint
from fovgym.rl.evaluate import evaluate
from fovgym.rl.ray_session import ray_session, require_ray
from fovgym.rl.recipe import load_recipe
from fovgym.rl.runs import CONFIG_FILE
from fovgym.rl.study.config import VALIDATION, EvalSet, StudyConfig, parse_study_config, variant_recipe
from fovgym.rl.study.results import (
    DEFAULT_STUDIES,
    STATUS_FILE,
    STUDY_FILE,
    TRIAL_FILE,
    TUNE_NAME,
    WORKER_FILE,
    baseline_dir,
    read_study_dir,
    read_trial,
    recipe_path,
    study_status,
    trial_dir,
    trial_eval_dir,
)
from fovgym.rl.summary import EVAL_SUMMARY
from fovgym.rl.train import train

RAY_COMMAND = "fovgym study"


# ---------------------------------------------------------------------------- one trial
def _evaluated(out: Path, seeds: Sequence[int]) -> dict | None:
    """The stored evaluation in ``out`` if it covers ``seeds``, else None."""
    try:
        data = json.loads((out / EVAL_SUMMARY).read_text())
    except (OSError, ValueError):
        return None
    return data if data.get("meta", {}).get("seeds") == list(seeds) else None


def _evaluate_set(policies: Sequence[str], ev: EvalSet, out: Path, env_id: str) -> list[dict]:
    seeds = ev.seed_list()
    done = _evaluated(out, seeds)
    if done is not None:
        return list(done["summary"])
    result = evaluate(policies, scenarios=[ev.scenario], seeds=seeds, out=out, env_id=env_id,
                      env_config=ev.env_config, figures=False, verbose=False)
    return result.rows


def run_trial_dir(study: StudyConfig, variant: str, seed: int, study_dir: Path, node: str | None = None) -> dict:
    """Train and evaluate one (variant, seed) in its trial directory; resumable at every
    step (see the module doc). ``node``: the Ray node id it runs on (recorded in
    ``worker.json``, with the host and process id). Returns the trial's result (also
    ``trial.json``)."""
    done = read_trial(study_dir, variant, seed)
    if done is not None:
        return done
    t0 = time.perf_counter()
    stored = recipe_path(study_dir, variant)      # the recipe the driver checked
    if stored.is_file():
        cfg = load_recipe(stored, [f"name={variant}_seed{seed}", f"seed={seed}"])
    else:
        cfg = variant_recipe(study, variant, seed)
    run = trial_dir(study_dir, variant, seed)
    resume = latest_checkpoint(run) is not None
    if not resume and (run / CONFIG_FILE).exists():
        shutil.rmtree(run)          # killed before its first checkpoint: nothing to keep
    worker = {"host": socket.gethostname(), "node": node, "pid": os.getpid(), "started": time.time(),
              "resume": resume}
    write_json_atomic(run / WORKER_FILE, worker)     # where the trial runs now (provenance, tests)
    # no quality check: the trial is measured on the whole validation set below
    trained = train(cfg, run, resume=resume, command=f"fovgym study: {variant} seed {seed}", quality_episodes=0)
    sets = {VALIDATION: study.evaluation.validation, **study.evaluation.sets}
    metrics = {}
    for name, ev in sets.items():
        rows = _evaluate_set([f"{variant}={run}"], ev, trial_eval_dir(run, name), cfg.env.id)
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
    import ray  # Ray (the [ray] extra): only inside a Tune trial
    from ray import tune
    if cwd is not None and Path(cwd).is_dir():
        os.chdir(cwd)
    cfg = parse_study_config(study)
    node = ray.get_runtime_context().get_node_id()
    result = run_trial_dir(cfg, config["variant"], int(config["seed"]), Path(study_dir), node=node)
    flat = {f"{s}/{k}": v for s, row in result["metrics"].items() for k, v in row.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)}
    tune.report({**flat, "num_timesteps": result["num_timesteps"], "trial_wall_time_s": result["wall_time_s"]})


# ---------------------------------------------------------------------------- the study
def evaluate_baselines(study: StudyConfig, study_dir: Path) -> None:
    """The planners on every reported set, once per study (skipped when stored)."""
    if not study.evaluation.baselines:
        return
    env_id = variant_recipe(study, next(iter(study.variants))).env.id
    for name, ev in study.evaluation.sets.items():
        _evaluate_set(list(study.evaluation.baselines), ev, baseline_dir(study_dir, name), env_id)


def _prepare(study: StudyConfig, study_dir: Path) -> None:
    """Write study.yaml and each variant's recipe; checks every variant's recipe first."""
    recipes = {v: variant_recipe(study, v) for v in study.variants}      # ConfigError before any trial
    write_text_atomic(study_dir / STUDY_FILE, yaml.safe_dump(study.to_dict(), sort_keys=False))
    for variant, cfg in recipes.items():
        write_text_atomic(recipe_path(study_dir, variant), yaml.safe_dump(cfg.to_dict(), sort_keys=False))


def _check_stored_recipes(study: StudyConfig, study_dir: Path) -> None:
    """Read each variant's recipe frozen at the study's start with this fovgym, before Ray
    starts: a key a later fovgym renamed fails here, named, and not inside every trial."""
    for variant in study.variants:
        path = recipe_path(study_dir, variant)
        if not path.is_file():
            continue
        try:
            load_recipe(path)
        except ConfigError as err:
            raise ConfigError(err.source, err.key, f"{err.problem} (this recipe was frozen when the study started; "
                              "this fovgym reads it differently: edit the key in the file, or start a new "
                              "study)") from err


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
        ConfigError: with ``resume``, a missing study directory or study.yaml, or a stored recipe
            this fovgym cannot read.
    """
    if resume:
        if study_dir is None:
            raise ConfigError("study", "--resume", "give the study directory to resume")
        stored = read_study_dir(study_dir)
        study = study if study is not None else stored
    if study is None:
        raise ConfigError("study", "--config", "no study config")
    study_dir = Path(study_dir if study_dir is not None else DEFAULT_STUDIES / study.name).resolve()
    experiment = study_dir / TUNE_NAME
    if resume:
        _check_stored_recipes(study, study_dir)
    require_ray(RAY_COMMAND)
    from ray import tune  # Ray (the [ray] extra): only to run a study

    if not resume and (study_dir / STUDY_FILE).exists():
        raise FileExistsError(f"{study_dir} already holds a study; pass --resume {study_dir} or another --study-dir")
    study_dir.mkdir(parents=True, exist_ok=True)
    if not resume:
        _prepare(study, study_dir)

    t0 = time.perf_counter()
    with ray_session(RAY_COMMAND, address, num_cpus, log_to_driver=verbose > 1) as session:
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
    status = study_status(study, study_dir)
    status["wall_time_s"] = round(time.perf_counter() - t0, 2)
    status["ray_init_s"] = round(session.init_s, 2)
    status["errors"] = errors
    write_json_atomic(study_dir / STATUS_FILE, status)
    return StudyResult(study_dir, status, time.perf_counter() - t0, session.init_s, errors)

