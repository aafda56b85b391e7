"""The planners' contact guard: a command whose prediction touches a box is replaced by a clear
one, a clear command passes unchanged (the guard is inert away from boxes)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fovgym.geometry.scenario import Obstacle, load_scenario
from fovgym.planners.contact_guard import ContactGuard
from fovgym.sim.config import WorldConfig
from fovgym.sim.world import RobotState


def _state(x: float, y: float, yaw: float) -> RobotState:
    return RobotState(x=x, y=y, yaw=yaw, v=0.0, omega=0.0, pan=yaw, tilt=0.0, pan_joint=0.0, tilt_joint=0.0,
                      centre=np.array([x, y, 0.5]), time=0.0)


def _guard_with_box_behind() -> tuple[ContactGuard, RobotState]:
    """paper_sim's scenario without its markers and one wall 0.01-0.07 m behind the rear of a
    robot at (0, 0) facing +x: the rear clears it driving, not turning on the spot (the rear
    corners swing out to 0.39 m)."""
    scenario = load_scenario("paper_sim")
    wall = Obstacle(center=np.array([-0.39, 0.0]), size=np.array([0.06, 0.6]), yaw=0.0, height=0.5)
    scenario = replace(scenario, markers=scenario.markers[:0], obstacles=(wall,))
    return ContactGuard(scenario, WorldConfig()), _state(0.0, 0.0, 0.0)


def test_a_turn_on_the_spot_into_a_box_is_replaced_by_a_clear_command():
    guard, state = _guard_with_box_behind()
    passed, _ = guard.clear(state, np.array([[0.0, 1.5], [0.0, -1.5]]))
    assert (passed < guard.checks).all()                      # either turn swings the rear into the wall
    v, omega = guard.command(state, 0.0, 1.5, target=np.array([0.0, 1.0]))
    assert guard.interventions == 1 and (v, omega) != (0.0, 1.5)
    passed, _ = guard.clear(state, np.array([[v, omega]]))
    assert passed[0] == guard.checks


def test_a_clear_command_passes_unchanged():
    guard, state = _guard_with_box_behind()
    assert guard.command(state, 1.0, 0.2, target=np.array([2.0, 0.0])) == (1.0, 0.2)
    far = _state(3.0, 3.0, 0.0)
    assert guard.command(far, 0.0, 1.5, target=np.array([3.0, 4.0])) == (0.0, 1.5)
    assert guard.interventions == 0
