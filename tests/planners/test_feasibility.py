"""A start or goal inside RNA is named: a warning on load, NoPathError from the planner."""

from __future__ import annotations

import gymnasium as gym
import pytest

import fovgym
from fovgym.geometry.scenario import ScenarioWarning
from fovgym.planners import NoPathError, RNAPlanner

INSIDE_RNA = [0.46, 1.65]       # 1.18 m deep inside paper_sim's exact RNA (in front of the marker)


def paper_sim_with(**changes) -> dict:
    data = fovgym.load_scenario("paper_sim").to_dict()
    data.update(changes)
    return data


@pytest.mark.parametrize("key", ["start", "goal"])
def test_loading_a_scenario_with_start_or_goal_inside_rna_warns(key):
    value = [*INSIDE_RNA, 0.0] if key == "start" else INSIDE_RNA
    with pytest.warns(ScenarioWarning, match=rf"{key}: lies inside RNA"):
        fovgym.load_scenario(paper_sim_with(**{key: value}))


def test_the_shipped_scenarios_load_without_a_feasibility_warning(recwarn):
    for name in fovgym.shipped_scenarios():
        fovgym.load_scenario(name)
    assert not [w for w in recwarn if issubclass(w.category, ScenarioWarning)]


def test_the_rna_planner_refuses_a_goal_inside_rna():
    with pytest.warns(ScenarioWarning):
        env = gym.make("fovgym/FovNav-v0", scenario=paper_sim_with(goal=INSIDE_RNA),
                       config={"rna": {"resolution": 0.1}})
    try:
        env.reset(seed=0)
        planner = RNAPlanner(env.unwrapped)
        with pytest.raises(NoPathError, match="goal .* lies inside RNA"):
            planner.act()
    finally:
        env.close()
