"""A recipe's BC start (agent.bc_start): the RNA planner drives the batched training env, the
new policy is fitted to its actions (and DAgger rounds label the learner's states) before
PPO's first update."""

from __future__ import annotations

import json

import numpy as np
import pytest
from support import TINY_RECIPE

from fovgym.cli import main
from fovgym.core.errors import ConfigError
from fovgym.planners.batched_expert import BatchedRNAExpert
from fovgym.rl.bc_start import batched_env_of, bc_start, collect
from fovgym.rl.recipe import load_recipe
from fovgym.rl.sb3_model import build_model, normalize_envs
from fovgym.rl.training_envs import make_vec_env

SMALL = [*TINY_RECIPE, "n_envs=8", "ppo.batch_size=128", "eval.freq=0", "progress_bar=false"]


def _recipe(*overrides: str):
    return load_recipe("ppo", overrides=[*SMALL, *overrides])


def _action_error(model, venv, seed: int) -> float:
    """Mean |policy action - planner action| on 160 fresh planner-driven states."""
    env = batched_env_of(venv)
    obs, _ = env.reset(seed=seed)
    states, labels, _, _ = collect(env, BatchedRNAExpert(env), obs, 160)
    predicted = model.predict(venv.normalize_obs(states), deterministic=True)[0]
    return float(np.abs(predicted - labels).mean())


def test_the_fit_reproduces_the_planner(tmp_path):
    cfg = _recipe("agent.bc_start.steps=1600", "agent.bc_start.epochs=60", "agent.bc_start.log_std=-1.25")
    venv = normalize_envs(cfg, make_vec_env(cfg))
    try:
        model = build_model(cfg, venv, tmp_path / "tb")
        before = _action_error(model, venv, 50)
        record = bc_start(cfg, model, venv, show_progress=False)
        after = _action_error(model, venv, 50)
    finally:
        venv.close()
    assert record["labelled_steps"] == 1600 and record["rounds"][0]["transitions"] == 1600
    ended = record["rounds"][0]["planner_episodes"]
    assert ended["episodes"] >= 8 and ended["successes"] >= 0.9 * ended["episodes"], ended
    assert after < 0.5 * before, (before, after)
    assert model.policy.log_std.detach().numpy().tolist() == [-1.25, -1.25]   # PPO explores from this


def test_a_bc_started_run_records_its_rounds_and_resumes_from_the_fit(tmp_path):
    run = tmp_path / "run"
    args = ["train", "--config", "ppo", *sum((["--set", s] for s in SMALL), []), "--set", "total_timesteps=256",
            "--set", "agent.bc_start.steps=160", "--set", "agent.bc_start.epochs=2",
            "--set", "agent.bc_start.dagger_rounds=2", "--run-dir", str(run), "--eval-episodes", "0", "--no-progress"]
    assert main(args) == 0
    summary = json.loads((run / "summary.json").read_text())
    rounds = summary["bc_start"]["rounds"]
    assert [r["round"] for r in rounds] == [0, 1, 2]
    assert [r["transitions"] for r in rounds] == [160, 320, 480]
    assert [r["beta"] for r in rounds[1:]] == [0.5, 0.25]
    assert summary["num_timesteps"] == 256                # the planner's steps are not PPO's
    assert (run / "checkpoints" / "step_0000000000.zip").is_file()   # the fitted policy, before PPO


def test_a_bc_start_needs_the_batched_env():
    with pytest.raises(ConfigError, match="agent.bc_start.steps.*vec_env: native"):
        _recipe("agent.bc_start.steps=100", "vec_env=dummy")
