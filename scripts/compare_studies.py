"""Study variants side by side: for each held-out set, every variant of the given study
directories (their ``fovgym report`` output, ``report/report.json``) with its mean over
training seeds and interval, plus the mean collision rate of its trials; then, per scene,
each variant's success with every point in view. Prints markdown (docs/imitation.md's BC
start tables come from it).

    python scripts/compare_studies.py runs/study_v2:ppo_random_v2 runs/study_bc_start_v2 \\
        --sets test unseen
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def _interval(metric: dict, percent: bool = True) -> str:
    m = metric["mean"]
    if percent:
        return f"{100 * m['value']:.1f}% [{100 * m['low']:.1f}, {100 * m['high']:.1f}]"
    return f"{m['value']:.2f} [{m['low']:.2f}, {m['high']:.2f}]"


def _collisions(study: Path, variant: str, seeds: list[int], name: str) -> float:
    rates = []
    for seed in seeds:
        trial = json.loads((study / "trials" / variant / f"seed_{seed}" / "trial.json").read_text())
        rates.append(trial["metrics"][name]["collision_rate"])
    return sum(rates) / len(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("studies", nargs="+", help="STUDY_DIR or STUDY_DIR:VARIANT[,VARIANT...]")
    parser.add_argument("--sets", nargs="+", default=["test", "unseen"], help="sets of the first table")
    args = parser.parse_args()
    rows = []                  # (study dir, report, variant)
    for item in args.studies:
        folder, _, names = item.partition(":")
        report = json.loads((Path(folder) / "report" / "report.json").read_text())
        for variant in (names.split(",") if names else report["variants"]):
            rows.append((Path(folder), report, variant))
    print("| set | variant (study) | runs | success | success, all in view | collisions | steps all in view | SPL |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.sets:
        for folder, report, variant in rows:
            v = report["variants"][variant]
            m = v["sets"][name]
            collisions = 100 * _collisions(folder, variant, v["seeds"], name)
            print(f"| {name} | {variant} ({folder.name}) | {len(v['seeds'])} | {_interval(m['success_rate'])} | "
                  f"{_interval(m['success_in_view_rate'])} | {collisions:.0f}% | "
                  f"{_interval(m['in_view_fraction'])} | {_interval(m['spl'], percent=False)} |")
    scenes = [s for s in rows[0][1]["sets"] if s not in ("validation", "test", "unseen", *args.sets)]
    print()
    print("| scene | " + " | ".join(f"{variant} ({folder.name})" for folder, _, variant in rows) + " |")
    print("|---|" + "---|" * len(rows))
    for scene in scenes:
        cells = []
        for _, report, variant in rows:
            scores = report["variants"][variant]["sets"][scene]["success_in_view_rate"]["scores"]
            cells.append(f"{100 * sum(scores) / len(scores):.0f}% ({', '.join(f'{100 * x:.0f}' for x in scores)})")
        print(f"| {scene} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
