"""The PyBullet env and the batched env share one implementation (fovgym.envs.common): a change
made there reaches both."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.envs import common

ENV_ID = "fovgym/FovNav-v1"


def _first_step(env_kind: str, seed: int = 4):
    action = np.array([0.6, 0.2], dtype=np.float32)
    if env_kind == "pybullet":
        env = gym.make(ENV_ID, scenario="paper_sim")
        env.reset(seed=seed)
        out = env.step(action)
        env.close()
        return out[0]["state"], out[1], out[4]["rewards"], bool(out[2])
    venv = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", scenario="paper_sim")
    venv.reset(seed=seed)
    obs, reward, terminated, _, info = venv.step(action[None])
    venv.close()
    return obs["state"][0], float(reward[0]), {k: float(v[0]) for k, v in info["rewards"].items()
                                               if not k.startswith("_")}, bool(terminated[0])


def test_one_reward_weight_changed_in_the_core_moves_both_envs(monkeypatch):
    before = {kind: _first_step(kind) for kind in ("pybullet", "batched")}
    original = common.reward_terms

    def heavier_time(weights, *args):
        terms = original(weights, *args)
        terms["time"] = 100.0 * terms["time"]          # the time weight 0.01 -> 1.0
        return terms

    monkeypatch.setattr(common, "reward_terms", heavier_time)
    after = {kind: _first_step(kind) for kind in ("pybullet", "batched")}
    for kind in ("pybullet", "batched"):
        assert before[kind][2]["time"] == pytest.approx(-0.01)
        assert after[kind][2]["time"] == pytest.approx(-1.0), kind
        assert after[kind][1] == pytest.approx(before[kind][1] - 0.99), kind
        np.testing.assert_array_equal(after[kind][0], before[kind][0])


def test_a_changed_termination_rule_ends_both_envs(monkeypatch):
    # a goal tolerance of 1 km in the shared rule: the first step succeeds in both envs
    original = common.step_outcome
    monkeypatch.setattr(common, "step_outcome", lambda d, tol, *a: original(d, tol + 1000.0, *a))
    for kind in ("pybullet", "batched"):
        *_, terminated = _first_step(kind)
        assert terminated, kind


def test_the_info_of_a_batch_of_one_is_the_single_envs_info():
    n = 1
    outcome = common.Outcome.none(n)
    batch = common.info_dict(np.zeros((n, 3)), np.zeros((n, 2)), np.ones((n, 4)), np.ones((n, 5), bool), np.ones(n),
                           np.zeros(n, bool), np.zeros(n), common.zero_rewards(("time",), n), outcome, np.ones((n, 2)),
                           np.zeros((n, 3)))
    single = common.single_info(batch)
    assert single["visible"].shape == (5,) and single["pose"].shape == (3,)
    assert type(single["in_rna"]) is bool and type(single["cost"]) is float and type(single["is_success"]) is bool
    assert single["rewards"] == {"time": 0.0}
