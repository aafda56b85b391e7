"""A training run ends with a quality check on the first validation episodes (the quality
line of `fovgym train`, `quality` in summary.json) unless --no-eval is given."""

from __future__ import annotations

import json

import pytest

from fovgym.cli import main
from fovgym.rl.policy import PPOPolicy, find_policy_files
from fovgym.rl.recipe import load_recipe
from fovgym.rl.validation import (
    QUALITY_EPISODES,
    VALIDATION_FIRST_SEED,
    BatchedValidation,
    PyBulletValidation,
    validation_config,
)

TINY = ["--steps", "256", "--n-envs", "2", "--set", "ppo.n_steps=64", "--set", "ppo.batch_size=64", "--set",
        "env.config.layout.pool_size=2", "--no-progress"]


def test_the_quality_check_has_twenty_episodes_by_default():
    from fovgym.cli import build_parsers

    _, verbs = build_parsers()
    assert verbs["train"].parse_args([]).eval_episodes == QUALITY_EPISODES == 20


def test_train_ends_with_a_quality_line_that_the_saved_policy_reproduces(tmp_path, capsys):
    run, n = tmp_path / "run", 6           # 6 of the 20 default episodes: the same check, a third of the layouts
    assert main(["train", *TINY, "--eval-episodes", str(n), "--run-dir", str(run)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    quality = json.loads((run / "summary.json").read_text())["quality"]
    assert last.startswith("quality: ") and f"on {n} validation episodes" in last
    assert quality["episodes"] == n and quality["env"] == "batched"
    assert quality["seeds"] == f"{VALIDATION_FIRST_SEED}-{VALIDATION_FIRST_SEED + n - 1}"
    assert f"{quality['success_rate']:.0%} success" in last
    # the saved policy on the same episodes gives the same numbers (the check measured the final model)
    policy, cfg = PPOPolicy(find_policy_files(str(run))), load_recipe(run / "config.yaml")
    screen = BatchedValidation(cfg.env.id, validation_config(cfg), n)
    try:
        assert screen.run(policy) == (quality["success_rate"], quality["in_view_fraction"])
    finally:
        screen.close()


def test_no_eval_skips_the_check_and_says_how_to_measure(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", *TINY, "--no-eval", "--run-dir", str(run)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("quality check skipped (--no-eval") and f"fovgym eval {run}" in last
    assert "quality" not in json.loads((run / "summary.json").read_text())


def test_eval_episodes_must_be_a_count(capsys):
    with pytest.raises(SystemExit):
        main(["train", "--eval-episodes", "-1"])
    assert "--eval-episodes: expected an integer >= 0, got '-1'" in capsys.readouterr().err


def test_pybullet_and_batched_validation_agree_on_a_policy_that_drives_straight():
    """The two runners of the same validation episodes (seeds, layouts, start poses) agree on
    a policy that ignores its observation, up to the sim-to-sim gap of a few steps."""
    class Straight:
        def reset(self) -> None:
            pass

        def act(self, obs):
            import numpy as np
            n = len(obs["state"]) if obs["state"].ndim == 2 else None
            return np.tile([1.0, 0.0], (n, 1)).astype(np.float32) if n else np.array([1.0, 0.0], np.float32)

    config = {"layout": {"pool_seed": 2, "pool_size": 8}}
    batched = BatchedValidation("fovgym/FovNavRandom-v2", config, 8)
    pybullet = PyBulletValidation("fovgym/FovNavRandom-v2", config, 8)
    try:
        (bs, bv), (ps, pv) = batched.run(Straight()), pybullet.run(Straight())
    finally:
        batched.close(), pybullet.close()
    assert abs(bs - ps) <= 1 / 8 and abs(bv - pv) < 0.05, ((bs, bv), (ps, pv))
