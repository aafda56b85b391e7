"""Scenario loading, feature points and validation (fovgym.geometry.scenario / fovgym.core.schema)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from support import BASE_YAML, base, delete, setv

import fovgym
from fovgym import Marker, Obstacle, Scenario, ScenarioError, load_scenario

# these tests build scenarios with a start or goal inside RNA on purpose: their ScenarioWarning is expected
pytestmark = pytest.mark.filterwarnings("ignore::fovgym.geometry.scenario.ScenarioWarning")


def write(tmp_path: Path, text: str, name: str = "layout.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# ---------------------------------------------------------------------------- loading
def test_load_shipped_name():
    sc = load_scenario("paper_sim")
    assert isinstance(sc, Scenario)
    assert sc.name == "paper_sim"
    assert "paper_sim" in fovgym.shipped_scenarios()
    assert sc.camera.width == 1024 and sc.camera.height == 1024
    assert sc.camera.h_fov == pytest.approx(1.13) and sc.camera.v_fov == pytest.approx(1.13)
    assert sc.camera.mount_height == pytest.approx(0.4)
    assert sc.camera.tilt_limits == (-1.2, 1.2)
    assert sc.start == (2.2, -1.8, 1.57) and sc.goal == (0.2, 3.65)
    assert sc.workspace == (-1.0, -3.0, 5.0, 5.0)
    assert len(sc.markers) == 2
    pts = sc.feature_points()
    assert pts.shape == (10, 3) and pts.dtype == np.float64
    assert sc.source.endswith("paper_sim.yaml")


@pytest.mark.parametrize("as_path", [False, True], ids=["str", "Path"])
def test_load_yaml_path(tmp_path, as_path):
    path = write(tmp_path, BASE_YAML)
    sc = load_scenario(path if as_path else str(path))
    assert sc.name == "base"
    assert sc.source == str(path)
    assert sc.camera.width == 640 and sc.camera.height == 480
    assert sc.camera.tilt_limits == (-1.2, 1.2)
    assert len(sc.markers) == 2 and len(sc.obstacles) == 1
    assert sc.obstacles[0].yaw == pytest.approx(0.3)
    assert sc.obstacles[0].height == pytest.approx(0.5)  # default
    assert sc.feature_points().shape == (9, 3)


def test_load_dict_and_defaults():
    d = base()
    for key in ("name", "goal_tolerance", "workspace", "obstacles"):
        del d[key]
    del d["camera"]["tilt_limits"]
    del d["markers"][0]["points"]
    sc = load_scenario(d)
    assert sc.source == "<dict>"
    assert sc.name == "custom"
    assert sc.goal_tolerance == 0.15
    assert sc.workspace == (-5.0, -5.0, 5.0, 5.0)
    assert sc.obstacles == ()
    assert sc.camera.tilt_limits == (-math.pi / 2, math.pi / 2)
    assert sc.markers[0].points == 5
    assert load_scenario(sc) is sc  # a Scenario passes through


def test_dict_is_not_modified():
    d = base()
    before = copy.deepcopy(d)
    load_scenario(d)
    assert d == before


def test_normal_is_normalised():
    d = base()
    d["markers"][0]["normal"] = [3.0, 4.0, 0.0]
    n = load_scenario(d).markers[0].normal
    np.testing.assert_allclose(n, [0.6, 0.8, 0.0])


def test_yaml_scientific_notation(tmp_path):
    # PyYAML alone reads ``5e-1`` (no dot, unsigned exponent) as a string.
    text = BASE_YAML.replace("size: 0.5\n    points: 5", "size: 5e-1\n    points: 5")
    text = text.replace("mount_height: 0.4", "mount_height: 4.0E-1")
    sc = load_scenario(write(tmp_path, text))
    assert sc.markers[0].size == pytest.approx(0.5)
    assert sc.camera.mount_height == pytest.approx(0.4)


def test_planning_fov():
    d = base()
    d["camera"]["planning_fov"] = [1.0, 0.9]
    cam = load_scenario(d).camera
    assert cam.planning_fov == (1.0, 0.9)
    plan = cam.for_planning()
    assert (plan.h_fov, plan.v_fov, plan.planning_fov) == (1.0, 0.9, None)
    assert plan.width == cam.width and plan.mount_height == cam.mount_height
    assert load_scenario(base()).camera.for_planning() == load_scenario(base()).camera


# ---------------------------------------------------------------------------- feature points
def expected_axes(n):
    n = np.asarray(n, float) / np.linalg.norm(n)
    u = np.cross([0.0, 0.0, 1.0], n)
    u = np.array([1.0, 0.0, 0.0]) if np.linalg.norm(u) < 1e-12 else u / np.linalg.norm(u)
    return n, u, np.cross(n, u)


def same_rows(a, b, atol=1e-12):
    """a and b hold the same rows, in any order."""
    assert a.shape == b.shape
    for row in b:
        assert np.min(np.linalg.norm(a - row, axis=1)) < atol, (row, a)


NORMALS = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [1, 1, 0], [0.3, -0.5, 0.8], [0.2, 0.1, -0.9],
           [0, 0, 1], [0, 0, -1]]


@pytest.mark.parametrize("normal", NORMALS, ids=[str(n) for n in NORMALS])
@pytest.mark.parametrize("layout", [4, 5, 9])
def test_feature_points_layouts(normal, layout):
    c, s = np.array([0.5, -1.0, 2.0]), 0.6
    n, u, w = expected_axes(normal)
    m = Marker(center=c, normal=n, size=s, points=layout)
    pts = m.feature_points()
    assert pts.shape == (layout, 3) and pts.dtype == np.float64
    # all in the marker plane
    np.testing.assert_allclose((pts - c) @ n, 0.0, atol=1e-12)
    corners = np.array([c + a * (s / 2) * u + b * (s / 2) * w for a in (-1, 1) for b in (-1, 1)])
    if layout == 4:
        same_rows(pts, corners)
    elif layout == 5:
        np.testing.assert_allclose(pts[0], c)
        same_rows(pts, np.vstack([c, corners]))
    else:
        grid = np.array([c + a * (s / 2) * u + b * (s / 2) * w for a in (-1, 0, 1) for b in (-1, 0, 1)])
        same_rows(pts, grid)
    # corner distances: s/sqrt(2) from the centre, sides s, diagonals s*sqrt(2)
    np.testing.assert_allclose(np.linalg.norm(corners - c, axis=1), s / math.sqrt(2))
    got = m.corners()
    same_rows(got, corners)
    d = np.linalg.norm(got[:, None] - got[None], axis=-1)
    d = np.sort(d[np.triu_indices(4, 1)])
    np.testing.assert_allclose(d, [s, s, s, s, s * math.sqrt(2), s * math.sqrt(2)])


@pytest.mark.parametrize("normal", NORMALS, ids=[str(n) for n in NORMALS])
def test_marker_axes(normal):
    n, u_exp, w_exp = expected_axes(normal)
    u, w = Marker(center=np.zeros(3), normal=n, size=1.0).axes()
    np.testing.assert_allclose(u, u_exp, atol=1e-12)
    np.testing.assert_allclose(w, w_exp, atol=1e-12)
    np.testing.assert_allclose([u @ u, w @ w, u @ w, u @ n, w @ n], [1, 1, 0, 0, 0], atol=1e-12)
    assert abs(u[2]) < 1e-12  # u is horizontal
    if abs(n[2]) > 1 - 1e-12:
        np.testing.assert_allclose(u, [1, 0, 0])


def test_vertical_marker_corner_heights():
    # facing +x: u = z x x = y, w = x x y = z -> the square spans z in c_z +- s/2
    m = Marker(center=np.array([0.0, 2.0, 1.0]), normal=np.array([1.0, 0, 0]), size=0.5, points=4)
    pts = m.feature_points()
    np.testing.assert_allclose(sorted(pts[:, 2]), [0.75, 0.75, 1.25, 1.25])
    np.testing.assert_allclose(sorted(pts[:, 1]), [1.75, 1.75, 2.25, 2.25])
    np.testing.assert_allclose(pts[:, 0], 0.0)
    assert m.inclination == pytest.approx(math.pi / 2)


def test_feature_points_explicit_list():
    d = base()
    explicit = [[0.0, 2.0, 1.0], [0.0, 2.1, 1.2], [0.05, 1.9, 0.9]]
    d["markers"][0]["points"] = explicit
    d["markers"][1]["points"] = 9
    sc = load_scenario(d)
    np.testing.assert_array_equal(sc.markers[0].feature_points(), explicit)
    pts = sc.feature_points()
    assert pts.shape == (3 + 9, 3) and pts.dtype == np.float64
    np.testing.assert_array_equal(pts[:3], explicit)
    # the marker's points are a copy: editing the result changes nothing
    pts0 = sc.markers[0].feature_points()
    pts0[:] = 0.0
    np.testing.assert_array_equal(sc.markers[0].feature_points(), explicit)


def test_scenario_feature_points_concatenate_markers():
    sc = load_scenario(base())
    pts = sc.feature_points()
    assert pts.shape == (5 + 4, 3)
    np.testing.assert_array_equal(pts[:5], sc.markers[0].feature_points())
    np.testing.assert_array_equal(pts[5:], sc.markers[1].feature_points())


# ---------------------------------------------------------------------------- validation
def append_marker_copy(d):
    d["markers"].append(copy.deepcopy(d["markers"][0]))


# (id, mutation of the base dict, key path in the message, words saying what is allowed)
DICT_CASES = [
    # unknown keys
    ("unknown-root-key", setv("nmae", "x"), "nmae", "allowed keys here"),
    ("unknown-camera-key", setv("camera", "hfov", 1.0), "camera.hfov", "allowed keys here"),
    ("unknown-marker-key", setv("markers", 1, "colour", "red"), "markers[1].colour", "allowed keys here"),
    ("unknown-obstacle-key", setv("obstacles", 0, "radius", 1.0), "obstacles[0].radius", "allowed keys here"),
    # wrong types
    ("string-for-number", setv("camera", "h_fov", "1.13"), "camera.h_fov", "expected a number"),
    ("string-in-vector", setv("markers", 0, "center", ["0", 2, 1]), "markers[0].center[0]", "expected a number"),
    ("bool-for-int", setv("camera", "width", True), "camera.width", "expected an integer"),
    ("float-for-int", setv("camera", "height", 480.5), "camera.height", "expected an integer"),
    ("bool-for-number", setv("markers", 0, "size", True), "markers[0].size", "expected a number"),
    ("scalar-for-vector", setv("start", 2.2), "start", "expected a list of 3 numbers"),
    ("string-for-vector", setv("goal", "0.2, 3.65"), "goal", "expected a list of 2 numbers"),
    ("scalar-for-marker-list", setv("markers", 5), "markers", "expected a list"),
    ("scalar-for-obstacle-list", setv("obstacles", 1), "obstacles", "expected a list"),
    ("list-for-camera", setv("camera", [1, 2]), "camera", "expected a mapping"),
    ("scalar-for-marker", setv("markers", 0, 3), "markers[0]", "expected a mapping"),
    ("number-for-name", setv("name", 42), "name", "expected a string"),
    ("vector-too-long", setv("goal", [0.2, 3.65, 0.0]), "goal", "expected a list of 2 numbers"),
    ("vector-too-short", setv("markers", 1, "normal", [1.0, 0.0]), "markers[1].normal",
     "expected a list of 3 numbers"),
    ("workspace-length", setv("workspace", [-1.0, -3.0, 5.0]), "workspace", "expected a list of 4 numbers"),
    # non-finite
    ("nan-in-vector", setv("markers", 1, "center", [0.0, -0.5, float("nan")]), "markers[1].center[2]",
     "finite number"),
    ("inf-in-vector", setv("workspace", [-1.0, -3.0, float("inf"), 5.0]), "workspace[2]", "finite number"),
    # camera ranges
    ("h_fov-zero", setv("camera", "h_fov", 0.0), "camera.h_fov", "(0, 3.14159)"),
    ("v_fov-negative", setv("camera", "v_fov", -0.5), "camera.v_fov", "(0, 3.14159)"),
    ("h_fov-pi", setv("camera", "h_fov", math.pi), "camera.h_fov", "(0, 3.14159)"),
    ("v_fov-above-pi", setv("camera", "v_fov", 4.0), "camera.v_fov", "(0, 3.14159)"),
    ("planning_fov-pi", setv("camera", "planning_fov", [1.0, 3.2]), "camera.planning_fov[1]", "(0, 3.14159)"),
    ("width-zero", setv("camera", "width", 0), "camera.width", "integer in [1, 32768]"),
    ("height-zero", setv("camera", "height", 0), "camera.height", "integer in [1, 32768]"),
    ("mount_height-zero", setv("camera", "mount_height", 0.0), "camera.mount_height", "(0, inf)"),
    ("mount_height-negative", setv("camera", "mount_height", -0.4), "camera.mount_height", "(0, inf)"),
    ("tilt-reversed", setv("camera", "tilt_limits", [1.0, -1.0]), "camera.tilt_limits", "min <= max"),
    ("tilt-min-below", setv("camera", "tilt_limits", [-2.0, 1.0]), "camera.tilt_limits[0]",
     "[-1.5708, 1.5708]"),
    ("tilt-max-above", setv("camera", "tilt_limits", [0.0, 1.6]), "camera.tilt_limits[1]",
     "[-1.5708, 1.5708]"),
    # markers
    ("zero-normal", setv("markers", 1, "normal", [0.0, 0.0, 0.0]), "markers[1].normal", "non-zero vector"),
    ("size-zero", setv("markers", 0, "size", 0.0), "markers[0].size", "(0, inf)"),
    ("size-negative", setv("markers", 1, "size", -0.5), "markers[1].size", "(0, inf)"),
    ("points-7", setv("markers", 0, "points", 7), "markers[0].points", "(4, 5, 9)"),
    ("points-bool", setv("markers", 0, "points", True), "markers[0].points", "(4, 5, 9)"),
    ("points-float", setv("markers", 0, "points", 5.0), "markers[0].points", "(4, 5, 9)"),
    ("points-empty", setv("markers", 0, "points", []), "markers[0].points", "at least one [x, y, z]"),
    ("points-short-point", setv("markers", 1, "points", [[0.0, -0.5, 1.0], [0.0, -0.4]]),
     "markers[1].points[1]", "expected a list of 3 numbers"),
    ("empty-markers", setv("markers", []), "markers", "at least one marker"),
    ("duplicate-marker", append_marker_copy, "markers[2]", "duplicates markers[0]"),
    ("marker-below-ground", setv("markers", 0, "center", [0.0, 2.0, 0.2]), "markers[0].center", "z >= 0"),
    # start, goal, workspace
    ("start-outside", setv("start", [6.0, 0.0, 0.0]), "start", "outside the workspace"),
    ("goal-outside", setv("goal", [0.2, -3.5]), "goal", "outside the workspace"),
    ("workspace-x-reversed", setv("workspace", [5.0, -3.0, 5.0, 5.0]), "workspace", "xmin < xmax"),
    ("workspace-y-reversed", setv("workspace", [-1.0, 5.0, 5.0, -3.0]), "workspace", "ymin < ymax"),
    ("goal_tolerance-zero", setv("goal_tolerance", 0.0), "goal_tolerance", "(0, inf)"),
    # obstacles
    ("obstacle-covers-start", setv("obstacles", 0, "center", [2.0, -1.7]), "obstacles[0]", "covers the start"),
    ("obstacle-covers-goal", setv("obstacles", 0, "center", [0.3, 3.5]), "obstacles[0]", "covers the goal"),
    ("obstacle-size-zero", setv("obstacles", 0, "size", [0.0, 1.0]), "obstacles[0].size[0]", "(0, inf)"),
    # missing keys
    ("missing-mount_height", delete("camera", "mount_height"), "camera.mount_height", "missing required key"),
    ("missing-camera", delete("camera"), "camera", "missing required key"),
    ("missing-markers", delete("markers"), "markers", "missing required key"),
    ("missing-marker-size", delete("markers", 1, "size"), "markers[1].size", "missing required key"),
    ("missing-goal", delete("goal"), "goal", "missing required key"),
]

# (id, YAML text, key path, what is allowed): things only a file can say
YAML_CASES = [
    ("yaml-syntax", BASE_YAML.replace("goal: [0.2, 3.65]", "goal: [0.2, 3.65"), "", "not valid YAML"),
    ("yaml-nan", BASE_YAML.replace("h_fov: 1.13", "h_fov: .nan"), "camera.h_fov", "finite number"),
    ("yaml-inf", BASE_YAML.replace("size: 0.5\n    points: 4", "size: .inf\n    points: 4"),
     "markers[1].size", "finite number"),
    ("yaml-minus-inf", BASE_YAML.replace("start: [2.2,", "start: [-.inf,"), "start[0]", "finite number"),
    ("yaml-not-mapping", "- 1\n- 2\n", "<root>", "expected a mapping"),
    ("yaml-empty", "", "<root>", "expected a mapping"),
    ("yaml-unknown-root-key", BASE_YAML + "colour: red\n", "colour", "allowed keys here"),
]


def check_error(exc: ScenarioError, source: str, key: str, allowed: str) -> None:
    msg = str(exc)
    assert exc.source == source
    assert exc.key == key
    assert msg.startswith(source), msg
    if key:
        assert f"{source}: {key}: " in msg, msg
    assert allowed in msg, msg


@pytest.mark.parametrize("mutate,key,allowed", [c[1:] for c in DICT_CASES], ids=[c[0] for c in DICT_CASES])
def test_invalid_dict(mutate, key, allowed):
    d = base()
    mutate(d)
    with pytest.raises(fovgym.ScenarioError) as info:
        load_scenario(d)
    check_error(info.value, "<dict>", key, allowed)
    assert isinstance(info.value, ValueError)  # ScenarioError is a ValueError


@pytest.mark.parametrize("mutate,key,allowed", [c[1:] for c in DICT_CASES], ids=[c[0] for c in DICT_CASES])
def test_invalid_file(tmp_path, mutate, key, allowed):
    """The same cases written to a YAML file: the message names the file."""
    d = base()
    mutate(d)
    path = write(tmp_path, yaml.safe_dump(d), "broken_layout.yaml")
    with pytest.raises(fovgym.ScenarioError) as info:
        load_scenario(path)
    check_error(info.value, str(path), key, allowed)
    assert "broken_layout.yaml" in str(info.value)


@pytest.mark.parametrize("text,key,allowed", [c[1:] for c in YAML_CASES], ids=[c[0] for c in YAML_CASES])
def test_invalid_yaml(tmp_path, text, key, allowed):
    path = write(tmp_path, text, "broken_layout.yaml")
    with pytest.raises(fovgym.ScenarioError) as info:
        load_scenario(str(path))
    check_error(info.value, str(path), key, allowed)
    assert "broken_layout.yaml" in str(info.value)


def test_unknown_shipped_name():
    with pytest.raises(fovgym.ScenarioError) as info:
        load_scenario("no_such_scenario")
    check_error(info.value, "no_such_scenario", "", "shipped: ")
    assert "paper_sim" in str(info.value)


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.yaml"
    with pytest.raises(fovgym.ScenarioError) as info:
        load_scenario(path)
    check_error(info.value, str(path), "", "file not found")


def test_wrong_argument_type():
    with pytest.raises(fovgym.ScenarioError, match="expected a scenario name, a YAML path or a dict"):
        load_scenario(42)


def test_case_count():
    assert len(DICT_CASES) + len(YAML_CASES) >= 40


def test_tilt_limits_at_the_bounds_are_accepted():
    d = base()
    d["camera"]["tilt_limits"] = [-math.pi / 2, math.pi / 2]
    assert load_scenario(d).camera.tilt_limits == (-math.pi / 2, math.pi / 2)


def test_back_to_back_markers_are_not_duplicates():
    d = base()
    d["markers"].append(dict(d["markers"][0], normal=[-1.0, 0.0, 0.0]))
    assert len(load_scenario(d).markers) == 3


# ---------------------------------------------------------------------------- to_dict, hash, equality
def rich() -> dict:
    d = base()
    d["description"] = "every optional field"
    d["camera"]["planning_fov"] = [1.0, 0.9]
    d["markers"][1]["points"] = [[0.0, -0.5, 1.0], [0.0, -0.4, 1.1]]
    d["markers"].append({"center": [1.0, 4.0, 0.5], "normal": [0.2, -1.0, 0.3], "size": 0.3, "points": 9})
    d["obstacles"].append({"center": [1.0, -2.0], "size": [0.5, 0.5], "yaw": -0.4, "height": 1.0})
    return d


@pytest.mark.parametrize("make", [base, rich])
def test_to_dict_round_trip(make, tmp_path):
    sc = load_scenario(make())
    d = sc.to_dict()
    again = load_scenario(d)
    assert again.to_dict() == d
    assert again == sc
    np.testing.assert_array_equal(again.feature_points(), sc.feature_points())
    # through a YAML file as well
    from_file = load_scenario(write(tmp_path, yaml.safe_dump(d)))
    assert from_file.to_dict() == d
    assert from_file == sc
    assert from_file.content_hash() == sc.content_hash()


def test_shipped_round_trip():
    sc = load_scenario("paper_sim")
    again = load_scenario(sc.to_dict())
    assert again.to_dict() == sc.to_dict()
    assert again == sc and hash(again) == hash(sc)


def test_equality_and_hash():
    a, b = load_scenario(rich()), load_scenario(rich())
    assert a == b and hash(a) == hash(b)
    assert a.markers[0] == b.markers[0] and a.obstacles[0] == b.obstacles[0]
    d = rich()
    d["markers"][0]["size"] = 0.51
    assert load_scenario(d) != a
    assert {a, b} == {a}


def test_content_hash_stable():
    h = load_scenario(base()).content_hash()
    assert isinstance(h, str) and len(h) == 20
    assert load_scenario(base()).content_hash() == h
    assert load_scenario(load_scenario(base()).to_dict()).content_hash() == h
    # parts outside the default keys do not matter
    d = base()
    d["start"] = [1.0, 1.0, 0.0]
    d["goal"] = [4.0, 4.0]
    d["name"] = "renamed"
    assert load_scenario(d).content_hash() == h


@pytest.mark.parametrize("mutate", [
    setv("markers", 1, "center", [0.0, -0.49, 1.0]),
    setv("markers", 0, "normal", [1.0, 0.1, 0.0]),
    setv("markers", 0, "points", 9),
    setv("camera", "h_fov", 1.14),
    setv("workspace", [-1.0, -3.0, 5.0, 6.0]),
], ids=["marker-moves", "marker-turns", "marker-points", "camera", "workspace"])
def test_content_hash_changes(mutate):
    h = load_scenario(base()).content_hash()
    d = base()
    mutate(d)
    assert load_scenario(d).content_hash() != h


def test_content_hash_keys():
    a = load_scenario(base())
    d = base()
    d["start"] = [1.0, 1.0, 0.0]
    b = load_scenario(d)
    assert a.content_hash() == b.content_hash()
    assert a.content_hash(("start",)) != b.content_hash(("start",))


# ---------------------------------------------------------------------------- obstacles
def test_obstacle_footprint_and_contains():
    o = Obstacle(center=np.array([1.0, 2.0]), size=np.array([2.0, 1.0]), yaw=math.pi / 2)
    fp = o.footprint()
    same_rows(fp, np.array([[1.5, 1.0], [1.5, 3.0], [0.5, 3.0], [0.5, 1.0]]), atol=1e-12)
    # counter-clockwise: positive shoelace area equal to sx * sy
    x, y = fp[:, 0], fp[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(2.0)
    assert o.contains([1.0, 2.9]) and not o.contains([1.9, 2.0])
