"""The command line: demo and rna write their outputs; every mistake is one line with exit
status 2; the help describes every command, its defaults and the policy specs."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from support import REPO

import fovgym
from fovgym.cli import COMMANDS, build_parsers, main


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


# ------------------------------------------------------------------ the command line explains itself


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("fovgym: "), err
    return err


def test_version_is_the_package_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    version = re.search(r'^version = "(.+)"$', (REPO / "pyproject.toml").read_text(), re.M).group(1)
    assert capsys.readouterr().out == f"fovgym {version}\n" and fovgym.__version__ == version


@pytest.mark.parametrize("env_id, says", [
    ("fovgym/FovNav-v9", "doesn't exist. It provides versioned environments: [ `v0`, `v1`, `v2` ]"),
    ("fovgym/FovNv-v0", "Did you mean: `FovNav`?"),
    ("fovgm/FovNav-v0", "Did you mean: `fovgym`?"),
])
def test_an_unknown_env_id_or_version_is_one_line(tmp_path, capsys, env_id, says):
    assert main(["eval", "straight", "--seeds", "0-2", "--env", env_id, "--out", str(tmp_path)]) == 2
    err = _one_line_error(capsys)
    assert err.startswith(f"fovgym: --env: {env_id}: ") and says in err


@pytest.mark.parametrize("argv", [
    [], ["nosuchverb"], ["eval", "--seeds"], ["eval", "--frobnicate"], ["ship", "runs/x"],
    ["demo", "--resolution", "fine"], ["train", "--steps", "many"], ["bench", "nosuch"],
    ["eval", "straight", "--seeds", "ten"], ["eval", "straight", "--seeds", "9-0"],
])
def test_every_mistake_is_one_line_with_status_2(tmp_path, capsys, argv):
    try:
        status = main(argv + (["--out", str(tmp_path)] if argv[:1] == ["eval"] else []))
    except SystemExit as stop:                      # argparse's own exit
        status = stop.code
    assert status == 2
    err = _one_line_error(capsys)
    assert "Traceback" not in err


def test_a_wrong_argument_names_the_command_to_ask(capsys):
    with pytest.raises(SystemExit):
        main(["eval", "--frobnicate"])
    assert capsys.readouterr().err.rstrip().endswith("(usage: fovgym eval --help)")


def _help(parser) -> str:
    return parser.format_help()


def test_every_command_has_a_description_and_shows_its_defaults():
    parser, verbs = build_parsers()
    top = _help(parser)
    assert "``" not in top and "field-of-view-constrained navigation" in top
    assert set(verbs) == set(COMMANDS)
    for name, sub in verbs.items():
        text = _help(sub)
        assert "``" not in text and ":class:" not in text and ":mod:" not in text, name
        first = COMMANDS[name].description.split()[:4]
        assert " ".join(first) in " ".join(text.split()), f"{name}: no description line"
    flat = {name: " ".join(_help(sub).split()) for name, sub in verbs.items()}
    assert "output folder (default: runs/demo)" in flat["demo"]
    assert "exact-region grid step, m (default: 0.05)" in flat["demo"]
    assert "output folder (default: runs/eval)" in flat["eval"] and "(default: 10000-10019)" in flat["eval"]
    assert "(default: None)" not in " ".join(flat.values()) and "(default: False)" not in " ".join(flat.values())


def test_eval_help_names_every_policy_spec():
    text = _help(build_parsers()[1]["eval"])
    for spec in ("rna_planner", "straight", "shipped[:NAME]", "shielded:SPEC", "LABEL=SPEC", "RUN_DIR"):
        assert spec in text, spec


def test_ship_describes_its_run_dir():
    assert "training run directory to take the model from" in _help(build_parsers()[1]["ship"])


def test_one_spelling_for_the_figure_switch():
    verbs = build_parsers()[1]
    for name in ("eval", "report"):
        assert "--no-figures" in _help(verbs[name]), name
    assert "--no-figure " not in _help(verbs["report"]) + " "      # the old spelling works, unlisted
    assert verbs["report"].parse_args(["x", "--no-figure"]).no_figures is True


def test_the_raw_traceback_case_of_the_issue(tmp_path):
    # the installed command, as the issue ran it
    run = subprocess.run([str(Path(sys.executable).with_name("fovgym")), "eval", "straight", "--seeds", "0-2", "--env",
                          "fovgym/FovNav-v9", "--out", str(tmp_path)], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
