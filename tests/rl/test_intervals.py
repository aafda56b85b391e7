"""Interval estimates (fovgym.rl.study.intervals) and the study report
(fovgym.rl.study.report) against hand computations. scipy only: no Ray, so these run
everywhere; ``fovgym report`` loads neither PyBullet nor torch nor Ray."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from fovgym.cli import main
from fovgym.core.errors import ConfigError
from fovgym.rl.study import intervals, report
from fovgym.rl.study.config import VALIDATION, load_study, parse_study_config
from fovgym.rl.study.results import TRIAL_FILE, read_study_dir, trial_dir
from fovgym.rl.validation import median_seed

REPO = Path(__file__).resolve().parents[2]


def test_iqm_and_mean_by_hand():
    x = np.array([0.1, 0.9, 0.5, 0.7, 0.3, 1.0, 0.0, 0.6])          # 8 scores: 2 cut at each end
    middle = sorted(x)[2:6]                                           # 0.3, 0.5, 0.6, 0.7
    assert intervals.iqm(x) == pytest.approx(np.mean(middle)) == pytest.approx(0.525)
    assert intervals.mean(x) == pytest.approx(x.mean())
    five = [0.2, 0.9, 0.4, 0.8, 0.6]                                  # 5 scores: 1 cut at each end
    assert intervals.iqm(five) == pytest.approx((0.4 + 0.6 + 0.8) / 3)


def test_bootstrap_interval_matches_a_hand_bootstrap():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.5, 1.0, size=10)
    est = intervals.aggregate_estimate(x, "mean", n_resamples=20_000, seed=3)
    means = x[rng.integers(0, len(x), size=(20_000, len(x)))].mean(axis=1)   # percentile bootstrap by hand
    low, high = np.quantile(means, [0.025, 0.975])
    assert est.value == pytest.approx(x.mean())
    assert est.low == pytest.approx(low, abs=0.01) and est.high == pytest.approx(high, abs=0.01)
    assert est.low < est.value < est.high


def test_stratified_bootstrap_resamples_within_each_task():
    # task 0 always scores 0, task 1 always 1: resampling runs within a task keeps every
    # resample's mean at 0.5 exactly; pooling the tasks would not
    scores = np.column_stack([np.zeros(6), np.ones(6)])
    est = intervals.aggregate_estimate(scores, "mean")
    assert (est.value, est.low, est.high) == (0.5, 0.5, 0.5)
    varied = np.column_stack([np.linspace(0, 0.5, 6), np.ones(6)])
    est = intervals.aggregate_estimate(varied, "iqm")
    assert est.low < est.value < est.high


def test_one_run_or_equal_scores_give_a_point_interval():
    est = intervals.aggregate_estimate([0.7], "iqm")
    assert (est.value, est.low, est.high) == (0.7, 0.7, 0.7)
    with pytest.raises(ValueError, match="finite"):
        intervals.aggregate_estimate([0.5, float("nan")])
    with pytest.raises(ValueError, match="aggregate"):
        intervals.aggregate_estimate([0.5], "median")


def test_probability_of_improvement_by_hand():
    x = np.array([0.9, 0.8, 0.7])
    y = np.array([0.8, 0.6])
    # pairs: (0.9>0.8) (0.9>0.6) (0.8=0.8 half) (0.8>0.6) (0.7<0.8) (0.7>0.6): 4.5 of 6
    assert intervals.probability_of_improvement_point(x, y) == pytest.approx(4.5 / 6)
    two_tasks_x = np.column_stack([x, [0.0, 0.0, 0.0]])
    two_tasks_y = np.column_stack([y, [1.0, 1.0]])
    assert intervals.probability_of_improvement_point(two_tasks_x, two_tasks_y) == pytest.approx((4.5 / 6 + 0) / 2)
    est = intervals.probability_of_improvement(x, y)
    assert est.value == pytest.approx(0.75) and 0.0 <= est.low <= est.value <= est.high <= 1.0
    assert intervals.probability_of_improvement(x, x).value == pytest.approx(0.5)


def test_performance_profile_by_hand():
    scores = np.array([[0.2, 0.9], [0.5, 1.0]])
    prof = intervals.performance_profile(scores, [0.0, 0.2, 0.5, 0.95, 1.0])
    assert prof.tolist() == [1.0, 0.75, 0.5, 0.25, 0.0]
    low, high = intervals.performance_profile_band(scores, [0.0, 0.5], n_resamples=200)
    assert low[0] == high[0] == 1.0 and 0.0 <= low[1] <= 0.5 <= high[1] <= 1.0


# ---------------------------------------------------------------------------- report
def _metrics(success: float, in_view: float, frac: float, spl: float, cost: float = 0.0) -> dict:
    return {"success_rate": success, "success_in_view_rate": in_view, "in_view_fraction": frac, "spl": spl,
            "mean_cost": cost, "episodes": 10}


def _study_dir(tmp_path: Path) -> tuple[Path, dict]:
    """A study directory with hand-made trial results (what the study runner writes)."""
    data = {"name": "hand", "variants": {"a": [], "b": ["env.config.observation.rna=none"]}, "seeds": [0, 1, 2, 3],
            "evaluation": {"validation": {"scenario": "paper_sim", "seeds": "20000-20001"},
                           "sets": {"test": {"scenario": "random", "seeds": "10000-10001"},
                                    "paper_sim": {"scenario": "paper_sim", "seeds": "10000-10001"}}},
            "report": {"comparisons": [["a", "b"]], "resamples": 500}}
    study = parse_study_config(data)
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(study.to_dict()))
    success = {"a": [1.0, 0.9, 0.8, 0.5], "b": [0.7, 0.6, 0.9]}       # b's seed 3 did not finish
    validation = {"a": [0.9, 0.3, 0.6, 0.5], "b": [0.4, 0.8, 0.2]}
    for variant, values in success.items():
        for seed, s in enumerate(values):
            metrics = {"test": _metrics(s, s - 0.1, 0.95, s * 0.9, cost=10 * (1 - s)),
                       "paper_sim": _metrics(1.0, 1.0, 1.0, 0.8),
                       VALIDATION: _metrics(1.0, validation[variant][seed], 1.0, 1.0)}
            path = trial_dir(tmp_path, variant, seed) / TRIAL_FILE
            path.parent.mkdir(parents=True)
            path.write_text(json.dumps({"variant": variant, "seed": seed, "metrics": metrics, "wall_time_s": 1.0}))
    base = tmp_path / "baselines" / "test"
    base.mkdir(parents=True)
    base.joinpath("summary.json").write_text(json.dumps({"summary": [
        {"policy": "rna_planner", **_metrics(1.0, 0.98, 1.0, 1.0)},
        {"policy": "straight", **_metrics(1.0, 0.5, 0.87, 1.0)}]}))
    return tmp_path, {"success": success, "validation": validation}


def test_report_numbers_match_a_hand_computation(tmp_path):
    study_dir, hand = _study_dir(tmp_path)
    rep = report.make_report(study_dir)
    variants = rep.data["variants"]
    assert variants["a"]["seeds"] == [0, 1, 2, 3] and variants["b"]["runs"] == 3
    test_a = variants["a"]["sets"]["test"]["success_rate"]
    assert test_a["mean"]["value"] == pytest.approx(np.mean(hand["success"]["a"]))      # 0.8
    assert test_a["iqm"]["value"] == pytest.approx(np.mean([0.8, 0.9]))                 # 4 runs: 1 cut each end
    assert test_a["mean"]["low"] < 0.8 < test_a["mean"]["high"]
    spl_b = variants["b"]["sets"]["test"]["spl"]["mean"]["value"]
    assert spl_b == pytest.approx(0.9 * np.mean(hand["success"]["b"]))
    # over all sets: a's success scores are its 4 test scores and 4 paper_sim ones (1.0)
    all_a = variants["a"]["sets"][report.ALL_SETS]["success_rate"]
    assert all_a["mean"]["value"] == pytest.approx(np.mean(hand["success"]["a"] + [1.0] * 4))
    assert all_a["iqm"]["value"] == pytest.approx(np.mean(sorted(hand["success"]["a"] + [1.0] * 4)[2:6]))
    # P(a > b) on test success: pairs of a's 4 and b's 3 runs
    a, b = hand["success"]["a"], hand["success"]["b"]
    by_hand = np.mean([1.0 if x > y else 0.5 if x == y else 0.0 for x in a for y in b])
    comp = rep.data["comparisons"][0]
    assert comp["pair"] == ["a", "b"]
    assert comp["sets"]["test"]["success_rate"]["value"] == pytest.approx(by_hand)
    assert comp["sets"]["paper_sim"]["success_rate"]["value"] == pytest.approx(0.5)     # all ties
    assert comp["sets"][report.ALL_SETS]["success_rate"]["value"] == pytest.approx((by_hand + 0.5) / 2)
    # the planners, and the shipped seed: the median validation score, not the best
    assert rep.data["baselines"]["straight"]["test"]["success_in_view_rate"] == 0.5
    assert rep.data["shipped"]["a"]["seed"] == 3          # scores 0.9, 0.3, 0.6, 0.5: lower middle 0.5
    assert rep.data["shipped"]["b"]["seed"] == 0          # scores 0.4, 0.8, 0.2: median 0.4
    for name in ("report.json", "report.md", "profile.png"):
        assert (study_dir / "report" / name).stat().st_size > 0
    assert "| a | 4 | 80.0% [" in rep.markdown and "P(a > b)" in rep.markdown
    # the episode cost (test: 10 (1 - success) per run, paper_sim 0) in its own table
    cost_a = variants["a"]["sets"]["test"]["mean_cost"]["mean"]
    assert cost_a["value"] == pytest.approx(np.mean([10 * (1 - x) for x in hand["success"]["a"]]))   # 2.0
    assert cost_a["low"] <= 2.0 <= cost_a["high"]
    cost_rows = [line for line in rep.markdown.split("cost/ep")[1].splitlines() if line.startswith("| a | 4 |")]
    assert len(cost_rows) == 1 and "| 2.00 [" in cost_rows[0]
    assert json.loads((study_dir / "report" / "report.json").read_text())["study"] == "hand"


def test_median_seed_rule():
    assert median_seed({0: 0.9, 1: 0.1, 2: 0.5}) == 2
    assert median_seed({4: 0.5, 2: 0.5, 7: 0.9, 1: 0.1}) == 2          # ties go to the smaller seed
    assert median_seed({3: 1.0}) == 3


def test_report_command_and_bad_input(tmp_path, capsys):
    study_dir, _ = _study_dir(tmp_path / "s")
    assert main(["report", str(study_dir), "--no-figure"]) == 0
    assert "## test" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert "study_dir" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="no study.yaml"):
        read_study_dir(tmp_path)


HEAVY = ("pybullet", "torch", "stable_baselines3", "ray")
"""What ``fovgym report`` must not load: it reads trial.json files, nothing trains or steps."""
_LOADED = ("import json, sys\nfrom fovgym.cli import main\ntry:\n    status = main(sys.argv[1:])\n"
           "except SystemExit as exc:\n    status = exc.code\n"
           f"print(json.dumps([status, [m for m in {HEAVY!r} if m in sys.modules]]))\n")


def _loaded_by(*argv: str) -> tuple[int, list[str]]:
    """(exit status, the heavy modules loaded) of ``fovgym ARGV`` in a fresh interpreter."""
    out = subprocess.run([sys.executable, "-c", _LOADED, *argv], capture_output=True, text=True, check=True)
    status, loaded = json.loads(out.stdout.strip().splitlines()[-1])
    return status, loaded


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_report_loads_neither_pybullet_nor_torch_nor_ray(tmp_path):
    assert _loaded_by("report", "--help") == (0, [])
    study_dir, _ = _study_dir(tmp_path / "s")
    assert _loaded_by("report", str(study_dir)) == (0, [])
    assert (study_dir / "report" / "profile.png").stat().st_size > 0
    assert _loaded_by("eval", "--help") == (0, [])
    # the check of the check: evaluating (the planners) loads PyBullet
    assert "pybullet" in _loaded_by("eval", "rna_planner", "--seeds", "0", "--no-figures", "--out",
                                    str(tmp_path / "ev"), "--env-config", "{rna: {resolution: 0.1}}")[1]


def test_study_config_is_checked():
    shipped = load_study(REPO / "configs" / "study.yaml")
    assert set(shipped.variants) == {"ppo_random_v2", "ppo_random_v2_no_rna", "ppo_random_v2_no_scan"}
    assert shipped.seeds == (0, 1, 2, 3, 4)
    assert shipped.variants["ppo_random_v2_no_rna"] == ("env.config.observation.rna=none",)
    assert shipped.evaluation.sets["unseen"].env_config == {"layout": {"pool_seed": 1}}
    assert len(shipped.evaluation.sets["test"].seed_list()) == 50
    held_out = {"paper_sim", "paper_experiment", "three_markers", "tilted_acute", "tilted_obtuse",
                "occluded_corridor", "wall_gap", "pillar_shadow", "low_boxes"}
    assert held_out <= set(shipped.evaluation.sets)
    assert all(shipped.evaluation.sets[name].scenario == name for name in held_out)
    for bad, key in ((["seedz=[1]"], "seedz"), (["evaluation.sets.test.seedz=1"], "evaluation.sets.test.seedz"),
                     (["seeds=[1, 1]"], "seeds"), (["variants.x=[nope]"], "variants.x"),
                     (["report.comparisons=[[ppo_random_v2, other]]"], "report.comparisons[0]"),
                     (["evaluation.sets.test.seeds=ten"], "evaluation.sets.test.seeds")):
        with pytest.raises(ConfigError) as info:
            load_study(REPO / "configs" / "study.yaml", bad)
        assert info.value.key == key, (bad, info.value)
