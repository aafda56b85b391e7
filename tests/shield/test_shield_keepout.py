"""The shield's rollouts end a plan at a contact or outside the workspace (both end the
episode): the same predicted states, scored with and without the keep-out terms."""

from __future__ import annotations

import copy
import dataclasses

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401
from fovgym.envs.contact import touching
from fovgym.shield import EnvReader, RobotStates, ShieldConfig, rollout

FAR = (-1e3, -1e3, 1e3, 1e3)


def _reader():
    env = gym.make_vec("fovgym/FovNavRandom-v1", num_envs=1, vectorization_mode="vector_entry_point",
                       config={"layout": {"pool_size": 8}})
    env.reset(seed=3)
    return env, EnvReader(env, ShieldConfig())


def _states(model, x, y, yaw, v) -> RobotStates:
    k = len(x)
    z = np.zeros(k)
    return RobotStates(np.asarray(x, float), np.asarray(y, float), np.full(k, yaw), np.full(k, v), z.copy(),
                       z.copy(), np.full(k, 0.3), np.zeros(k, dtype=np.int64))


def test_a_plan_that_leaves_the_workspace_is_unsafe():
    env, reader = _reader()
    model, _, _ = reader.read()
    xmin, ymin, xmax, ymax = model.workspace
    m = model.motion
    ys = np.linspace(ymin + 0.5, ymax - 0.5, 40)
    # full speed towards +x, 5 cm inside the edge: braking cannot stop before it
    st = _states(model, np.full(ys.shape, xmax - 0.05), ys, 0.0, m.max_linear_speed)
    forward = np.tile([1.0, 0.0], (len(ys), 1))
    kept, _ = rollout(model, st, forward, 6)
    unbounded = dataclasses.replace(model, workspace=FAR)
    free, _ = rollout(unbounded, st, forward, 6)
    finite = np.isfinite(free)
    assert finite.sum() >= 5, "no test position whose plan is viewable without the workspace term"
    assert np.all(kept[finite] == -np.inf)
    # the same positions at rest, 0.5 m inside: the workspace term does not fire
    rest = _states(model, np.full(ys.shape, xmax - 0.5), ys, 0.0, 0.0)
    a, _ = rollout(model, rest, np.zeros((len(ys), 2)), 6)
    b, _ = rollout(unbounded, rest, np.zeros((len(ys), 2)), 6)
    np.testing.assert_array_equal(a, b)
    env.close()


def test_a_plan_that_touches_an_obstacle_is_unsafe():
    """occluded_corridor's boxes (FOV model, so the view does not hide the contact term):
    robots on a ring around each box, head on the best view, at full speed at its centre."""
    env = gym.make_vec("fovgym/FovNav-v0", num_envs=1, vectorization_mode="vector_entry_point",
                       scenario="occluded_corridor")
    env.reset(seed=0)
    model, _, _ = EnvReader(env, ShieldConfig()).read()
    bank = model.bank
    rects = bank.rects[0][bank.rect_valid[0]]
    assert len(rects) > 0, "the scenario has no obstacle"
    # rings of radii around each box, heading at its centre; kept: clear of the grown boxes
    # at the start, but within 3 cm of that (braking from full speed takes longer)
    a, r = np.meshgrid(np.linspace(0, 2 * np.pi, 36, endpoint=False), np.linspace(0.1, 1.0, 91))
    a, r = a.ravel(), r.ravel()
    x = np.concatenate([cx + (np.hypot(hx, hy) + r) * np.cos(a) for cx, cy, hx, hy, _ in rects])
    y = np.concatenate([cy + (np.hypot(hx, hy) + r) * np.sin(a) for cx, cy, hx, hy, _ in rects])
    heading = np.tile(a + np.pi, len(rects))
    slot = np.zeros(len(x), dtype=np.int64)
    pan, tilt = bank.best_view(slot, x, y)
    st = RobotStates(x, y, heading, np.full(len(x), model.motion.max_linear_speed), np.zeros(len(x)),
                     pan - heading, tilt, slot)
    near = dataclasses.replace(model, clearance=model.clearance + 0.03)
    close = ~touching(x, y, heading, model.robot, *model.obstacles(slot)) & \
        touching(x, y, heading, near.robot, *near.obstacles(slot)) & ~model.outside(x, y)
    st = st.take(np.flatnonzero(close))
    forward = np.tile([1.0, 0.0], (len(st.x), 1))
    kept, _ = rollout(model, st, forward, 6)
    without = copy.copy(bank)
    without.rect_valid = np.zeros_like(bank.rect_valid)
    free, _ = rollout(dataclasses.replace(model, bank=without), st, forward, 6)
    candidates = np.isfinite(free)
    assert candidates.sum() >= 5, "no ring position whose plan is viewable without the contact term"
    assert np.all(kept[candidates] == -np.inf)
    env.close()
