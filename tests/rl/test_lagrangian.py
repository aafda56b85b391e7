"""PPO-Lagrangian (fovgym.rl.lagrangian): the multiplier's update, the cost GAE, a real tiny
SB3 run on the native env logging lagrangian/* to TensorBoard, saving and loading, bad input."""

from __future__ import annotations

import glob

import numpy as np
import pytest

from fovgym.core.errors import ConfigError
from fovgym.rl import recipe
from fovgym.rl.train import train

TINY = {
    "name": "lag", "seed": 1, "total_timesteps": 1024, "n_envs": 8, "checkpoint_freq": 512,
    "progress_bar": False, "vec_env": "native",
    "env": {"id": "fovgym/FovNavRandom-v0", "scenario": "random", "max_episode_steps": 40,
            "config": {"layout": {"pool_size": 2}, "reward": {"out_of_view": 0.0, "low_margin": 0.0, "in_rna": 0.0}}},
    "ppo": {"n_steps": 64, "batch_size": 128, "n_epochs": 2, "net_arch": [16]},
    "eval": {"freq": 0},
    "agent": {"algo": "ppo_lagrangian", "lagrangian": {"cost_limit": 0.0, "lambda_lr": 0.5, "lambda_init": 0.2}},
}


def _model(**kwargs):
    import gymnasium as gym

    from fovgym.rl.lagrangian import PPOLagrangian
    from fovgym.rl.sb3_vec import NativeVecEnv
    venv = NativeVecEnv(gym.make_vec("fovgym/FovNavRandom-v0", num_envs=2, vectorization_mode="vector_entry_point",
                                     autoreset_mode="SameStep", config={"layout": {"pool_size": 2}}))
    return PPOLagrangian("CostMultiInputPolicy", venv, n_steps=8, batch_size=8, n_epochs=1,
                         policy_kwargs={"net_arch": [8], "cost_net_arch": [8]}, **kwargs)


def test_multiplier_rises_above_the_limit_falls_below_and_stays_in_bounds():
    m = _model(cost_limit=2.0, lambda_lr=0.1, lambda_init=1.0, lambda_max=1.5)
    assert m.update_multiplier([5.0, 3.0]) == pytest.approx(1.0 + 0.1 * (4.0 - 2.0))
    assert m.update_multiplier([]) == pytest.approx(1.2)           # no episode ended: unchanged
    assert m.update_multiplier([100.0]) == pytest.approx(1.5)      # lambda_max
    for _ in range(30):
        m.update_multiplier([0.0])
    assert m.lagrange_multiplier == 0.0                              # projected at 0


def test_cost_gae_matches_a_hand_computation():
    m = _model(cost_gamma=0.5, cost_gae_lambda=1.0)
    m._cost_pos = 3
    m._costs[:3] = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    m._cost_values[:3] = 0.0
    m._cost_starts[:3] = np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 1.0]])   # env 1: new episode at t=2
    m.policy.predict_cost_values = lambda obs: __import__("torch").zeros((2, 1))
    m._finish_costs({"new_obs": {k: np.zeros((2,) + s.shape, np.float32)
                                 for k, s in m.observation_space.spaces.items()},
                     "dones": np.array([False, False])})
    np.testing.assert_allclose(m._cost_adv[:3, 0], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(m._cost_adv[:3, 1], [0.0, 0.0, 1.0])      # the episode start cuts the sum


def test_tiny_run_logs_the_multiplier_and_saves_it(tmp_path):
    from stable_baselines3 import PPO
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from fovgym.rl.lagrangian import CostMultiInputPolicy, PPOLagrangian

    cfg = recipe.parse_train_config(TINY)
    result = train(cfg, tmp_path / "run")
    assert result.num_timesteps == 1024
    ea = EventAccumulator(glob.glob(str(tmp_path / "run" / "tb" / "*" / "events*"))[0])
    ea.Reload()
    tags = ea.Tags()["scalars"]
    for tag in ("lagrangian/lambda", "lagrangian/episode_cost", "lagrangian/cost_value_loss"):
        assert tag in tags
    lam = [e.value for e in ea.Scalars("lagrangian/lambda")]
    cost = [e.value for e in ea.Scalars("lagrangian/episode_cost")]
    # 40-step episodes end in every 64-step rollout: lambda follows lambda + lr * (J_c - 0) from 0.2
    assert lam[0] == pytest.approx(0.2 + 0.5 * cost[0], abs=1e-5)
    model = PPOLagrangian.load(str(tmp_path / "run" / "final_model.zip"))
    assert model.lagrange_multiplier == pytest.approx(lam[-1], abs=1e-5)
    acting = PPO.load(str(tmp_path / "run" / "final_model.zip"))      # evaluation loads it as plain PPO
    assert isinstance(acting.policy, CostMultiInputPolicy)


def test_bad_input_names_the_setting():
    with pytest.raises(ValueError, match="cost_limit"):
        _model(cost_limit=-1.0)
    with pytest.raises(ValueError, match="cost_gamma"):
        _model(cost_gamma=1.5)
    bad = {**TINY, "agent": {"algo": "ppo_lagrangian", "lagrangian": {"cost_limt": 1.0}}}
    with pytest.raises(ConfigError, match="cost_limt"):
        recipe.parse_train_config(bad)
    with pytest.raises(ConfigError, match="algo"):
        recipe.parse_train_config({**TINY, "agent": {"algo": "trpo"}})
