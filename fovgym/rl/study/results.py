"""A study directory's layout and what its trials left there (read without Ray)::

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
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from fovgym.core.errors import ConfigError
from fovgym.rl.study.config import VALIDATION, StudyConfig, load_study
from fovgym.rl.summary import EVAL_SUMMARY
from fovgym.rl.validation import SEED_RULE, VALIDATION_SCORE, median_seed

DEFAULT_STUDIES = Path("runs") / "study"
STUDY_FILE = "study.yaml"
STATUS_FILE = "study.json"
TRIAL_FILE = "trial.json"
WORKER_FILE = "worker.json"
TUNE_NAME = "tune"


def trial_dir(study_dir: Path, variant: str, seed: int) -> Path:
    """The run directory of the trial (``variant``, training ``seed``)."""
    return Path(study_dir) / "trials" / variant / f"seed_{seed}"


def trial_eval_dir(run_dir: Path, set_name: str) -> Path:
    """Where a trial's final model is evaluated on the set ``set_name``."""
    return Path(run_dir) / "eval" / set_name


def baseline_dir(study_dir: Path, set_name: str) -> Path:
    """Where the planners are evaluated on the set ``set_name``."""
    return Path(study_dir) / "baselines" / set_name


def recipe_path(study_dir: Path, variant: str) -> Path:
    """The full training config of ``variant`` (without the seed) the driver checked."""
    return Path(study_dir) / "recipes" / f"{variant}.yaml"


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
    path = baseline_dir(study_dir, set_name) / EVAL_SUMMARY
    try:
        return {row["policy"]: row for row in json.loads(path.read_text())["summary"]}
    except (OSError, ValueError, KeyError):
        return None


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
                                "rule": SEED_RULE.format(set_name=VALIDATION)}
    return {"name": study.name, "trials": trials, "finished": sum(t["finished"] for t in trials),
            "total": len(trials), "shipped": shipped}
