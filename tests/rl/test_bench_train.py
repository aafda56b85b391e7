"""fovgym bench train (time to quality): end to end on a tiny budget, its resume, and its summary."""

import json

import pytest

from fovgym.bench.train import QualityBar, TrainBenchConfig, summarise_runs
from fovgym.cli import main as fovgym_main
from fovgym.core.errors import ConfigError


def main(argv: list[str]) -> int:
    """``fovgym bench train ARGV``."""
    return fovgym_main(["bench", "train", *argv])


TINY = ["--max-steps", "600", "--check-seconds", "0", "--episodes", "2",
        "--set", "n_envs=4", "--set", "ppo.n_steps=32", "--set", "ppo.batch_size=64",
        "--set", "env.config.layout.pool_size=2", "--validation-layout", "{pool_seed: 2, pool_size: 2}"]


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_bench_train_runs_end_to_end_and_resumes(tmp_path, capsys):
    out = tmp_path / "bench"
    figure = tmp_path / "fig.png"
    # bar 0/0: the first check passes the native screen and the PyBullet check, so the run stops there
    argv = TINY + ["--seeds", "ppo_v0=0", "recipe_r2=0", "--bar", "0", "0", "--out", str(out), "--figure", str(figure)]
    assert main(argv) == 0
    results = json.loads((out / "results.json").read_text())
    assert [(r["recipe"], r["seed"]) for r in results["runs"]] == [("ppo_v0", 0), ("recipe_r2", 0)]
    for run in results["runs"]:
        assert run["done"] and run["reached"]
        first = run["checks"][0]
        assert 0.0 <= first["native_success"] <= 1.0 and 0.0 <= first["native_in_view"] <= 1.0
        assert 0.0 <= first["pybullet_success"] <= 1.0 and 0.0 <= first["pybullet_in_view"] <= 1.0
        assert run["time_to_quality_s"] == first["training_s"] > 0
        assert 0 < run["steps_to_quality"] <= 600
    assert results["runs"][1]["config"]["n_envs"] == 4           # the bench's overrides come after the recipe's
    assert results["runs"][1]["config"]["ppo"]["n_epochs"] == 10  # recipe_r2 keeps the old recipe's keys
    summary = results["summary"]
    assert summary["ratio_recipe_r2_over_ppo_v0"] == pytest.approx(
        summary["recipes"]["recipe_r2"]["median_s"] / summary["recipes"]["ppo_v0"]["median_s"], abs=0.01)
    assert figure.stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "recipe_r2 / ppo_v0 median time to quality" in printed

    # a second call finds both runs done and trains nothing
    run_file = out / "runs" / "ppo_v0_s0.json"
    before = run_file.stat().st_mtime_ns
    assert main(argv) == 0
    assert run_file.stat().st_mtime_ns == before


@pytest.mark.slow    # 12-15 s; the end-to-end test above covers the same path (CI stays under 10 min)
def test_a_run_that_never_meets_the_bar_is_not_reached(tmp_path):
    out = tmp_path / "bench"
    assert main(TINY + ["--seeds", "ppo=0", "--bar", "1.01", "1.01", "--out", str(out)]) == 0
    run = json.loads((out / "runs" / "ppo_s0.json").read_text())
    assert run["done"] and not run["reached"] and run["steps"] >= 600
    assert all("pybullet_success" not in c for c in run["checks"])  # the screen never passed


def test_summary_medians_need_every_seed():
    settings = TrainBenchConfig(seeds={"ppo_v0": (0, 1), "recipe_r2": (0,)})
    runs = [{"recipe": "ppo_v0", "seed": 0, "reached": True, "time_to_quality_s": 60.0},
            {"recipe": "ppo_v0", "seed": 1, "reached": False},
            {"recipe": "recipe_r2", "seed": 0, "reached": True, "time_to_quality_s": 300.0}]
    summary = summarise_runs(runs, settings)
    assert summary["recipes"]["ppo_v0"]["time_to_quality_s"] == [60.0, None]
    assert summary["recipes"]["ppo_v0"]["median_s"] is None and summary["ratio_recipe_r2_over_ppo_v0"] is None
    runs[1].update(reached=True, time_to_quality_s=80.0)
    assert summarise_runs(runs, settings)["ratio_recipe_r2_over_ppo_v0"] == pytest.approx(300 / 70, abs=0.01)


def test_the_bar_and_unknown_recipes():
    assert QualityBar().met(0.95, 0.99) and not QualityBar().met(0.94, 1.0) and not QualityBar().met(1.0, 0.98)
    with pytest.raises(ConfigError, match="recipe_r2"):
        TrainBenchConfig(seeds={"nosuch": (0,)}).jobs()
