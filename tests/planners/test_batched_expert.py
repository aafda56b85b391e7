"""The RNA planner as the batched env's expert: one plan per sub-env episode on the layout's
kept free space, followed by the vectorised pure pursuit; it reaches the goals the PyBullet
planner reaches, with every point in view."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.planners.batched_expert import BatchedRNAExpert


@pytest.mark.parametrize("env_id, kwargs", [
    ("fovgym/FovNavRandom-v2", {"config": {"layout": {"pool_size": 4}}}),
    ("fovgym/FovNav-v2", {"scenario": "paper_sim"}),
])
def test_the_batched_expert_reaches_the_goals_in_view(env_id, kwargs):
    n = 8
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode="SameStep",
                        **kwargs)
    expert = BatchedRNAExpert(venv)
    venv.reset(seed=100)
    ended = successes = in_view = 0
    lost = np.zeros(n, dtype=bool)
    for _ in range(400):
        _, _, terminated, truncated, info = venv.step(expert.act())
        done = terminated | truncated
        final = info.get("final_info", info)
        lost |= np.asarray(final["cost"]) > 0
        for i in np.flatnonzero(done):
            ended += 1
            successes += bool(final["is_success"][i])
            in_view += bool(final["is_success"][i]) and not lost[i]
            lost[i] = False
    assert ended >= 2 * n
    assert successes / ended >= 0.9, (successes, ended)
    assert in_view / ended >= 0.85, (in_view, ended)
    assert expert.plans >= ended                        # a plan per episode


def test_the_expert_refuses_an_env_whose_head_it_would_have_to_drive():
    venv = gym.make_vec("fovgym/FovNavPanTilt-v2", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="tracker"):
        BatchedRNAExpert(venv)
