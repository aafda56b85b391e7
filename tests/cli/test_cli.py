"""The command line: demo and rna write their outputs; bad input exits cleanly."""

from __future__ import annotations

import json

from fovgym.cli import main


def test_demo_prints_the_summary_and_writes_the_figure(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--resolution", "0.1", "--seeds", "0"]) == 0
    out = capsys.readouterr().out
    assert "10 feature points" in out and "best view from the start" in out
    assert (tmp_path / "rna_paper_sim.png").stat().st_size > 10_000
    report = json.loads((tmp_path / "rna_paper_sim.json").read_text())
    assert report["exact_rna"] > 0 and 0 <= report["iou"] <= 1
    # the policy comparison: the straight line loses points, the RNA planner keeps them
    assert "| straight | 1 | 100% | 0% |" in out and "| rna_planner | 1 | 100% | 100% |" in out
    for name in ("trajectories_paper_sim.png", "margins_paper_sim.png", "summary.md", "summary.json"):
        assert (tmp_path / name).stat().st_size > 100, name


def test_unknown_scenario_is_a_clear_error(tmp_path, capsys):
    assert main(["rna", "--scenario", "no_such_layout", "--out", str(tmp_path)]) == 2
    assert "no such shipped scenario" in capsys.readouterr().err
