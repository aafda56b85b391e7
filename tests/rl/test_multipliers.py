"""Lagrange multipliers (fovgym.rl.multipliers): the PID and gradient-ascent updates against
hand-computed values, their bounds, the recipe's choice of one, the cost normalisation of
PPO-Lagrangian and bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fovgym.core.errors import ConfigError
from fovgym.rl import recipe
from fovgym.rl.multipliers import MULTIPLIERS, GradientAscent, MultiplierKind, PIDMultiplier

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def test_pid_update_matches_a_hand_computation():
    pid = PIDMultiplier(1.0, kp=0.1, ki=0.01, kd=0.5, d_delay=2, d_ema=0.5)
    # J_c = 5: e = 4, I = 4, J~ = 5 (first), no D yet: 0.1*4 + 0.01*4 = 0.44
    assert pid.update(5.0) == pytest.approx(0.44)
    # J_c = 3: e = 2, I = 6, J~ = 0.5*5 + 0.5*3 = 4, D = max(0, 4 - 5) = 0: 0.2 + 0.06
    assert pid.update(3.0) == pytest.approx(0.26)
    # J_c = 9: e = 8, I = 14, J~ = 6.5, two updates back J~ = 5, D = 1.5: 0.8 + 0.14 + 0.75
    assert pid.update(9.0) == pytest.approx(1.69)
    # J_c = 0: e = -1, I = 13, J~ = 3.25 against 4: D = 0: -0.1 + 0.13
    assert pid.update(0.0) == pytest.approx(0.03)
    assert pid.integral == pytest.approx(13.0)


def test_pid_integral_is_clamped_at_zero_and_lambda_at_its_bounds():
    pid = PIDMultiplier(2.0, kp=0.1, ki=0.01, kd=0.0, lambda_max=1.5)
    for _ in range(5):
        assert pid.update(0.0) == 0.0            # -0.2 + 0 clamped at 0
    assert pid.integral == 0.0                   # not -10: a feasible stretch does not wind it down
    assert pid.update(3.0) == pytest.approx(0.1 * 1 + 0.01 * 1)
    assert pid.update(1000.0) == 1.5             # lambda_max


def test_gradient_ascent_matches_a_hand_computation():
    g = GradientAscent(2.0, lr=0.1, value=1.0, lambda_max=1.5)
    assert g.update(4.0) == pytest.approx(1.2)
    assert g.update(100.0) == 1.5
    for _ in range(30):
        g.update(0.0)
    assert g.value == 0.0


def test_the_recipe_picks_the_multiplier_by_name():
    from fovgym.rl.sb3_model import build_multiplier
    cfg = recipe.load_recipe(CONFIGS / "ppo_pid_lagrangian_v0.yaml")
    lag = cfg.agent.lagrangian
    assert lag.multiplier is MultiplierKind.PID and lag.normalize_cost
    m = build_multiplier(lag)
    assert isinstance(m, MULTIPLIERS[MultiplierKind.PID])
    assert (m.kp, m.ki, m.kd, m.cost_limit) == (lag.pid.kp, lag.pid.ki, lag.pid.kd, lag.cost_limit)
    plain = recipe.load_recipe(CONFIGS / "ppo_lagrangian_v0.yaml")
    assert isinstance(build_multiplier(plain.agent.lagrangian), GradientAscent)
    with pytest.raises(ConfigError, match="multiplier"):
        recipe.load_recipe(CONFIGS / "ppo_pid_lagrangian_v0.yaml", ["agent.lagrangian.multiplier=adam"])
    with pytest.raises(ConfigError, match="d_ema"):
        recipe.load_recipe(CONFIGS / "ppo_pid_lagrangian_v0.yaml", ["agent.lagrangian.pid.d_ema=1.0"])


def test_bad_gains_name_the_setting():
    with pytest.raises(ValueError, match="kp"):
        PIDMultiplier(1.0, kp=-0.1)
    with pytest.raises(ValueError, match="d_delay"):
        PIDMultiplier(1.0, d_delay=0)
    with pytest.raises(ValueError, match="cost_limit"):
        GradientAscent(float("nan"))


def _model(**kwargs):
    import gymnasium as gym

    from fovgym.rl.lagrangian import PPOLagrangian
    from fovgym.rl.sb3_vec import NativeVecEnv
    venv = NativeVecEnv(gym.make_vec("fovgym/FovNavRandom-v0", num_envs=2, vectorization_mode="vector_entry_point",
                                     autoreset_mode="SameStep", config={"layout": {"pool_size": 2}}))
    return PPOLagrangian("CostMultiInputPolicy", venv, n_steps=8, batch_size=8, n_epochs=1,
                         policy_kwargs={"net_arch": [8], "cost_net_arch": [8]}, **kwargs)


def test_ppo_lagrangian_follows_its_pid_multiplier():
    m = _model(cost_limit=1.0, multiplier=PIDMultiplier(1.0, kp=0.1, ki=0.01, kd=0.0))
    assert m.update_multiplier([5.0, 3.0]) == pytest.approx(0.1 * 3 + 0.01 * 3)
    assert m.update_multiplier([]) == pytest.approx(0.33)          # no episode ended: unchanged
    assert m.lagrange_multiplier == m.multiplier.value
    with pytest.raises(ValueError, match="cost_limit"):
        _model(cost_limit=2.0, multiplier=PIDMultiplier(1.0))


def test_cost_normalisation_divides_by_the_std_of_the_discounted_cost_return():
    m = _model(cost_gamma=0.5, normalize_cost=True)
    steps = [(np.array([1.0, 0.0]), np.array([False, False])),
             (np.array([1.0, 1.0]), np.array([False, True])),
             (np.array([0.0, 1.0]), np.array([False, False]))]
    returns, ret = [], np.zeros(2)
    for cost, dones in steps:
        ret = 0.5 * ret + cost
        returns += list(ret)
        scaled = m._scaled_costs(cost, dones)
        np.testing.assert_allclose(scaled, cost / np.sqrt(np.var(returns)), rtol=2e-3)
        ret[dones] = 0.0
    raw = _model(normalize_cost=False)
    np.testing.assert_array_equal(raw._scaled_costs(np.array([1.0, 0.0]), np.array([False, False])), [1.0, 0.0])


def test_the_study_config_trains_the_pid_recipe_over_five_seeds():
    from fovgym.rl.study.config import load_study
    study = load_study(CONFIGS / "study_pid_lagrangian_v0.yaml")
    assert (CONFIGS / f"{study.recipe}.yaml").is_file()         # a shipped recipe of this repository
    assert study.seeds == (0, 1, 2, 3, 4) and list(study.variants) == ["ppo_pid_lagrangian"]
    assert study.evaluation.sets["test"].seeds == "10000-10099"
    assert {"shipped:ppo_random", "shielded:shipped:ppo_random"} <= set(study.evaluation.baselines)
