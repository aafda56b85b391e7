"""Every shipped scenario loads, and the properties their files claim hold."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import fovgym
from fovgym.geometry.rna import analytic_rna, exact_rna


@pytest.mark.parametrize("name", fovgym.shipped_scenarios())
def test_shipped_scenario_has_start_and_goal_outside_rna_and_a_way_around(name):
    sc = fovgym.load_scenario(name)
    region = exact_rna(sc, resolution=0.1)
    assert not region.contains(np.array([sc.start[:2], sc.goal])).any()
    free = shapely.box(*sc.workspace).difference(region.rna)
    part = [g for g in shapely.get_parts(free) if g.covers(shapely.Point(sc.start[:2]))]
    assert part and part[0].covers(shapely.Point(sc.goal)), "no path around RNA inside the workspace"


def test_paper_sim_straight_line_crosses_rnh_then_rnv():
    sc = fovgym.load_scenario("paper_sim")
    region = exact_rna(sc, resolution=0.05)
    line = shapely.LineString([sc.start[:2], sc.goal])

    def entry(geom) -> float:
        crossing = line.intersection(geom)
        assert not crossing.is_empty
        return min(line.project(shapely.Point(c)) for c in shapely.get_coordinates(crossing))

    assert line.intersection(region.rnh).length > 1.0
    assert line.intersection(region.rnv).length > 1.0
    assert entry(region.rnh) < entry(region.rnv)          # RNH first, as in the paper's Fig. 8


def test_paper_experiment_plans_with_the_tolerance_apertures():
    # the smaller planning apertures make the planned RNA larger than the true one
    sc = fovgym.load_scenario("paper_experiment")
    assert sc.camera.planning_fov == (0.9, 0.75)
    doc = sc.to_dict()
    del doc["camera"]["planning_fov"]
    true_region = exact_rna(fovgym.load_scenario(doc), resolution=0.1)
    planned = exact_rna(sc, resolution=0.1)
    assert planned.rna.area > true_region.rna.area > 0
    assert true_region.rna.difference(planned.rna).area < 0.02 * true_region.rna.area


@pytest.mark.parametrize("name, acute", [("tilted_acute", True), ("tilted_obtuse", False)])
def test_tilted_scenarios_cover_both_inclination_cases(name, acute):
    sc = fovgym.load_scenario(name)
    alpha = sc.markers[0].inclination
    assert (alpha < np.pi / 2) is acute
    assert analytic_rna(sc).rna.area > 0 and exact_rna(sc, resolution=0.1).rna.area > 0


@pytest.mark.parametrize("name", fovgym.shipped_scenarios())
def test_shipped_scenario_start_and_goal_are_outside_the_camera_model_region(name):
    # the v1 ids use the same files: their start and goal must see every point too
    sc = fovgym.load_scenario(name)
    region = exact_rna(sc, resolution=0.1, model="camera")
    assert (region.signed_distance(np.array([sc.start[:2], sc.goal])) > 0).all()


def test_occluded_corridor_hides_the_markers_from_the_straight_line_but_not_from_a_path():
    from fovgym.planners import RNAPlanner

    sc = fovgym.load_scenario("occluded_corridor")
    fov = exact_rna(sc, resolution=0.05)
    camera = exact_rna(sc, resolution=0.05, model="camera")
    line = shapely.LineString([sc.start[:2], sc.goal])
    assert line.intersection(fov.rna).length == 0.0                 # the paper's model sees nothing wrong
    assert line.intersection(camera.rna).length > 2.5                # the middle box's shadow covers it
    assert (camera.signed_distance(np.array([sc.start[:2], sc.goal])) > 0.5).all()   # lit corridors
    plan = RNAPlanner.plan_for(sc, camera)
    path = shapely.LineString(plan.points)
    assert path.intersection(camera.rna).length == 0.0 and plan.length < 1.6 * line.length
