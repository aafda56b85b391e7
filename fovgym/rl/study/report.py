"""The report of a study: ``fovgym report STUDY_DIR``.

Per variant and per evaluation set, over the variant's finished training seeds (runs): the
mean and the interquartile mean (IQM) of the success rate, the rate of successes with every
point in view at every step, the fraction of steps with every point in view and SPL, each
with a 95% stratified bootstrap confidence interval over runs; the same aggregated over all
reported sets (a run's score on each set is one task: the bootstrap resamples runs within
each set); the mean episode cost (``mean_cost``, the constraint of PPO-Lagrangian) the same
way, in a table of its own. The probability of improvement P(A > B) for each named pair (e.g. the RNA
channel against its ablation), per set and over all sets, with its interval. A
performance-profile figure (fraction of run-set scores above each threshold, with a
bootstrap band; the planners, one deterministic run each, dashed). Computed with scipy
(:mod:`fovgym.rl.study.intervals`), not rliable (it does not import with numpy 2).

Writes ``STUDY_DIR/report/report.json``, ``report.md`` and ``profile.png`` (atomically).
Needs no Ray: only the trials' ``trial.json`` and the planners' ``baselines/``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from fovgym.core.atomic_files import write_json_atomic, write_text_atomic
from fovgym.rl.study import intervals
from fovgym.rl.study.config import StudyConfig
from fovgym.rl.study.results import read_baseline, read_study_dir, read_trial, study_status
from fovgym.rl.summary import HEADINGS

METRICS: dict[str, str] = {key: HEADINGS[key] for key in ("success_rate", "success_in_view_rate", "in_view_fraction",
                                                           "spl")}
"""Reported metrics (summary-row keys) and their table headings (the evaluation's); all in [0, 1]."""
COST_METRIC = "mean_cost"
"""The mean episode cost (steps with a point out of view per episode; the constraint of
PPO-Lagrangian): reported with its interval in a table of its own, not in the profiles."""
ALL_SETS = "all sets"


def run_scores(study: StudyConfig, study_dir: Path, variant: str) -> tuple[list[int], dict[str, np.ndarray]]:
    """The finished seeds of ``variant`` and per metric its ``(runs, sets)`` score matrix
    (columns in the order of ``study.evaluation.sets``)."""
    seeds, rows = [], []
    for seed in study.seeds:
        result = read_trial(study_dir, variant, seed)
        if result is None:
            continue
        seeds.append(seed)
        rows.append(result["metrics"])
    sets = list(study.evaluation.sets)
    scores = {m: np.array([[_score(r[s].get(m)) for s in sets] for r in rows],
                          dtype=float).reshape(len(rows), len(sets))
              for m in (*METRICS, COST_METRIC)}
    return seeds, scores


def _score(value: Any) -> float:
    """A metric as a score: missing or non-finite (e.g. SPL without a reference) counts 0."""
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else 0.0


@dataclass
class Report:
    """The computed report (also ``report.json``) and where it was written."""

    data: dict
    markdown: str
    outputs: dict[str, Path]


def _estimates(m: np.ndarray, confidence: float, resamples: int) -> dict[str, dict[str, float]]:
    return {agg: intervals.aggregate_estimate(m, agg, confidence, resamples).as_dict() for agg in ("mean", "iqm")}


def compute(study: StudyConfig, study_dir: Path) -> dict[str, Any]:
    """Every number of the report as a plain dict (see the module doc)."""
    conf, reps = study.report.confidence, study.report.resamples
    sets = list(study.evaluation.sets)
    variants: dict[str, Any] = {}
    matrices: dict[str, dict[str, np.ndarray]] = {}
    for variant in study.variants:
        seeds, scores = run_scores(study, study_dir, variant)
        matrices[variant] = scores
        entry: dict[str, Any] = {"seeds": seeds, "runs": len(seeds), "sets": {}}
        if seeds:
            for j, name in enumerate(sets + [ALL_SETS]):
                cols = slice(None) if name == ALL_SETS else slice(j, j + 1)
                entry["sets"][name] = {m: {**_estimates(scores[m][:, cols], conf, reps),
                                           "scores": scores[m][:, cols].ravel().tolist()}
                                       for m in (*METRICS, COST_METRIC)}
        variants[variant] = entry
    baselines: dict[str, dict[str, dict[str, float]]] = {}
    for name in sets:
        rows = read_baseline(study_dir, name) or {}
        for planner, row in rows.items():
            baselines.setdefault(planner, {})[name] = {m: _score(row.get(m)) for m in (*METRICS, COST_METRIC)}
    comparisons = []
    for a, b in study.report.comparisons:
        ma, mb = matrices.get(a), matrices.get(b)
        if ma is None or mb is None or not len(ma["spl"]) or not len(mb["spl"]):
            comparisons.append({"pair": [a, b], "missing": True})
            continue
        per = {}
        for j, name in enumerate(sets + [ALL_SETS]):
            cols = slice(None) if name == ALL_SETS else slice(j, j + 1)
            per[name] = {m: intervals.probability_of_improvement(ma[m][:, cols], mb[m][:, cols], conf, reps).as_dict()
                         for m in METRICS}
        comparisons.append({"pair": [a, b], "sets": per})
    return {"study": study.name, "sets": sets, "metrics": METRICS, "confidence": conf, "resamples": reps,
            "method": "scipy.stats.bootstrap (percentile, stratified over runs within each set), "
                      "scipy.stats.trim_mean(x, 0.25) for the IQM; rliable not used (no numpy 2 support)",
            "variants": variants, "baselines": baselines, "comparisons": comparisons,
            "shipped": study_status(study, study_dir)["shipped"]}


def _cell(est: Mapping[str, float], metric: str) -> str:
    if metric in ("spl", COST_METRIC):
        return f"{est['value']:.2f} [{est['low']:.2f}, {est['high']:.2f}]"
    return f"{est['value']:.1%} [{est['low']:.1%}, {est['high']:.1%}]"


def _plain_cell(value: float, metric: str) -> str:
    return f"{value:.2f}" if metric in ("spl", COST_METRIC) else f"{value:.1%}"


def markdown(data: Mapping[str, Any]) -> str:
    """The report's tables (per set, then over all sets) and the comparisons, as Markdown."""
    pct = f"{data['confidence']:.0%}"
    lines = [f"# Study {data['study']}", "",
             f"Per variant over its training seeds: mean and IQM with {pct} stratified bootstrap CIs "
             f"({data['resamples']} resamples; {data['method']}). Planners: one deterministic run.", ""]
    heads = [f"{label} {agg}" for label in METRICS.values() for agg in ("mean", "IQM")]
    for name in [*data["sets"], ALL_SETS]:
        lines += [f"## {name}", "", "| policy | runs | " + " | ".join(heads) + " |",
                  "|" + "---|" * (2 + len(heads))]
        for variant, entry in data["variants"].items():
            if name not in entry["sets"]:
                lines.append(f"| {variant} | 0 | " + " | ".join(["n/a"] * len(heads)) + " |")
                continue
            cells = [_cell(entry["sets"][name][m][agg], m) for m in METRICS for agg in ("mean", "iqm")]
            lines.append(f"| {variant} | {entry['runs']} | " + " | ".join(cells) + " |")
        for planner, per_set in data["baselines"].items():
            if name == ALL_SETS:
                values = {m: float(np.mean([per_set[s][m] for s in per_set])) for m in METRICS}
            elif name in per_set:
                values = per_set[name]
            else:
                continue
            cells = [_plain_cell(values[m], m) for m in METRICS for _ in ("mean", "iqm")]
            lines.append(f"| {planner} | 1 | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _cost_table(data)
    for comp in data["comparisons"]:
        a, b = comp["pair"]
        lines += [f"## P({a} > {b})", ""]
        if comp.get("missing"):
            lines += ["not computed: a variant has no finished run", ""]
            continue
        lines += ["| set | " + " | ".join(METRICS.values()) + " |", "|" + "---|" * (1 + len(METRICS))]
        for name, per in comp["sets"].items():
            lines.append(f"| {name} | " + " | ".join(
                f"{per[m]['value']:.2f} [{per[m]['low']:.2f}, {per[m]['high']:.2f}]" for m in METRICS) + " |")
        lines.append("")
    if data["shipped"]:
        lines += ["## Shipped seed", "",
                  "Per variant the seed whose validation score is the median (not the best):", ""]
        for variant, pick in data["shipped"].items():
            lines.append(f"- {variant}: seed {pick['seed']} (validation {pick['validation_score']:.1%}; "
                         f"all: {', '.join(f'{k}: {v:.1%}' for k, v in pick['scores'].items())})")
        lines.append("")
    return "\n".join(lines)


def _cost_table(data: Mapping[str, Any]) -> list[str]:
    """Markdown lines: the mean episode cost per set (mean and IQM over runs with CIs)."""
    sets = [*data["sets"], ALL_SETS]
    lines = [f"## {HEADINGS[COST_METRIC]} (steps with a point out of view per episode)", "",
             "| policy | runs | " + " | ".join(f"{name} mean | {name} IQM" for name in sets) + " |",
             "|" + "---|" * (2 + 2 * len(sets))]
    for variant, entry in data["variants"].items():
        if not all(COST_METRIC in entry["sets"].get(name, {}) for name in sets):
            continue
        cells = [_cell(entry["sets"][name][COST_METRIC][agg], COST_METRIC) for name in sets for agg in ("mean", "iqm")]
        lines.append(f"| {variant} | {entry['runs']} | " + " | ".join(cells) + " |")
    for planner, per_set in data["baselines"].items():
        values = [float(np.mean([per_set[s][COST_METRIC] for s in per_set])) if name == ALL_SETS
                  else per_set.get(name, {}).get(COST_METRIC, math.nan) for name in sets]
        lines.append(f"| {planner} | 1 | " + " | ".join(_plain_cell(v, COST_METRIC) if math.isfinite(v) else "n/a"
                                                     for v in values for _ in ("mean", "iqm")) + " |")
    return lines + [""]


def profile_figure(data: Mapping[str, Any], path: Path, taus: np.ndarray | None = None) -> Path:
    """Performance profiles: per metric, the fraction of (run, set) scores above each
    threshold, with the bootstrap band; planners dashed."""
    from fovgym.figures.region_maps import plt, policy_colour, save_figure  # matplotlib: only for the figure

    taus = np.linspace(0.0, 1.0, 101) if taus is None else taus
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.0 * len(METRICS), 3.4), sharey=True)
    for ax, (metric, label) in zip(np.atleast_1d(axes), METRICS.items()):
        for variant, entry in data["variants"].items():
            if ALL_SETS not in entry["sets"]:
                continue
            n = entry["runs"]
            m = np.array(entry["sets"][ALL_SETS][metric]["scores"]).reshape(n, -1)
            colour = policy_colour(variant)
            ax.plot(taus, intervals.performance_profile(m, taus), color=colour, label=f"{variant} ({n} runs)")
            low, high = intervals.performance_profile_band(m, taus, data["confidence"], min(data["resamples"], 500))
            ax.fill_between(taus, low, high, color=colour, alpha=0.2, linewidth=0)
        for planner, per_set in data["baselines"].items():
            m = np.array([[per_set[s][metric] for s in per_set]])
            ax.plot(taus, intervals.performance_profile(m, taus), "--", color=policy_colour(planner), label=planner)
        ax.set_xlabel(f"{label} threshold (fraction)")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("fraction of run-set scores > threshold")
    handles, labels = np.atleast_1d(axes)[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7, frameon=False)
    fig.suptitle(f"{data['study']}: performance profiles over {', '.join(data['sets'])}", fontsize=9)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return save_figure(fig, path)


def make_report(study_dir: "str | Path", figure: bool = True) -> Report:
    """Compute and write the report of the study in ``study_dir`` (see the module doc).

    Raises:
        ConfigError: no such study directory, or no ``study.yaml`` in it.
    """
    study_dir = Path(study_dir)
    study = read_study_dir(study_dir)
    data = compute(study, study_dir)
    text = markdown(data)
    out = study_dir / "report"
    outputs = {"json": write_json_atomic(out / "report.json", data), "md": write_text_atomic(out / "report.md", text)}
    if figure and any(e["runs"] for e in data["variants"].values()):
        outputs["profile"] = profile_figure(data, out / "profile.png")
    return Report(data, text, outputs)


__all__ = ["ALL_SETS", "METRICS", "Report", "compute", "make_report", "markdown", "profile_figure", "run_scores"]
