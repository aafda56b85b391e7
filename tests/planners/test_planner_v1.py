"""The RNA planner under the camera model (FovNav-v1): it plans around the camera-model
region (no extra behind-marker half-planes), reaches the goals of the shipped scenarios and
of random v1 layouts with boxes, and keeps every point visible."""

from __future__ import annotations

import numpy as np
import pytest

import fovgym
from fovgym.envs import FOVNAV_RANDOM_V1_ID, FOVNAV_V1_ID
from fovgym.planners import NoPathError, RNAPlanner
from fovgym.rl.evaluate import evaluate


def _rows(policies, env_id, scenario, seeds, tmp_path, config=None):
    result = evaluate(policies, scenarios=[scenario], seeds=seeds, out=tmp_path, env_id=env_id,
                      env_config=config, figures=False, verbose=False)
    return {row["policy"]: row for row in result.rows}


@pytest.mark.parametrize("name", fovgym.shipped_scenarios())
def test_the_planner_reaches_every_shipped_goal_with_every_point_visible(name, tmp_path):
    rows = _rows(["rna_planner"], FOVNAV_V1_ID, name, [10000, 10001], tmp_path)
    row = rows["rna_planner"]
    assert row["success_rate"] == 1.0 and row["in_view_fraction"] >= 0.995, row


def test_occluded_corridor_the_straight_line_loses_the_markers_and_the_planner_does_not(tmp_path):
    rows = _rows(["rna_planner", "straight"], FOVNAV_V1_ID, "occluded_corridor", [10000, 10001, 10002], tmp_path)
    assert rows["rna_planner"]["success_in_view_rate"] == 1.0
    assert rows["straight"]["in_view_fraction"] < 0.6                   # behind the middle box's shadow


def test_v1_plans_skip_the_behind_marker_half_planes_and_v0_plans_keep_them():
    import shapely

    from fovgym.geometry.rna import exact_rna
    from fovgym.planners.env_planners import RNAPlannerConfig, planner_free_space

    sc = fovgym.load_scenario("paper_sim")
    behind = shapely.Point(-0.5, -2.0)                # behind the markers' plane x = 0, far from them
    fov, camera = exact_rna(sc, resolution=0.1), exact_rna(sc, resolution=0.1, model="camera")
    assert not fov.contains(np.array([[-0.5, -2.0]]))[0] and camera.contains(np.array([[-0.5, -2.0]]))[0]
    for region in (fov, camera):                      # blocked in both: half-plane (v0) or hidden (v1)
        assert not planner_free_space(sc, region, RNAPlannerConfig()).free.covers(behind)
    # with the half-planes switched off, the FOV region leaves it free: the camera model does not
    off = RNAPlannerConfig(avoid_behind_markers=False)
    assert planner_free_space(sc, fov, off).free.covers(behind)
    assert not planner_free_space(sc, camera, off).free.covers(behind)


def test_a_goal_hidden_under_the_camera_model_is_refused():
    doc = {"camera": {"h_fov": 1.1, "v_fov": 0.85, "width": 640, "height": 480, "mount_height": 0.4},
           "markers": [{"center": [0.0, 0.0, 0.5], "normal": [1, 0, 0], "size": 0.4}],
           "obstacles": [{"center": [1.5, 0.0], "size": [0.3, 1.5], "height": 1.5}],
           "workspace": [-1, -4, 5, 4], "start": [3.0, 2.5, 3.14], "goal": [3.0, 0.0]}
    from fovgym.geometry.rna import exact_rna

    sc = fovgym.load_scenario(doc, warn_infeasible=False)
    with pytest.raises(NoPathError, match="under the camera model: feature points"):
        RNAPlanner.plan_for(sc, exact_rna(sc, resolution=0.1, model="camera"))
    RNAPlanner.plan_for(sc, exact_rna(sc, resolution=0.1))          # the FOV-only model sees through the wall


def test_random_v1_layouts_the_planner_reaches_the_goals_in_view(tmp_path):
    rows = _rows(["rna_planner"], FOVNAV_RANDOM_V1_ID, "random", list(range(10000, 10012)), tmp_path)
    row = rows["rna_planner"]
    assert row["success_rate"] >= 11 / 12 and row["in_view_fraction"] >= 0.995, row


@pytest.mark.slow
def test_random_v1_layouts_200_seeds(tmp_path):
    """The issue's measurement: 200 random v1 layouts (about 70 s here): >= 95% of goals with
    >= 99.5% of steps fully visible."""
    rows = _rows(["rna_planner"], FOVNAV_RANDOM_V1_ID, "random", list(range(10000, 10200)), tmp_path)
    row = rows["rna_planner"]
    assert row["success_rate"] >= 0.95 and row["in_view_fraction"] >= 0.995, row
