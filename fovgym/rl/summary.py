"""Per-policy summaries of evaluation episodes: the rows of ``summary.json``/``.csv`` and
their Markdown table.

Steps with a feature point behind the camera (:data:`fovgym.rl.episode.BEHIND_CAMERA_PX`)
are counted apart (``behind_camera_steps``) and never shown as a pixel margin:
``min_margin_px`` is the smallest margin over the other steps.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from fovgym.core.atomic_files import write_json_atomic, write_text_atomic

if TYPE_CHECKING:
    from fovgym.rl.episode import Episode

EVAL_SUMMARY = "summary.json"
"""The evaluation's rows, meta and episodes, in its output folder."""
SUMMARY_COLUMNS = ("policy", "display_name", "episodes", "success_rate", "success_in_view_rate", "collision_rate",
                   "mean_path_length_m", "spl", "spl_in_view", "in_view_fraction", "min_margin_px",
                   "behind_camera_steps", "mean_cost", "mean_time_to_goal_s", "mean_return", "time_limit_rate",
                   "replaced_share")
"""The keys of a summary row (``summary.csv``'s columns, ``summary.json``'s rows)."""
HEADINGS: dict[str, str] = {
    "policy": "policy", "episodes": "episodes", "success_rate": "success",
    "success_in_view_rate": "success, all in view", "collision_rate": "collision", "mean_path_length_m": "path m",
    "spl": "SPL", "spl_in_view": "SPL, all in view", "in_view_fraction": "steps all in view",
    "min_margin_px": "min margin px", "mean_cost": "cost/ep",
    "mean_time_to_goal_s": "time to goal s", "mean_return": "return", "time_limit_rate": "time limit",
    "replaced_share": "actions replaced",
}
"""The heading of each summary-row key in every table: the command line's, ``summary.md``,
the study report's and the docs' (``summary.json`` carries it as ``columns``)."""


def _mean(values: Sequence[float]) -> float:
    vals = [v for v in values if math.isfinite(v)]
    return float(np.mean(vals)) if vals else float("nan")


def summarise(episodes: Sequence[Episode], display_names: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """One row per policy (in the order first seen), see :data:`SUMMARY_COLUMNS`;
    ``display_names`` {policy label: name shown in tables and figures} (default: the label)."""
    rows = []
    for label in dict.fromkeys(e.policy for e in episodes):
        eps = [e for e in episodes if e.policy == label]
        total_steps = sum(e.steps for e in eps)
        in_view = sum(e.in_view_fraction * e.steps for e in eps if e.steps) / total_steps if total_steps else math.nan
        rows.append({
            "policy": label, "display_name": (display_names or {}).get(label, label), "episodes": len(eps),
            "success_rate": _mean([float(e.success) for e in eps]),
            "success_in_view_rate": _mean([float(e.success and e.cost == 0) for e in eps]),
            "collision_rate": _mean([float(e.collision) for e in eps]),
            "mean_path_length_m": _mean([e.path_length for e in eps]),
            "spl": _mean([e.spl if math.isfinite(e.spl) else 0.0 for e in eps]
                         if any(math.isfinite(e.reference_length) for e in eps) else []),
            "spl_in_view": _mean([e.spl if math.isfinite(e.spl) and e.cost == 0 else 0.0 for e in eps]
                                 if any(math.isfinite(e.reference_length) for e in eps) else []),
            "in_view_fraction": in_view,
            "min_margin_px": min((e.min_margin for e in eps if math.isfinite(e.min_margin)), default=math.nan),
            "behind_camera_steps": sum(e.behind_camera_steps for e in eps),
            "mean_cost": _mean([e.cost for e in eps]),
            "mean_time_to_goal_s": _mean([e.time_to_goal for e in eps]),
            "mean_return": _mean([e.ret for e in eps]),
            "time_limit_rate": _mean([float(e.time_limit) for e in eps]),
            "replaced_share": _replaced_share(eps),
        })
    return rows


def _replaced_share(eps: Sequence[Episode]) -> float:
    """Share of the steps whose action the RNA shield replaced (nan without a shield)."""
    shielded = [e for e in eps if e.replaced_actions is not None]
    steps = sum(e.steps for e in shielded)
    return sum(e.replaced_actions for e in shielded) / steps if shielded and steps else math.nan


def margin_cell(row: Mapping[str, Any]) -> str:
    """The smallest margin of a summary row as table text: px, and the steps with a point
    behind the camera (whose margins are not pixel distances) named apart."""
    value, behind = row["min_margin_px"], row.get("behind_camera_steps", 0)
    text = "n/a" if not math.isfinite(value) else f"{value:.1f}"
    if behind:
        note = f"{behind} step{'s' if behind != 1 else ''} behind camera"
        text = f"{text}; {note}" if math.isfinite(value) else note
    return text


def policy_cell(label: str, display_name: str | None = None) -> str:
    """How a policy is named in tables and figures: ``display name (label)``, or the label
    alone when it has no display name of its own (the planners)."""
    return label if not display_name or display_name == label else f"{display_name} ({label})"


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a Markdown table (headings :data:`HEADINGS`)."""
    head = "| " + " | ".join(HEADINGS.values()) + " |"
    lines = [head, "|" + "---|" * len(HEADINGS)]
    for r in rows:
        def f(key: str, fmt: str, row: Mapping[str, Any] = r) -> str:
            value = row[key]
            return "n/a" if isinstance(value, float) and not math.isfinite(value) else format(value, fmt)
        name = policy_cell(r["policy"], r.get("display_name"))
        lines.append(f"| {name} | {r['episodes']} | {f('success_rate', '.0%')} "
                     f"| {f('success_in_view_rate', '.0%')} "
                     f"| {f('collision_rate', '.0%')} "
                     f"| {f('mean_path_length_m', '.2f')} | {f('spl', '.2f')} | {f('spl_in_view', '.2f')} "
                     f"| {f('in_view_fraction', '.1%')} "
                     f"| {margin_cell(r)} | {f('mean_cost', '.1f')} | {f('mean_time_to_goal_s', '.1f')} "
                     f"| {f('mean_return', '.1f')} | {f('time_limit_rate', '.0%')} "
                     f"| {f('replaced_share', '.1%')} |")
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, rows: Sequence[Mapping[str, Any]], episodes: Sequence[Episode],
                  meta: Mapping[str, Any]) -> dict[str, Path]:
    """summary.csv, summary.json and summary.md in ``out`` (atomically)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(SUMMARY_COLUMNS))
    writer.writeheader()
    writer.writerows(rows)
    paths = {"csv": out / "summary.csv", "json": out / EVAL_SUMMARY, "md": out / "summary.md"}
    write_text_atomic(paths["csv"], buffer.getvalue())
    payload = {"meta": dict(meta), "columns": HEADINGS, "summary": list(rows),
               "episodes": [e.record() for e in episodes]}
    write_json_atomic(paths["json"], payload)
    write_text_atomic(paths["md"], markdown_table(rows))
    return paths

