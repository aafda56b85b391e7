"""The package's own defaults run FovNav-v2 and print no deprecation warning: `fovgym demo`,
`fovgym train` and `fovgym eval` with their defaults (on a short budget)."""

from __future__ import annotations

import warnings

import yaml

from fovgym.cli import main
from fovgym.envs import DEFAULT_ENV_ID, DEFAULT_RANDOM_ENV_ID

NOTICES = ("out of date", "moved to", "is now", "deprecated")
"""What Gymnasium's old-version notice and fovgym's own renames say."""


def _deprecations(caught: list[warnings.WarningMessage]) -> list[str]:
    return [str(w.message) for w in caught if issubclass(w.category, DeprecationWarning | FutureWarning)
            and any(n in str(w.message) for n in NOTICES)]


def test_demo_train_and_eval_defaults_run_v2_without_deprecation_warnings(tmp_path, capsys):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["demo", "--out", str(tmp_path / "demo"), "--resolution", "0.1", "--seeds", "10000-10000"]) == 0
        run = tmp_path / "run"
        assert main(["train", "--steps", "512", "--n-envs", "4", "--set", "ppo.n_steps=64", "--set",
                     "ppo.batch_size=128", "--set", "env.config.layout.pool_size=2", "--no-progress", "--no-eval",
                     "--run-dir", str(run)]) == 0
        assert main(["eval", "rna_planner", "--seeds", "10000-10000", "--no-figures", "--out",
                     str(tmp_path / "eval")]) == 0
    out = capsys.readouterr()
    assert not _deprecations(caught), _deprecations(caught)
    assert "out of date" not in out.err and "\x1b[33m" not in out.err      # no yellow notice either
    assert f"in {DEFAULT_ENV_ID}" in out.out                              # the demo says which id it runs
    assert yaml.safe_load((run / "config.yaml").read_text())["env"]["id"] == DEFAULT_RANDOM_ENV_ID
    summary = yaml.safe_load((tmp_path / "eval" / "summary.json").read_text())
    assert summary["meta"]["env_id"] == DEFAULT_ENV_ID
