"""The camera model against the PyBullet world's own camera: ray tests from the optical
centre and the segmentation mask of the rendered image (issue: "see what the camera sees")."""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
import shapely
from support import random_occluded_scenario

import fovgym
from fovgym.geometry.camera import project
from fovgym.geometry.detection import DetectionModel
from fovgym.geometry.rna.hidden import hidden_polygons
from fovgym.geometry.visibility import best_view
from fovgym.sim.world import World

GRAZING_DEG = 80.0
"""Points seen more than this far off their plate's normal (but within the detector's limit,
89 deg on paper_sim) are left out of the mask comparison: the plate is a sliver there."""
EDGE = 0.02
"""m: (centre, point) pairs whose centre lies this close to the edge of the point's hidden
region are left out (the model is exact; the world's surfaces are not, to a few mm)."""


WALLED = {"camera": {"h_fov": 1.1, "v_fov": 0.85, "width": 640, "height": 480, "mount_height": 0.4},
          "markers": [{"center": [0.0, 0.0, 0.5], "normal": [1, 0, 0], "size": 0.4}],
          "obstacles": [{"center": [1.5, 0.0], "size": [0.3, 1.5], "height": 1.5}],
          "workspace": [-1, -3, 5, 3], "goal": [0.5, 2.0], "start": [3.0, 0.0, 3.14159]}


def _layouts():
    yield from ((name, fovgym.load_scenario(name)) for name in fovgym.shipped_scenarios())
    yield "walled", fovgym.load_scenario(WALLED, warn_infeasible=False)
    rng = np.random.default_rng(31)
    for i in range(4):
        yield f"random-occluded-{i}", random_occluded_scenario(rng)


LAYOUTS = list(_layouts())


def _poses(scenario, rng, count):
    x0, y0, x1, y1 = scenario.workspace
    done = 0
    while done < count:
        x, y = rng.uniform(x0 + 0.3, x1 - 0.3), rng.uniform(y0 + 0.3, y1 - 0.3)
        if any(o.contains([x, y]) for o in scenario.obstacles):
            continue
        done += 1
        yield x, y


def _far_from_edges(polygons, centre) -> np.ndarray:
    point = shapely.Point(centre[0], centre[1])
    return np.array([shapely.distance(p.boundary, point) >= EDGE for p in polygons])


def line_of_sight(world: World, model: DetectionModel) -> np.ndarray:
    """(N,) bool from PyBullet: the ray from the optical centre reaches each point before it
    hits anything else (its own plate within 2 mm of the plate's plane counts as the point)."""
    centre = np.asarray(world.state().centre)
    body, dist = world.first_hits(model.points)
    unit = (model.points - centre) / np.linalg.norm(model.points - centre, axis=1, keepdims=True)
    hit = centre + unit * np.where(np.isfinite(dist), dist, 0.0)[:, None]
    own = np.array([world.marker_ids[m] for m in model.marker_of])
    on_plate = np.abs(np.einsum("nk,nk->n", hit - model.points, model.normals)) < 2e-3
    return (body == -1) | ((body == own) & on_plate)


def test_first_hits_sees_a_box_and_skips_the_robot():
    with World(fovgym.load_scenario(WALLED, warn_infeasible=False)) as world:
        centre = np.asarray(world.state().centre)
        body, dist = world.first_hits(np.array([[0.0, 0.0, 0.5], [centre[0], centre[1], 0.0]]))
        assert body[0] == world.obstacle_ids[0] and dist[0] == pytest.approx(3.0 - 1.65, abs=0.02)
        assert body[1] in (-1, world.ground_id)                  # straight down: the robot is skipped


@pytest.mark.parametrize("name, scenario", LAYOUTS, ids=[n for n, _ in LAYOUTS])
def test_detectable_agrees_with_pybullet_ray_tests(name, scenario):
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    model = DetectionModel.from_scenario(scenario)
    polygons = hidden_polygons(model, scenario.camera.mount_height, scenario.workspace)
    checked = agreed = hidden_seen = 0
    with World(scenario) as world:
        for x, y in _poses(scenario, rng, 40):
            world.reset(x, y, rng.uniform(-3, 3), rng.uniform(-3, 3), 0.0)
            centre = np.asarray(world.state().centre)
            facing = model.facing(centre[None])[0]
            truth = line_of_sight(world, model) & facing & model.large_enough(centre[None])[0]
            predicted = model.detectable(centre[None])[0]
            far = _far_from_edges(polygons, centre)
            checked += int(far.sum())
            agreed += int((truth == predicted)[far].sum())
            hidden_seen += int((~truth & facing)[far].sum())     # occluded in front of the plate
    assert checked > 100 and agreed >= 0.999 * checked, (checked, agreed)
    if name == "walled":
        assert hidden_seen > 20         # the wall really hides points from the front: the test can fail


@pytest.mark.parametrize("name, scenario", LAYOUTS[:3] + LAYOUTS[-2:], ids=[n for n, _ in LAYOUTS[:3] + LAYOUTS[-2:]])
def test_visible_agrees_with_the_segmentation_mask(name, scenario):
    """At each point's pixel the mask shows the point's marker exactly when the model calls
    the point visible (detectable and in the image), away from shadow and image edges."""
    rng = np.random.default_rng(zlib.crc32(f"{name}-seg".encode()))
    model = DetectionModel.from_scenario(scenario)
    polygons = hidden_polygons(model, scenario.camera.mount_height, scenario.workspace)
    checked = agreed = 0
    with World(scenario) as world:
        cam = world.camera_at(320)
        for x, y in _poses(scenario, rng, 25):
            h = scenario.camera.mount_height
            bv = best_view(scenario.camera, model.points, np.array([[x, y, h]]))
            tilt = float(np.clip(bv.tilt[0] + rng.normal(0, 0.1), *scenario.camera.tilt_limits))
            world.reset(x, y, rng.uniform(-3, 3), bv.pan[0] + rng.normal(0, 0.15), tilt)
            state = world.state()
            centre = np.asarray(state.centre)
            uv = project(cam, model.points, centre, state.pan, state.tilt)
            inside = (uv[:, 0] >= 3) & (uv[:, 0] <= cam.width - 3) & (uv[:, 1] >= 3) & (uv[:, 1] <= cam.height - 3)
            outside = (uv[:, 0] < -3) | (uv[:, 0] > cam.width + 3) | (uv[:, 1] < -3) | (uv[:, 1] > cam.height + 3)
            mask = world.segmentation(320)
            own = np.array([world.marker_ids[m] for m in model.marker_of])
            cols = np.clip(uv[:, 0], 0, cam.width - 1).astype(int)
            rows = np.clip(uv[:, 1], 0, cam.height - 1).astype(int)
            on_marker = inside & (mask[rows, cols] == own)
            # the mask shows a plate also beyond the detector's view angle: apply those limits
            truth = on_marker & model.facing(centre[None])[0] & model.large_enough(centre[None])[0]
            visible = model.detectable(centre[None])[0] & inside
            # at a grazing view the plate is a few pixels wide and its edge runs through the point
            d = centre - model.points
            grazing = np.einsum("nk,nk->n", d, model.normals) < math.cos(math.radians(GRAZING_DEG)) * \
                np.linalg.norm(d, axis=1)
            use = _far_from_edges(polygons, centre) & (inside | outside) & ~(grazing & model.facing(centre[None])[0])
            checked += int(use.sum())
            agreed += int((truth == visible)[use].sum())
    assert checked > 50 and agreed >= 0.999 * checked, (checked, agreed)
