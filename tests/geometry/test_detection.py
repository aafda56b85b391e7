"""The camera model's geometry: which points are detectable (fovgym.geometry.detection), where they
are hidden (fovgym.geometry.rna.hidden), and the regions under model="camera"."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from support import random_occluded_scenario

import fovgym
from fovgym.geometry.detection import DetectionConfig, DetectionModel, VisibilityModel, detectable
from fovgym.geometry.rna import analytic_rna, conservative_rna, exact_rna
from fovgym.geometry.rna.hidden import hidden_polygons, hidden_region
from fovgym.geometry.visibility import detectable as contract_detectable

# the issue's scenario: one marker at the origin facing +x
ONE_MARKER = {"camera": {"h_fov": 1.1, "v_fov": 0.85, "width": 640, "height": 480, "mount_height": 0.4,
                         "tilt_limits": [-1.2, 1.2]},
              "markers": [{"center": [0.0, 0.0, 0.5], "normal": [1, 0, 0], "size": 0.4, "points": 5}],
              "workspace": [-5, -5, 5, 5], "goal": [-3.0, 2.0], "start": [3.0, 0.0, 3.14159]}
WALL = {"center": [1.5, 0.0], "size": [0.3, 1.5], "height": 1.5}


def load(doc: dict, **changes) -> fovgym.Scenario:
    return fovgym.load_scenario({**doc, **changes}, warn_infeasible=False)


def brute_force_detectable(scenario: fovgym.Scenario, centres: np.ndarray, samples: int = 4000) -> np.ndarray:
    """The three tests written out independently: angles by arccos, occlusion by sampling
    each segment densely and asking every box whether a sample lies strictly inside."""
    model = DetectionModel.from_scenario(scenario)
    out = np.ones((len(centres), len(model.points)), dtype=bool)
    s = (np.arange(samples) + 0.5) / samples
    for i, c in enumerate(centres):
        for j, p in enumerate(model.points):
            d = c - p
            angle = math.acos(np.clip(model.normals[j] @ d / np.linalg.norm(d), -1, 1))
            ok = angle <= scenario.detection.max_view_angle + 1e-12 and model.normals[j] @ d > 0
            if scenario.detection.min_marker_px > 0:
                m = model.marker_of[j]
                dm = c - model.marker_centres[m]
                cos_m = model.marker_normals[m] @ dm / np.linalg.norm(dm)
                ok &= model.fx * model.marker_sizes[m] * cos_m / np.linalg.norm(dm) >= scenario.detection.min_marker_px
            along = p + s[:, None] * d
            for _k, box in enumerate(model.boxes):
                if box.distance(p[None])[0] < 1e-3:       # touching occluders are not counted
                    continue
                local = (along - box.centre) @ box.axes.T
                ok &= not np.any(np.all(np.abs(local) < box.half, axis=1))
            out[i, j] = ok
    return out


def test_the_issue_cases_behind_the_marker_and_behind_a_wall():
    behind = load(ONE_MARKER, start=[-3.0, 0.0, 0.0])
    assert not detectable(behind, [[-3.0, 0.0, 0.4]]).any()           # the grey back of the plate
    assert detectable(behind, [[3.0, 0.0, 0.4]]).all()                 # in front, nothing between
    walled = load(ONE_MARKER, obstacles=[WALL])
    assert not detectable(walled, [[3.0, 0.0, 0.4]]).any()             # the blue box fills the view
    assert detectable(walled, [[3.0, 3.0, 0.4]]).all()                 # around the wall
    assert contract_detectable is detectable


def test_view_angle_and_apparent_size_limits():
    sc = load(ONE_MARKER)
    centre = np.array([0.0, 0.0, 0.5])                                  # the marker centre's height
    def at(angle_deg: float, dist: float = 3.0) -> np.ndarray:
        a = math.radians(angle_deg)
        return centre + dist * np.array([math.cos(a), math.sin(a), 0.0])
    model = DetectionModel.from_scenario(sc)
    assert model.facing(np.array([at(74.0)]))[0, 0] and not model.facing(np.array([at(76.0)]))[0, 0]
    wide = load(ONE_MARKER, detection={"max_view_angle": math.pi / 2})
    assert detectable(wide, [at(89.0)])[0, 0] and not detectable(wide, [at(91.0)])[0, 0]
    # apparent size fx s cos(angle) / dist: 100 px at 0 deg means dist = fx * 0.4 / 100
    fx = sc.camera.fx
    limit = fx * 0.4 / 100.0
    small = load(ONE_MARKER, detection={"min_marker_px": 100.0})
    ok = detectable(small, [at(0.0, limit * 0.99), at(0.0, limit * 1.01), at(60.0, 0.5 * limit * 0.99),
                            at(60.0, 0.5 * limit * 1.01)])
    assert ok.all(axis=1).tolist() == [True, False, True, False]       # the whole marker at once


def test_other_plates_hide_points_and_a_flush_mounting_does_not():
    doc = dict(ONE_MARKER, markers=[ONE_MARKER["markers"][0],
                                    {"center": [1.0, 0.0, 0.5], "normal": [1, 0, 0], "size": 0.6, "points": 4}])
    sc = load(doc)
    seen = detectable(sc, [[3.0, 0.0, 0.5]])[0]
    assert not seen[:5].any() and seen[5:].all()       # the front plate hides the one behind it
    # a marker mounted flush on a box's face is seen from the front, not through the box
    flush = load(ONE_MARKER, obstacles=[{"center": [-0.5, 0.0], "size": [1.0, 2.0], "height": 1.2}])
    assert detectable(flush, [[3.0, 0.5, 0.4]]).all()
    assert not detectable(flush, [[-3.0, 0.0, 0.4]]).any()


@pytest.mark.parametrize("seed", range(6))
def test_detectable_against_brute_force_segments(seed):
    rng = np.random.default_rng(100 + seed)
    detection = [None, {"max_view_angle": math.pi / 2}, {"min_marker_px": 60.0},
                 {"max_view_angle": 0.8, "min_marker_px": 30.0}][seed % 4]
    sc = random_occluded_scenario(rng, detection)
    h = sc.camera.mount_height
    centres = np.column_stack([rng.uniform(-5, 5, 60), rng.uniform(-5, 5, 60), np.full(60, h)])
    fast = detectable(sc, centres)
    slow = brute_force_detectable(sc, centres)
    # sampled segments can step over a sliver of a box that the slab test sees: allow a few
    # disagreements, and only where the fast test says "hidden"
    assert (fast & ~slow).sum() == 0
    assert (~fast & slow).sum() <= max(1, fast.size // 500)


def grid_against_polygons(scenario: fovgym.Scenario, nodes: int = 200, tolerance: float = 1e-3) -> tuple[int, int]:
    """(checked, wrong): detectable() at cell centres of a nodes x nodes grid against the
    hidden polygons; a disagreement within ``tolerance`` m of the polygon's boundary is a
    chord of a traced curve, not counted (only disagreeing nodes are measured)."""
    model = DetectionModel.from_scenario(scenario)
    polygons = hidden_polygons(model, scenario.camera.mount_height, scenario.workspace)
    x0, y0, x1, y1 = scenario.workspace
    gx, gy = np.meshgrid(x0 + (np.arange(nodes) + 0.5) * (x1 - x0) / nodes,
                         y0 + (np.arange(nodes) + 0.5) * (y1 - y0) / nodes)
    centres = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, scenario.camera.mount_height)])
    seen = model.detectable(centres)
    checked = wrong = 0
    for j, polygon in enumerate(polygons):
        differs = shapely.contains_xy(polygon, centres[:, 0], centres[:, 1]) == seen[:, j]
        near = shapely.distance(polygon.boundary, shapely.points(centres[differs, :2])) < tolerance
        checked += len(centres) - int(near.sum())
        wrong += int((~near).sum())
    return checked, wrong


@pytest.mark.parametrize("name", fovgym.shipped_scenarios())
def test_hidden_polygons_match_detectable_on_the_shipped_scenarios(name):
    checked, wrong = grid_against_polygons(fovgym.load_scenario(name))
    assert checked > 0.99 * 200 * 200 * len(fovgym.load_scenario(name).feature_points()) and wrong == 0


@pytest.mark.parametrize("seed", range(8))
def test_hidden_polygons_match_detectable_with_obstacles_and_limits(seed):
    rng = np.random.default_rng(200 + seed)
    detection = [None, {"max_view_angle": math.pi / 2}, {"min_marker_px": 60.0}, {"max_view_angle": 0.8}][seed % 4]
    checked, wrong = grid_against_polygons(random_occluded_scenario(rng, detection), nodes=150)
    assert checked > 0 and wrong == 0


def test_hidden_region_against_brute_force_on_a_grid():
    # the region, not just the per-point pieces, against the independent brute force
    rng = np.random.default_rng(7)
    sc = random_occluded_scenario(rng, obstacles=(2, 4))
    region = hidden_region(sc, use_cache=False)
    h = sc.camera.mount_height
    gx, gy = np.meshgrid(np.linspace(-4.95, 4.95, 23), np.linspace(-4.95, 4.95, 23))
    centres = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, h)])
    truth = ~brute_force_detectable(sc, centres, samples=2000).all(axis=1)
    inside = shapely.contains_xy(region, centres[:, 0], centres[:, 1])
    near = shapely.distance(region.boundary, shapely.points(centres[:, :2])) < 0.01
    assert (inside == truth)[~near].all()


def test_camera_model_regions_are_the_fov_region_and_the_hidden_one():
    sc = load(ONE_MARKER, obstacles=[WALL])
    fov = exact_rna(sc, resolution=0.1)
    cam = exact_rna(sc, resolution=0.1, model="camera")
    assert fov.model == "fov" and fov.hidden.is_empty and cam.model == "camera"
    assert exact_rna(sc, resolution=0.1, model=VisibilityModel.FOV) is fov or \
        exact_rna(sc, resolution=0.1, model=VisibilityModel.FOV).rna.equals(fov.rna)
    assert cam.rna.symmetric_difference(shapely.union(fov.rna, cam.hidden)).area < 1e-9
    assert cam.rnh.equals(fov.rnh) and cam.rnv.equals(fov.rnv)
    assert cam.contains(np.array([[3.0, 0.0], [-3.0, 0.0]])).all()      # the issue's two starts
    assert not fov.contains(np.array([[3.0, 0.0], [-3.0, 0.0]])).any()
    # the conservative region keeps its guarantee: it holds the exact camera-model region
    cons = conservative_rna(sc, model="camera")
    assert shapely.difference(cam.rna, cons.rna).area < 1e-3 and cons.model == "camera"
    paper = analytic_rna(sc, model="camera")
    assert paper.hidden.equals(cam.hidden)
    for build in (lambda: exact_rna(sc, model="Camera"), lambda: conservative_rna(sc, model=1),
                  lambda: analytic_rna(sc, model="fov-only")):
        with pytest.raises(ValueError, match="model: expected one of 'fov', 'camera'"):
            build()


def test_hidden_region_is_cached_and_keyed_on_obstacles_and_detection():
    plain = hidden_region(load(ONE_MARKER))
    walled = hidden_region(load(ONE_MARKER, obstacles=[WALL]))
    narrow = hidden_region(load(ONE_MARKER, detection={"max_view_angle": 0.5}))
    assert walled.area > plain.area and narrow.area > plain.area
    assert hidden_region(load(ONE_MARKER, obstacles=[WALL])) is walled          # from memory


def test_detection_section_defaults_and_round_trip():
    sc = load(ONE_MARKER)
    assert sc.detection == DetectionConfig() and sc.detection.max_view_angle == pytest.approx(1.309)
    back = fovgym.load_scenario(sc.to_dict(), warn_infeasible=False)
    assert back.detection == sc.detection
    wide = load(ONE_MARKER, detection={"max_view_angle": 1.5708})          # pi/2 as written: clipped
    assert wide.detection.max_view_angle == math.pi / 2


@pytest.mark.parametrize("section, match", [
    ({"max_view_angle": 0.0}, r"detection\.max_view_angle"),
    ({"max_view_angle": 2.0}, r"detection\.max_view_angle"),
    ({"max_view_angle": "wide"}, r"detection\.max_view_angle"),
    ({"min_marker_px": -1.0}, r"detection\.min_marker_px"),
    ({"min_marker_px": float("nan")}, r"detection\.min_marker_px"),
    ({"max_view_angel": 1.0}, r"detection.*max_view_angel.*did you mean 'max_view_angle'"),
    ("on", r"detection"),
])
def test_bad_detection_keys_are_named(section, match):
    with pytest.raises(fovgym.ScenarioError, match=match):
        load(ONE_MARKER, detection=section)


def test_detectable_refuses_bad_centres():
    sc = load(ONE_MARKER)
    with pytest.raises(ValueError, match=r"centres: expected optical centres of shape \(M, 3\)"):
        detectable(sc, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="centres: expected finite"):
        detectable(sc, [[np.nan, 0.0, 0.4]])
