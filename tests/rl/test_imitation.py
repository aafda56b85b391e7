"""fovgym imitate: behaviour cloning of the RNA planner from a Minari dataset, and DAgger
rounds labelled by the planner; the run directory is one fovgym eval takes."""

from __future__ import annotations

import json

import numpy as np
import pytest
from support import TINY_DATASET, TINY_RECIPE

from fovgym.cli import main
from fovgym.core.errors import ConfigError
from fovgym.rl.dataset import load_dataset
from fovgym.rl.imitation import ImitationConfig, dataset_transitions
from fovgym.rl.policy import PPOPolicy, find_policy_files


def _fit_error(run_dir, dataset) -> float:
    """Mean |action - planner's action| of the run's final model on the dataset's states."""
    policy = PPOPolicy(find_policy_files(run_dir))
    obs, actions = dataset_transitions(dataset)
    predicted = np.stack([policy.act({k: v[i] for k, v in obs.items()}) for i in range(len(actions))])
    return float(np.abs(predicted - actions).mean())


def test_behaviour_cloning_fits_the_planner(tiny_dataset, tmp_path):
    ds = load_dataset(TINY_DATASET, out=tiny_dataset)
    untrained = tmp_path / "untrained"
    main(["imitate", TINY_DATASET, "--datasets", str(tiny_dataset), "--set", TINY_RECIPE[0], "--run-dir",
          str(untrained), "--epochs", "1", "--eval-episodes", "0", "--no-progress", "--set", "seed=1"])
    trained = tmp_path / "bc"
    main(["imitate", TINY_DATASET, "--datasets", str(tiny_dataset), "--set", TINY_RECIPE[0], "--run-dir",
          str(trained), "--epochs", "200", "--eval-episodes", "2", "--no-progress", "--set", "seed=1"])
    summary = json.loads((trained / "summary.json").read_text())
    assert summary["dataset"] == TINY_DATASET
    assert summary["num_timesteps"] == ds.total_steps
    assert summary["quality"]["episodes"] == 2
    assert summary["rounds"][0]["nll"] < json.loads((untrained / "summary.json").read_text())["rounds"][0]["nll"]
    # the fitted network reproduces the planner's actions on the states it was shown
    assert _fit_error(trained, ds) < 0.5 * _fit_error(untrained, ds)


def test_dagger_adds_planner_labelled_learner_states(tiny_dataset, tmp_path):
    run = tmp_path / "dagger"
    main(["imitate", TINY_DATASET, "--datasets", str(tiny_dataset), "--set", TINY_RECIPE[0], "--run-dir", str(run),
          "--epochs", "3", "--dagger", "2", "--dagger-episodes", "1", "--eval-episodes", "0", "--no-progress"])
    rounds = json.loads((run / "summary.json").read_text())["rounds"]
    assert [r["round"] for r in rounds] == [0, 1, 2]
    assert rounds[0]["transitions"] < rounds[1]["transitions"] < rounds[2]["transitions"]
    assert rounds[1]["transitions"] - rounds[0]["transitions"] == rounds[1]["steps"]
    assert [r["beta"] for r in rounds[1:]] == [0.5, 0.25]


def test_settings_are_checked():
    with pytest.raises(ConfigError, match="epochs"):
        ImitationConfig(epochs=0)
    with pytest.raises(ConfigError, match="beta"):
        ImitationConfig(beta=1.5)


def test_a_missing_dataset_is_named(tmp_path, capsys):
    assert main(["imitate", "fovgym/none-v0", "--datasets", str(tmp_path), "--run-dir", str(tmp_path / "r")]) == 2
    assert "no dataset fovgym/none-v0" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
