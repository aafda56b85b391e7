"""The RNA shield (fovgym.shield) around PyBullet envs, tested so that it can fail.

A shielded policy keeps every feature point in view on every step from a start in the safe
set: the shielded straight line on every shipped scenario (v0 and v1) and a shielded random
policy on seeded random layouts, in PyBullet. The unshielded straight line loses points on
the same episodes (the check of the check). A policy driving at the nearest obstacle at
full speed crashes in PyBullet without the shield and not with it (its rollouts test
contacts). Every wrapper decides, counts and penalises
alike; bad input names the argument. (The claim in the motion model, over random and
adversarial streams: test_shield_motion_model.py.)
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401
from fovgym.core.errors import ConfigError
from fovgym.envs.contact import obstacle_rectangles
from fovgym.planners import StraightLinePlanner
from fovgym.shield import LEVEL_PASSED, RNAShield, ShieldConfig, ShieldCore, motion_of, shield_batch
from fovgym.testing.action_streams import Aims, at_obstacle, towards_nearest

SHIPPED = ("paper_sim", "paper_experiment", "tilted_acute", "tilted_obtuse", "three_markers", "occluded_corridor")
RANDOM_CFG = {"layout": {"pool_size": 4}}
RANDOM_V1_CFG = {"layout": {"pool_size": 8}}     # 4 v1 layouts leave the generator no start-goal pair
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


class AtObstacle:
    """Full speed at the centre of the nearest obstacle the robot can hit (PyBullet env)."""

    def __init__(self, env) -> None:
        self.env = env.unwrapped

    def act(self, obs=None) -> np.ndarray:
        u = self.env
        st = u.world.state()
        pose = np.array([[st.x, st.y, st.yaw]])
        centres = obstacle_rectangles(u.scenario, u.config.world_config())[0][None, :, :2]
        aims = Aims(np.zeros((1, 2)), towards_nearest(pose, centres, np.ones(centres.shape[:2], dtype=bool)))
        return at_obstacle(np.random.default_rng(0), pose, aims, 2)[0].astype(np.float32)


def _episode(env, act, seed: int) -> dict:
    obs, info = env.reset(seed=seed)
    start_safe = bool(env.shield.backup_safe(env.unwrapped)[0]) if isinstance(env, RNAShield) else None
    costs, shield = [], 0.0
    while True:
        obs, _, term, trunc, info = env.step(act(obs))
        costs.append(info["cost"])
        shield += info.get("shield", 0.0)
        if term or trunc:
            break
    return {"start_safe": start_safe, "out_of_view": int(np.sum(costs)), "shield": shield, "steps": len(costs),
            "collision": bool(info["collision"] or info["out_of_workspace"])}


# CI runs two cases (a v0 and an occluded v1 scenario); the other ten are slow (CI keeps under
# 10 min; `python -m pytest -m slow` runs them)
@pytest.mark.parametrize("scenario,env_id", [
    pytest.param(scenario, env_id, marks=() if (scenario, env_id) in {("paper_sim", "fovgym/FovNav-v0"),
                                                                     ("occluded_corridor", "fovgym/FovNav-v1")}
                 else pytest.mark.slow)
    for scenario in SHIPPED for env_id in ("fovgym/FovNav-v0", "fovgym/FovNav-v1")])
def test_shielded_straight_line_keeps_every_point_in_view_on_shipped_scenarios(scenario, env_id):
    env = RNAShield(gym.make(env_id, scenario=scenario, max_episode_steps=MAX_STEPS))
    planner = StraightLinePlanner(env.unwrapped)
    assert env.unwrapped is env.env.unwrapped and planner.env is env.unwrapped
    for seed in range(2):
        planner.reset()
        ep = _episode(env, planner.act, seed)
        assert ep["start_safe"], f"{scenario} seed {seed} starts outside the safe set"
        assert ep["out_of_view"] == 0, f"{scenario} seed {seed}: {ep}"
    env.close()


def test_unshielded_straight_line_loses_points_where_the_shielded_one_does_not():
    """The failing case: the same episodes without the shield leave the view."""
    lost = 0
    for scenario in ("paper_sim", "three_markers"):
        env = gym.make("fovgym/FovNav-v0", scenario=scenario, max_episode_steps=MAX_STEPS)
        planner = StraightLinePlanner(env.unwrapped)
        for seed in range(2):
            planner.reset()
            lost += _episode(env, planner.act, seed)["out_of_view"]
        env.close()
    assert lost > 20


@pytest.mark.parametrize("env_id", ["fovgym/FovNav-v1", pytest.param("fovgym/FovNav-v0", marks=pytest.mark.slow)])
def test_driving_at_a_box_crashes_unshielded_and_not_shielded(env_id):
    """occluded_corridor's boxes, PyBullet's own contacts: the shield's contact test (the
    batched env's footprints, obstacles grown by ``clearance``) keeps the robot off them."""
    for shielded in (False, True):
        base = gym.make(env_id, scenario="occluded_corridor", max_episode_steps=MAX_STEPS)
        env = RNAShield(base) if shielded else base
        ep = _episode(env, AtObstacle(env).act, 0)
        assert ep["collision"] is not shielded, f"shielded={shielded}: {ep}"
        if shielded:
            assert ep["start_safe"] and ep["out_of_view"] == 0 and ep["shield"] > 0, ep
        env.close()


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
@pytest.mark.parametrize("env_id,config", [("fovgym/FovNavRandom-v0", RANDOM_CFG),
                                           pytest.param("fovgym/FovNavRandom-v1", RANDOM_V1_CFG,
                                                        marks=pytest.mark.slow)])
def test_shielded_policies_keep_the_view_on_random_layouts(env_id, config):
    env = RNAShield(gym.make(env_id, config=config, max_episode_steps=MAX_STEPS))
    planner = StraightLinePlanner(env.unwrapped)
    checked, interventions = 0, 0.0
    for seed in range(6):
        planner.reset()
        for act in (planner.act, HeldRandom(seed).act):
            ep = _episode(env, act, seed)
            if not ep["start_safe"]:
                continue
            checked += 1
            interventions += ep["shield"]
            assert ep["out_of_view"] == 0, f"seed {seed}: {ep}"
    assert checked >= 9 and interventions > 0            # the shield did act
    env.close()
    raw = gym.make(env_id, config=config, max_episode_steps=MAX_STEPS)
    plain = StraightLinePlanner(raw.unwrapped)
    unshielded_lost = 0
    for seed in range(6):
        plain.reset()
        unshielded_lost += _episode(raw, plain.act, seed)["out_of_view"]
    assert unshielded_lost > 0
    raw.close()


def test_a_safe_action_passes_unchanged():
    env = RNAShield(gym.make("fovgym/FovNav-v0", scenario="paper_sim"))
    env.reset(seed=0)
    a = np.array([0.3, -0.2], np.float32)
    safe, res = env.shield_action(a)
    assert res.margin[0] >= 10.0
    assert res.level[0] == LEVEL_PASSED and np.array_equal(safe, a)
    env.close()


def test_bad_input_names_the_argument():
    with pytest.raises(ConfigError, match="angle_marign"):
        ShieldConfig.read({"angle_marign": 0.1})
    with pytest.raises(ConfigError, match="angle_margin"):
        ShieldConfig.read({"angle_margin": -1.0})
    env = RNAShield(gym.make("fovgym/FovNav-v0", scenario="paper_sim"))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="actions"):
        env.shield.decide(env.env, np.array([[np.nan, 0.0]]))
    with pytest.raises(ConfigError, match="backup_steps"):
        ShieldCore(motion_of(env), {"backup_steps": 1})
    with pytest.raises(TypeError, match="batched"):
        shield_batch(env, np.zeros((1, 2)))
    with pytest.raises(TypeError, match="fovgym env"):
        RNAShield(gym.make("CartPole-v1"))
    env.close()


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_every_wrapper_shields_counts_and_penalises_alike():
    """The SB3 VecEnv wrapper over two PyBullet envs, RNAShield on each of the same two envs
    and ShieldedPolicy give the same actions, penalised rewards, flags and counts: they
    share one core (fovgym.shield.Shield)."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from fovgym.rl.policy_specs import ShieldedPolicy
    from fovgym.rl.sb3_shield import VecRNAShield

    settings = ShieldConfig(penalty=0.5)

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
