"""How the shield treats the head part of an env's action, one small class per head control
of :mod:`fovgym.envs.head`: the tracker head (no head action), the agent's head (its rates
on the policy's step; a replaced action hands the head back to the tracker's rates) and the
residual head (the agent's correction added to the tracker's; a replaced action sets it to 0).
Rates in rad/s (pan joint rate, tilt rate), head actions normalised by the joint speed limits.
"""

from __future__ import annotations

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.shield.rollout import RobotStates, ViewModel, tracker_rates
from fovgym.sim.motion import step_base


def first_step_tracker(model: ViewModel, states: RobotStates, base_actions: np.ndarray) -> np.ndarray:
    """(K, 2) the tracker's (pan joint, tilt) rates, rad/s, on the step of ``base_actions``
    (K, 2) normalised (v, omega) from ``states``."""
    m = model.motion
    end = RobotStates(*(np.array(x, dtype=np.float64) for x in (states.x, states.y, states.yaw, states.v,
                                                               states.omega, states.pan_joint, states.tilt)),
                      slot=states.slot)
    step_base(m, end.x, end.y, end.yaw, end.v, end.omega, base_actions[:, 0] * m.max_linear_speed,
              base_actions[:, 1] * m.max_yaw_rate, out=(end.x, end.y, end.yaw, end.v, end.omega))
    pan_rate, tilt_rate, _ = tracker_rates(model, end, states.yaw, wrap_angle(states.yaw + states.pan_joint))
    return np.stack([pan_rate, tilt_rate], axis=1)


class HeadRule:
    """Base: the tracker drives the head; actions are (v, omega)."""

    action_dim = 2

    def policy_rates(self, model: ViewModel, states: RobotStates, actions: np.ndarray) -> np.ndarray | None:
        """(K, 2) head rates of the policy's step (clipped actions (K, action_dim)); None: the tracker's."""
        return None

    def replacement_head(self, model: ViewModel, states: RobotStates, base_actions: np.ndarray) -> np.ndarray:
        """(K, action_dim - 2) head part of a replacement action, under which the env's head
        moves as the tracker's would."""
        return np.zeros((len(base_actions), 0))


class AgentHeadRule(HeadRule):
    """The agent drives the head (``action.head: agent``): its rates are action[2:] times the limits."""

    action_dim = 4

    def policy_rates(self, model: ViewModel, states: RobotStates, actions: np.ndarray) -> np.ndarray | None:
        return actions[:, 2:4] * np.array([model.motion.max_pan_rate, model.motion.max_tilt_rate])

    def replacement_head(self, model: ViewModel, states: RobotStates, base_actions: np.ndarray) -> np.ndarray:
        limits = np.array([model.motion.max_pan_rate, model.motion.max_tilt_rate])
        return np.clip(first_step_tracker(model, states, base_actions) / limits, -1.0, 1.0)


class ResidualHeadRule(HeadRule):
    """The agent corrects the tracker (``action.head: residual``): rates clip(tracker + action[2:] x limits)."""

    action_dim = 4

    def policy_rates(self, model: ViewModel, states: RobotStates, actions: np.ndarray) -> np.ndarray | None:
        limits = np.array([model.motion.max_pan_rate, model.motion.max_tilt_rate])
        return np.clip(first_step_tracker(model, states, actions[:, :2]) + actions[:, 2:4] * limits, -limits, limits)

    def replacement_head(self, model: ViewModel, states: RobotStates, base_actions: np.ndarray) -> np.ndarray:
        return np.zeros((len(base_actions), 2))
