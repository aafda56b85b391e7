"""BatchedPursuit gives PurePursuit's commands on the same paths and poses, robot by robot."""

from __future__ import annotations

import numpy as np

from fovgym.control.batched_pursuit import BatchedPursuit
from fovgym.control.follower import PurePursuit


def _paths(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = []
    for i in range(n):
        k = 1 + i % 6                                   # a lone goal, a segment, ... six waypoints
        steps = rng.normal(0.0, 1.0, (k, 2)) * rng.uniform(0.2, 1.5)
        out.append(np.cumsum(steps, axis=0))
    return out


def test_batched_commands_equal_pure_pursuit_along_unicycle_rollouts():
    rng = np.random.default_rng(0)
    n, dt = 24, 0.1
    paths = _paths(rng, n)
    batched = BatchedPursuit(n, 6, 1.0, 1.5, lookahead=0.3, goal_tolerance=0.1)
    singles = [PurePursuit(p, 1.0, 1.5, lookahead=0.3, goal_tolerance=0.1) for p in paths]
    for i, p in enumerate(paths):
        batched.set_path(i, p)
    x = np.array([p[0, 0] for p in paths]) + rng.normal(0, 0.2, n)
    y = np.array([p[0, 1] for p in paths]) + rng.normal(0, 0.2, n)
    yaw = rng.uniform(-np.pi, np.pi, n)
    for step in range(150):
        v, omega = batched.command(x, y, yaw)
        want = np.array([s.command(x[i], y[i], yaw[i]) for i, s in enumerate(singles)])
        np.testing.assert_allclose(v, want[:, 0], rtol=0, atol=1e-9, err_msg=f"step {step}")
        np.testing.assert_allclose(omega, want[:, 1], rtol=0, atol=1e-9, err_msg=f"step {step}")
        np.testing.assert_array_equal(batched.done, [s.done for s in singles])
        # an imperfect unicycle: the followers see poses off their own commands
        x += v * np.cos(yaw) * dt + rng.normal(0, 0.01, n)
        y += v * np.sin(yaw) * dt + rng.normal(0, 0.01, n)
        yaw += omega * dt
    assert batched.done.sum() >= n // 2


def test_a_new_path_restarts_one_robot_only():
    paths = _paths(np.random.default_rng(1), 3)
    batched = BatchedPursuit(3, 6, 1.0, 1.5)
    for i, p in enumerate(paths):
        batched.set_path(i, p)
    starts = np.array([p[0] for p in paths])
    batched.command(starts[:, 0] + 0.05, starts[:, 1], np.zeros(3))
    before = batched.progress.copy()
    batched.set_path(1, paths[2])
    assert batched.progress[1] == 0.0 and batched.progress[0] == before[0]
    np.testing.assert_array_equal(batched.points[1, :len(paths[2])], paths[2])
