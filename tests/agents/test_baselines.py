"""The baselines in agents/ run as a researcher would run them, on a short budget, and print
the evaluation table with their own row and the planner's."""

from __future__ import annotations

import subprocess
import sys

import pytest
from support import REPO

SCRIPTS = {
    "ppo_sb3": ["--steps", "1024", "--n-envs", "8", "--episodes", "1"],
    "ppo_torch": ["--steps", "512", "--n-envs", "8", "--n-steps", "16", "--minibatch", "64", "--epochs", "1",
                  "--episodes", "1"],
    "planners": ["--scenario", "paper_sim", "--seeds", "10000-10000"],
}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in ("ppo_sb3", "ppo_torch") else n
                                  for n in sorted(SCRIPTS)])          # the two trainers: 22 s and 18 s of training
def test_a_baseline_runs_and_prints_its_table(name, tmp_path):
    script = REPO / "agents" / f"{name}.py"
    assert len(script.read_text().splitlines()) <= 160, "a baseline stays short enough to read in one go"
    done = subprocess.run([sys.executable, str(script), *SCRIPTS[name], "--out", str(tmp_path / name)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    table = [line for line in done.stdout.splitlines() if line.startswith("|")]
    labels = {line.split("|")[1].strip() for line in table[2:]}
    expected = {"ppo_sb3": {"ppo", "rna_planner"}, "ppo_torch": {"ppo_torch", "rna_planner"},
                "planners": {"rna_planner", "straight"}}[name]
    assert expected <= labels, done.stdout
    if name == "planners":
        assert "one RNA-planner episode by hand" in done.stdout
