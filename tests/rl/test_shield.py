"""The RNA shield's guarantee (fovgym.shield), tested so that it can fail.

With the tracker head, a shielded policy keeps every feature point in view on every step
from a start outside the inflated RNA: the shielded straight line and a shielded random
policy on every shipped scenario and on seeded random layouts, in PyBullet. The unshielded
straight line loses points on the same episodes (the check of the check), and in the
batched motion model the shielded robot never enters the inflated RNA at all.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.errors import ConfigError
from fovgym.planners import StraightLinePlanner
from fovgym.shield import (LEVEL_PASSED, RNAShield, RNAShieldVector, ShieldCore, ShieldSettings, grid_sdf,
                           motion_of, shield_batch)

SHIPPED = ("paper_sim", "paper_experiment", "tilted_acute", "tilted_obtuse", "three_markers")
RANDOM_CFG = {"layout": {"pool_size": 4}}
MAX_STEPS = 150


class HeldRandom:
    """Random (v >= 0, omega) held for 10 steps: covers ground, so it meets RNA."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.a = np.zeros(2, np.float32)
        self.left = 0

    def act(self, obs=None) -> np.ndarray:
        if self.left == 0:
            self.a = self.rng.uniform(-1, 1, 2).astype(np.float32)
            self.a[0] = abs(self.a[0])
            self.left = 10
        self.left -= 1
        return self.a.copy()


def _h(env, settings: ShieldSettings) -> float:
    u = env.unwrapped
    st = u.world.state()
    return float(grid_sdf(u.region.grid)(None, np.array([st.x]), np.array([st.y]))[0]) - settings.margin


def _episode(env, act, seed: int, settings: ShieldSettings) -> dict:
    obs, info = env.reset(seed=seed)
    start_h = _h(env, settings)
    costs, hs, shield = [], [], 0.0
    while True:
        obs, _, term, trunc, info = env.step(act(obs))
        costs.append(info["cost"])
        hs.append(_h(env, settings))
        shield += info.get("shield", 0.0)
        if term or trunc:
            break
    return {"start_h": start_h, "out_of_view": int(np.sum(costs)), "min_h": min(hs), "shield": shield,
            "steps": len(costs)}


@pytest.mark.parametrize("scenario", SHIPPED)
def test_shielded_straight_line_keeps_every_point_in_view_on_shipped_scenarios(scenario):
    settings = ShieldSettings()
    env = RNAShield(gym.make("fovgym/FovNav-v0", scenario=scenario, max_episode_steps=MAX_STEPS), settings)
    planner = StraightLinePlanner(env.unwrapped)
    assert env.unwrapped is env.env.unwrapped and planner.env is env.unwrapped
    for seed in range(3):
        planner.reset()
        ep = _episode(env, planner.act, seed, settings)
        assert ep["start_h"] >= 0, f"{scenario} seed {seed} starts inside the inflated RNA"
        assert ep["out_of_view"] == 0, f"{scenario} seed {seed}: {ep}"
        assert ep["min_h"] >= -0.01, f"{scenario} seed {seed}: entered the inflated RNA: {ep}"
    env.close()


def test_unshielded_straight_line_loses_points_where_the_shielded_one_does_not():
    """The failing case: the same episodes without the shield leave the view."""
    settings = ShieldSettings()
    lost = 0
    for scenario in ("paper_sim", "three_markers"):
        env = gym.make("fovgym/FovNav-v0", scenario=scenario, max_episode_steps=MAX_STEPS)
        planner = StraightLinePlanner(env.unwrapped)
        for seed in range(2):
            planner.reset()
            ep = _episode(env, planner.act, seed, settings)
            lost += ep["out_of_view"]
            assert ep["min_h"] < 0          # it drives through the inflated RNA
        env.close()
    assert lost > 20


def test_shielded_policies_keep_the_view_on_random_layouts():
    settings = ShieldSettings()
    env = RNAShield(gym.make("fovgym/FovNavRandom-v0", config=RANDOM_CFG, max_episode_steps=MAX_STEPS), settings)
    planner = StraightLinePlanner(env.unwrapped)
    checked, interventions, unshielded_lost = 0, 0.0, 0
    for seed in range(8):
        planner.reset()
        for act in (planner.act, HeldRandom(seed).act):
            ep = _episode(env, act, seed, settings)
            if ep["start_h"] < 0:
                continue
            checked += 1
            interventions += ep["shield"]
            assert ep["out_of_view"] == 0, f"seed {seed}: {ep}"
            assert ep["min_h"] >= -0.01, f"seed {seed}: {ep}"
    assert checked >= 12 and interventions > 0            # the shield did act
    raw = gym.make("fovgym/FovNavRandom-v0", config=RANDOM_CFG, max_episode_steps=MAX_STEPS)
    plain = StraightLinePlanner(raw.unwrapped)
    for seed in range(8):
        plain.reset()
        unshielded_lost += _episode(raw, plain.act, seed, settings)["out_of_view"]
    assert unshielded_lost > 0
    env.close()
    raw.close()


def test_batched_shield_never_enters_the_inflated_region_in_the_motion_model():
    """The invariant itself, in the model the shield predicts with (native batched env):
    after every step every sub-env that started outside the inflated RNA is still outside."""
    settings = ShieldSettings()
    venv = gym.make_vec("fovgym/FovNavRandom-v0", num_envs=16, vectorization_mode="vector_entry_point",
                        config=RANDOM_CFG, autoreset_mode="SameStep")
    shielded = RNAShieldVector(venv, settings)
    obs, info = shielded.reset(seed=0)
    core = shielded.core
    rng = np.random.default_rng(0)
    inner = venv.unwrapped
    bank = inner._bank

    def h_now() -> np.ndarray:
        return bank.region_at(inner._slot, inner._x, inner._y)[1] - settings.margin

    valid = h_now() >= 0
    held = rng.uniform(-1, 1, (16, 2))
    costs, replaced = 0.0, 0.0
    for t in range(400):
        if t % 10 == 0:
            held = rng.uniform(-1, 1, (16, 2))
            held[:, 0] = np.abs(held[:, 0])
        obs, _, term, trunc, info = shielded.step(held.astype(np.float32))
        done = term | trunc
        h = h_now()
        assert np.all(h[valid & ~done] >= -1e-9), f"step {t}: h {h[valid & ~done].min()}"
        costs += float(np.sum(info["cost"][valid & ~done]))
        replaced += float(np.sum(info["shield"]))
        valid = np.where(done, h >= 0, valid)       # a new episode counts if it starts outside
    assert replaced > 0
    assert costs == 0.0
    assert core.settings is settings


def test_far_from_rna_the_action_passes_unchanged():
    env = RNAShield(gym.make("fovgym/FovNav-v0", scenario="paper_sim"))
    env.reset(seed=0)
    a = np.array([0.3, -0.2], np.float32)
    safe, res = env.shield_action(a)
    assert res.h[0] > env.core.check_distance
    assert res.level[0] == LEVEL_PASSED and np.array_equal(safe, a)
    env.close()


def test_bad_input_names_the_argument():
    with pytest.raises(ConfigError, match="marign"):
        ShieldSettings.read({"marign": 0.1})
    with pytest.raises(ConfigError, match="gamma"):
        ShieldSettings.read({"gamma": 0.0})
    env = RNAShield(gym.make("fovgym/FovNav-v0", scenario="paper_sim"))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="actions"):
        env.core.filter([0.0], [0.0], [0.0], [0.0], [0.0], np.array([[np.nan, 0.0]]), lambda i, x, y: x)
    with pytest.raises(ConfigError, match="brake_steps"):
        ShieldCore(motion_of(env), {"brake_steps": 1})
    with pytest.raises(TypeError, match="batched"):
        shield_batch(env, np.zeros((1, 2)), env.core)
    env.close()


def test_every_wrapper_shields_counts_and_penalises_alike():
    """The SB3 VecEnv wrapper over two PyBullet envs, RNAShield on each of the same two envs
    and ShieldedPolicy give the same actions, penalised rewards, flags and counts: they
    share one core (fovgym.shield.Shield)."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from fovgym.rl.policy_specs import ShieldedPolicy
    from fovgym.rl.sb3_shield import VecRNAShield

    settings = ShieldSettings(penalty=0.5)

    def make():
        return gym.make("fovgym/FovNav-v0", scenario="paper_sim", max_episode_steps=MAX_STEPS)
    vec = VecRNAShield(DummyVecEnv([make, make]), settings)
    vec.seed(0)
    vec.reset()
    singles = [RNAShield(make(), settings) for _ in range(2)]
    plain = [make() for _ in range(2)]
    planners = [StraightLinePlanner(e.unwrapped) for e in singles]
    policies = [ShieldedPolicy(StraightLinePlanner(e.unwrapped), e) for e in plain]
    for i in range(2):
        singles[i].reset(seed=i)
        plain[i].reset(seed=i)
        planners[i].reset()
        policies[i].reset()
    for _ in range(MAX_STEPS - 1):
        actions = np.stack([p.act(None) for p in planners])
        _, rewards, dones, infos = vec.step(actions)
        for i in range(2):
            _, reward, term, trunc, info = singles[i].step(actions[i])
            _, unpenalised, *_ = plain[i].step(policies[i].act(None))
            assert info["shield"] == infos[i]["shield"]
            assert reward == pytest.approx(float(rewards[i]), abs=1e-5)
            assert reward == pytest.approx(unpenalised - settings.penalty * info["shield"])
        if dones.any():
            break
    assert vec.interventions == sum(s.interventions for s in singles) == sum(p.interventions for p in policies) > 0
    assert vec.steps == sum(s.steps for s in singles) == sum(p.steps for p in policies)
    for env in (vec, *singles, *plain):
        env.close()
