"""The agents table of docs/agents.md from ``fovgym eval`` outputs (summary.json of each
evaluation folder): success, success with all in view, steps all in view, smallest margin,
steps out of view (all episodes), cost per episode, SPL, time to goal, per policy.

    python scripts/agents_table.py EVAL_DIR [EVAL_DIR ...] --out docs/agents_table.md
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from fovgym.core.atomic_files import write_text_atomic
from fovgym.rl.summary import HEADINGS, margin_cell, policy_cell


def table(rows: list[dict]) -> str:
    """Markdown table of the summary rows."""
    def f(r: dict, key: str, fmt: str) -> str:
        v = r.get(key, float("nan"))
        return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)
    h = HEADINGS
    lines = [f"| policy | {h['success_rate']} | {h['success_in_view_rate']} | {h['in_view_fraction']} "
             f"| steps out of view | {h['min_margin_px']} | {h['mean_cost']} | {h['spl']} "
             f"| {h['mean_time_to_goal_s']} |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {policy_cell(r['policy'], r.get('display_name'))} | {f(r, 'success_rate', '.0%')} "
                     f"| {f(r, 'success_in_view_rate', '.0%')} "
                     f"| {f(r, 'in_view_fraction', '.1%')} | {round(r['mean_cost'] * r['episodes'])} "
                     f"| {margin_cell(r)} | {f(r, 'mean_cost', '.2f')} "
                     f"| {f(r, 'spl', '.2f')} | {f(r, 'mean_time_to_goal_s', '.1f')} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("evals", nargs="+", type=Path)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    parts = []
    for folder in args.evals:
        data = json.loads((folder / "summary.json").read_text())
        parts.append(f"### {folder.name}\n\n" + table(data["summary"]))
    write_text_atomic(args.out, "\n".join(parts))
    print("\n".join(parts))


if __name__ == "__main__":
    main()
