"""The shield's best effort brakes: when no candidate's plan keeps every point detectable
(every worst margin -inf), it must not drive on with the policy's action.

The case is real: the shipped v1 ablation, shielded, on the v1 test layouts (seed 10087).
The robot stood still; the ring of positions the shield checks around the predicted one
touched a cell the detectability grid marks hidden, so every plan, the brake's too, scored
-inf, and argmax settled that tie on the policy's own action at 0.75 of its speed: points 2
and 3 were undetectable on the next 4 steps (docs/agents.md, "The shipped v1 policies")."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.rl.policy_specs import parse_policy
from fovgym.shield.settings import LEVEL_BEST_EFFORT

SEED = 10087
STEPS = 60          # the view was lost on steps 39-42


@pytest.fixture(scope="module")
def case():
    spec = parse_policy("shielded:shipped:ppo_random_v1_no_rna")
    env = gym.make("fovgym/FovNavRandom-v1", scenario="random",
                   config={"layout": {"pool_size": 256}, **spec.interface})
    yield env, spec.build(env)
    env.close()


def test_no_safe_plan_means_brake_not_the_policys_action(case):
    env, policy = case
    obs, _ = env.reset(seed=SEED)
    policy.reset()
    best_effort, lost = [], []
    for step in range(1, STEPS + 1):
        raw = policy.policy.act(obs)
        action, result = policy.shield.shield_action(raw)
        if result.level[0] == LEVEL_BEST_EFFORT:
            best_effort.append(step)
            if not np.isfinite(result.margin[0]):
                assert np.allclose(action[:2], 0.0), f"step {step}: no safe plan, but the shield drove on with {action}"
        obs, _, terminated, truncated, info = env.step(action)
        if info["cost"] > 0:
            lost.append(step)
        if terminated or truncated:
            break
    assert best_effort, "the case no longer reaches the shield's best effort: pick another seed"
    assert not lost, f"points out of view on steps {lost}"
