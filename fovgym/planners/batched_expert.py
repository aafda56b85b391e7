"""The RNA planner as the expert of a native batched env (:class:`fovgym.envs.vector.FovNavVectorEnv`):
the same plans as :class:`fovgym.planners.RNAPlanner`, followed by one vectorised pure pursuit
(:class:`fovgym.control.batched_pursuit.BatchedPursuit`) for every sub-env.

A sub-env gets a plan when its episode starts (its step count is 0): the shortest path from
its start around its layout's region, on the layout's free space, which is built once per
layout and kept with the layout's region (:meth:`fovgym.geometry.rna.RNARegion.memo`), so a
new episode costs one graph query. A goal inside the region raises (tested on the region's
polygon, not by the PyBullet planner's exact best view: the layouts draw goals a clearance
outside it). Frames and units: world, m, rad, s. The PyBullet planner's
contact guard is not applied here, so an episode that starts beside a box can end on it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from fovgym.control.batched_pursuit import BatchedPursuit
from fovgym.control.paths import NoPathError
from fovgym.planners.env_planners import RNAPlannerConfig, planner_free_space

if TYPE_CHECKING:
    from fovgym.envs.vector import FovNavVectorEnv

MAX_WAYPOINTS = 64
"""The longest plan (waypoints) the expert follows; a longer one raises."""


class BatchedRNAExpert:
    """The RNA planner's actions for every sub-env of a native batched FovNav env.

    Args:
        venv: the batched env (``gym.make_vec(id, vectorization_mode="vector_entry_point")``),
            with a 2-dimensional action (the head follows the env's tracker).
        settings: the planner's tuning (:class:`~fovgym.planners.RNAPlannerConfig`).

    Raises (from :meth:`act`): :class:`~fovgym.control.paths.NoPathError` naming the sub-env
    when its episode has no path.
    """

    name = "rna_planner"

    def __init__(self, venv: "FovNavVectorEnv", settings: RNAPlannerConfig | None = None) -> None:
        self.env = getattr(venv, "unwrapped", venv)
        for attr in ("scenarios", "num_envs", "single_action_space"):
            if not hasattr(self.env, attr):
                raise TypeError(f"BatchedRNAExpert: expected a native batched FovNav env (with .{attr}), "
                                f"got {type(self.env).__name__}")
        if tuple(self.env.single_action_space.shape) != (2,):
            raise ValueError("BatchedRNAExpert: expected a batched env with actions (v, omega), got shape "
                             f"{tuple(self.env.single_action_space.shape)}; the head must follow the env's tracker")
        self.settings = settings or RNAPlannerConfig()
        limits = self.env.config.world_config()
        self._limits = np.array([limits.max_linear_speed, limits.max_yaw_rate])
        self.pursuit = BatchedPursuit(self.env.num_envs, MAX_WAYPOINTS, limits.max_linear_speed, limits.max_yaw_rate,
                                      lookahead=self.settings.lookahead, settings=self.settings.pursuit)
        self._planned_for: list[tuple | None] = [None] * self.env.num_envs
        self.plans = 0
        """Plans made so far (one per sub-env episode)."""

    def act(self, obs: Any = None) -> np.ndarray:
        """(N, 2) float32 actions in [-1, 1] for the current state of every sub-env (``obs`` is
        not needed: the poses come from the env)."""
        env = self.env
        x, y, yaw = env.robot_poses
        for i in np.flatnonzero(env.episode_steps == 0):
            self._plan(int(i), float(x[i]), float(y[i]))
        v, omega = self.pursuit.command(x, y, yaw)
        return np.clip(np.stack([v, omega], axis=1) / self._limits, -1.0, 1.0).astype(np.float32)

    __call__ = act

    def _plan(self, i: int, x: float, y: float) -> None:
        """Sub-env ``i``'s plan from (x, y) m, once per episode."""
        scenario, region = self.env.scenarios[i], self.env.regions[i]
        key = (id(scenario), x, y)
        if self._planned_for[i] == key:
            return
        if region.contains(np.asarray([scenario.goal]))[0]:
            raise NoPathError(f"sub-env {i}: the goal {tuple(scenario.goal)} lies inside the layout's RNA")
        layout = scenario.content_hash(("camera", "markers", "workspace", "obstacles"))
        space = region.memo(("rna planner free space", layout, self.settings),
                            lambda: planner_free_space(scenario, region, self.settings))
        try:
            plan = space.plan((x, y), scenario.goal)
        except NoPathError as exc:
            raise NoPathError(f"sub-env {i}: {exc}") from exc
        self.pursuit.set_path(i, plan.points, goal_tolerance=self.settings.goal_fraction * scenario.goal_tolerance)
        self._planned_for[i] = key
        self.plans += 1
