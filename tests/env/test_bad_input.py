"""Broken input, table-driven (issue 6, geometry part).

Every case gives a ``ScenarioError`` or ``ValueError`` whose message names the key or
argument and what is allowed there, raised from fovgym's own code: the traceback's last
frame lies in the ``fovgym`` package, never deep inside numpy, shapely, PyYAML or PyBullet.

The cases here come on top of the ~64 in tests/geometry/test_scenario.py (same base scenario).
"A marker behind every reachable position" is decided in
``fovgym.geometry.scenario._check_markers_face_workspace``: a marker whose front side no optical
centre of the workspace can see loads with a :class:`~fovgym.geometry.scenario.ScenarioWarning`
naming it (see :func:`test_marker_facing_away_warns`).
"""

from __future__ import annotations

import copy
import math
import pickle
import re
import warnings
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import shapely
from support import BASE_YAML, base, setv

import fovgym
import fovgym.geometry.rna.exact as exact_module
from fovgym import ScenarioError, load_scenario
from fovgym.core.errors import ConfigError
from fovgym.geometry.rna import analytic_rna, exact_rna
from fovgym.geometry.scenario import CameraConfig, ScenarioWarning
from fovgym.geometry.visibility import best_view
from fovgym.planners import NoPathError, PathConfig, plan, plan_path

# these tests build scenarios with a start or goal inside RNA on purpose: their ScenarioWarning is expected
pytestmark = pytest.mark.filterwarnings("ignore::fovgym.geometry.scenario.ScenarioWarning")

PACKAGE = Path(fovgym.__file__).resolve().parent


def assert_raised_in_fovgym(excinfo: pytest.ExceptionInfo) -> None:
    """The last traceback frame is fovgym's own code (not numpy, shapely, yaml, ...)."""
    last = Path(str(excinfo.traceback[-1].path)).resolve()
    assert PACKAGE in last.parents, f"raised from {last}:{excinfo.traceback[-1].lineno}"


def update(*path, **values):
    def mutate(d):
        node = d
        for k in path:
            node = node[k]
        node.update(values)
    return mutate


def add_marker(**overrides):
    def mutate(d):
        m = copy.deepcopy(d["markers"][0])
        m.update(overrides)
        d["markers"].append(m)
    return mutate


NAN, INF = float("nan"), float("inf")

# ------------------------------------------------------------------ scenario dicts
# (id, mutation of the base dict, key path in the message, words saying what is allowed)
DICT_CASES = [
    # unknown or misspelled keys, at every level
    ("root-key-case", setv("Name", "x"), "Name", "allowed keys here: camera"),
    ("root-key-int", setv(1, "x"), "1", "allowed keys here"),
    ("camera-key-none", setv("camera", None, 1), "camera.None", "allowed keys here: h_fov"),
    ("camera-key-typo", setv("camera", "mount_hieght", 0.4), "camera.mount_hieght", "mount_height"),
    ("marker-key-typo", setv("markers", 0, "centre", [0, 2, 1]), "markers[0].centre", "center"),
    ("marker-key-explicit", update("markers", 1, points=[[0.0, -0.5, 1.0]], size_px=3),
     "markers[1].size_px", "allowed keys here"),
    ("obstacle-key-typo", setv("obstacles", 0, "rotation", 0.1), "obstacles[0].rotation", "yaw"),
    # wrong types
    ("width-string", setv("camera", "width", "640"), "camera.width", "expected an integer"),
    ("height-float", setv("camera", "height", 480.0), "camera.height", "expected an integer"),
    ("mount-none", setv("camera", "mount_height", None), "camera.mount_height", "expected a number"),
    ("tilt-scalar", setv("camera", "tilt_limits", 1.0), "camera.tilt_limits", "list of 2 numbers"),
    ("tilt-dict", setv("camera", "tilt_limits", {"min": -1, "max": 1}), "camera.tilt_limits",
     "list of 2 numbers"),
    ("tilt-three", setv("camera", "tilt_limits", [-1.0, 0.0, 1.0]), "camera.tilt_limits", "list of 2 numbers"),
    ("planning-string", setv("camera", "planning_fov", "wide"), "camera.planning_fov", "list of 2 numbers"),
    ("planning-none", setv("camera", "planning_fov", None), "camera.planning_fov", "list of 2 numbers"),
    ("markers-dict", setv("markers", {"a": 1}), "markers", "expected a list"),
    ("markers-string", setv("markers", "marker"), "markers", "expected a list"),
    ("marker-none", lambda d: d["markers"].append(None), "markers[2]",
     "expected a mapping"),
    ("obstacle-list", lambda d: d["obstacles"].append([1, 2]), "obstacles[1]", "expected a mapping"),
    ("obstacles-none", setv("obstacles", None), "obstacles", "expected a list"),
    ("points-string", setv("markers", 0, "points", "5"), "markers[0].points", "(4, 5, 9)"),
    ("points-zero", setv("markers", 0, "points", 0), "markers[0].points", "(4, 5, 9)"),
    ("points-negative", setv("markers", 0, "points", -5), "markers[0].points", "(4, 5, 9)"),
    ("points-strings", setv("markers", 0, "points", [["a", "b", "c"]]), "markers[0].points[0][0]",
     "expected a number"),
    ("centre-nested", setv("markers", 0, "center", [[0.0], 2.0, 1.0]), "markers[0].center[0]",
     "expected a number"),
    ("description-list", setv("description", [1]), "description", "expected a string"),
    ("name-none", setv("name", None), "name", "expected a string"),
    ("yaw-string", setv("obstacles", 0, "yaw", "0.3"), "obstacles[0].yaw", "expected a number"),
    ("obstacle-centre-3d", setv("obstacles", 0, "center", [3.0, 1.0, 0.0]), "obstacles[0].center",
     "list of 2 numbers"),
    ("workspace-dict", setv("workspace", {"xmin": 0}), "workspace", "list of 4 numbers"),
    # NaN / inf (numpy scalars too)
    ("np-nan-aperture", setv("camera", "h_fov", np.float64("nan")), "camera.h_fov", "finite number"),
    ("np-inf-mount", setv("camera", "mount_height", np.inf), "camera.mount_height", "finite number"),
    ("nan-tilt", setv("camera", "tilt_limits", [NAN, 1.0]), "camera.tilt_limits[0]", "finite number"),
    ("nan-normal", setv("markers", 0, "normal", [1.0, NAN, 0.0]), "markers[0].normal[1]", "finite number"),
    ("inf-size", setv("markers", 1, "size", INF), "markers[1].size", "finite number"),
    ("nan-start-yaw", setv("start", [2.2, -1.8, NAN]), "start[2]", "finite number"),
    ("nan-goal", setv("goal", [NAN, 1.0]), "goal[0]", "finite number"),
    ("inf-goal-tolerance", setv("goal_tolerance", INF), "goal_tolerance", "finite number"),
    ("nan-explicit-point", setv("markers", 0, "points", [[0.0, 2.0, NAN]]), "markers[0].points[0][2]",
     "finite number"),
    ("inf-obstacle-yaw", setv("obstacles", 0, "yaw", -INF), "obstacles[0].yaw", "finite number"),
    # negative or zero sizes
    ("obstacle-height-zero", setv("obstacles", 0, "height", 0), "obstacles[0].height", "(0, inf)"),
    ("obstacle-height-negative", setv("obstacles", 0, "height", -1.0), "obstacles[0].height", "(0, inf)"),
    ("obstacle-size-negative", setv("obstacles", 0, "size", [0.4, -0.6]), "obstacles[0].size[1]", "(0, inf)"),
    ("goal-tolerance-negative", setv("goal_tolerance", -0.1), "goal_tolerance", "(0, inf)"),
    ("marker-size-tiny-negative", setv("markers", 0, "size", -1e-12), "markers[0].size", "(0, inf)"),
    ("normal-tiny", setv("markers", 0, "normal", [1e-12, 0.0, 0.0]), "markers[0].normal", "non-zero vector"),
    ("workspace-zero-width", setv("workspace", [0.0, -3.0, 0.0, 5.0]), "workspace", "xmin < xmax"),
    # apertures and image size
    ("h_fov-subnormal", setv("camera", "h_fov", 1e-310), "camera.h_fov", "finite"),
    ("v_fov-just-above-pi", setv("camera", "v_fov", math.pi + 1e-9), "camera.v_fov", "(0, 3.14159)"),
    ("h_fov-negative-pi", setv("camera", "h_fov", -math.pi), "camera.h_fov", "(0, 3.14159)"),
    ("planning-zero", setv("camera", "planning_fov", [0.0, 1.0]), "camera.planning_fov[0]", "(0, 3.14159)"),
    ("width-negative", setv("camera", "width", -640), "camera.width", "integer in [1, 32768]"),
    ("height-huge", setv("camera", "height", 1 << 20), "camera.height", "integer in [1, 32768]"),
    # tilt limits
    ("tilt-slightly-reversed", setv("camera", "tilt_limits", [0.5, 0.4]), "camera.tilt_limits", "min <= max"),
    ("tilt-both-above", setv("camera", "tilt_limits", [1.6, 1.7]), "camera.tilt_limits[0]", "[-1.5708, 1.5708]"),
    # start / goal
    ("start-in-rotated-obstacle", update("obstacles", 0, center=[2.3, -1.9], yaw=1.0), "obstacles[0]",
     "covers the start"),
    ("start-in-second-obstacle", lambda d: d["obstacles"].append({"center": [2.2, -1.8], "size": [0.1, 0.1]}),
     "obstacles[1]", "covers the start"),
    ("goal-just-outside", setv("goal", [5.0 + 1e-9, 0.0]), "goal", "outside the workspace"),
    ("start-outside-y", setv("start", [0.0, -3.5, 0.0]), "start", "outside the workspace"),
    ("goal-outside-shrunk-workspace", setv("workspace", [-1.0, -3.0, 5.0, 3.0]), "goal", "outside the workspace"),
    # markers below the ground
    ("tilted-marker-below", update("markers", 0, center=[0.0, 2.0, 0.1], normal=[1.0, 0.0, 1.0]),
     "markers[0].center", "z >= 0"),
    ("horizontal-marker-below", update("markers", 0, center=[1.0, 2.0, -0.01], normal=[0.0, 0.0, 1.0]),
     "markers[0].center", "z >= 0"),
    ("grid-marker-below", update("markers", 1, center=[0.0, -0.5, 0.2], points=9), "markers[1].center", "z >= 0"),
    ("explicit-point-below", setv("markers", 0, "points", [[0.0, 2.0, 1.0], [0.0, 2.0, -0.1]]),
     "markers[0].center", "z >= 0"),
    # duplicate markers
    ("duplicate-scaled-normal", add_marker(normal=[2.0, 0.0, 0.0]), "markers[2]", "duplicates markers[0]"),
    ("duplicate-other-layout", add_marker(points=9, size=0.3), "markers[2]", "duplicates markers[0]"),
    ("duplicate-within-tolerance", add_marker(center=[0.0, 2.0 + 1e-8, 1.0]), "markers[2]",
     "duplicates markers[0]"),
]

# (id, YAML text or bytes, key path, what is allowed)
YAML_CASES = [
    ("tab-indent", BASE_YAML.replace("  h_fov", "\th_fov"), "", "not valid YAML"),
    ("unclosed-quote", BASE_YAML.replace("name: base", "name: 'base"), "", "not valid YAML"),
    ("unclosed-flow-mapping", BASE_YAML.replace("yaw: 0.3}", "yaw: 0.3"), "", "not valid YAML"),
    ("bad-indent", BASE_YAML.replace("  v_fov: 1.0", "   v_fov: 1.0"), "", "not valid YAML"),
    ("duplicate-nested-key", BASE_YAML.replace("  width: 640", "  width: 640\n  width: 320"), "",
     "duplicate key 'width'"),
    ("duplicate-root-key", BASE_YAML + "goal: [0.0, 0.0]\n", "", "duplicate key 'goal'"),
    ("python-tag", BASE_YAML.replace("name: base", "name: !!python/object/apply:os.system [ls]"), "",
     "not valid YAML"),
    ("two-documents", BASE_YAML + "---\nname: other\n", "", "single document"),
    ("undefined-alias", BASE_YAML.replace("goal: [0.2, 3.65]", "goal: *home"), "", "undefined alias"),
    ("list-as-key", BASE_YAML + "? [a, b]\n: 1\n", "", "not valid YAML"),
    ("not-utf8", b"\xff\xfe name: base\n", "", "UTF-8"),
    ("scalar-document", "42\n", "<root>", "expected a mapping"),
    ("null-document", "~\n", "<root>", "expected a mapping"),
    ("yaml-bool-width", BASE_YAML.replace("width: 640", "width: yes"), "camera.width", "expected an integer"),
    ("number-with-unit", BASE_YAML.replace("h_fov: 1.13", "h_fov: 1.13rad"), "camera.h_fov", "expected a number"),
    ("empty-value", BASE_YAML.replace("mount_height: 0.4", "mount_height:"), "camera.mount_height",
     "expected a number"),
    ("yaml-inf-in-list", BASE_YAML.replace("goal: [0.2, 3.65]", "goal: [.inf, 3.65]"), "goal[0]", "finite number"),
    ("obstacles-as-mapping", BASE_YAML.replace("obstacles:\n  - {center", "obstacles:\n  {center"), "obstacles",
     "expected a list, got dict"),
]


def check_error(exc: BaseException, source: str, key: str, allowed: str) -> None:
    assert isinstance(exc, ScenarioError) and isinstance(exc, ValueError)
    msg = str(exc)
    assert exc.source == source, msg
    assert exc.key == key, msg
    if key:
        assert f"{source}: {key}: " in msg, msg
    assert allowed in msg, msg


@pytest.mark.parametrize("mutate,key,allowed", [c[1:] for c in DICT_CASES], ids=[c[0] for c in DICT_CASES])
def test_broken_scenario_dict(mutate, key, allowed):
    d = base()
    mutate(d)
    with pytest.raises(ScenarioError) as info:
        load_scenario(d)
    check_error(info.value, "<dict>", key, allowed)
    assert_raised_in_fovgym(info)


@pytest.mark.parametrize("text,key,allowed", [c[1:] for c in YAML_CASES], ids=[c[0] for c in YAML_CASES])
def test_broken_scenario_file(tmp_path, text, key, allowed):
    path = tmp_path / "user_layout.yaml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    check_error(info.value, str(path), key, allowed)
    assert "user_layout.yaml" in str(info.value)
    assert_raised_in_fovgym(info)


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(ScenarioError, match="no such shipped scenario or YAML file") as info:
        load_scenario(tmp_path)
    assert_raised_in_fovgym(info)


# ------------------------------------------------------------------ a marker behind every position
FACING_AWAY = [
    # in front of the workspace's x range, facing further away
    ("beyond-facing-out", update("markers", 0, center=[-2.0, 2.0, 1.0], normal=[-1.0, 0.0, 0.0])),
    # lying flat above the optical centres, face up
    ("flat-above-facing-up", update("markers", 0, center=[2.0, 2.0, 1.0], normal=[0.0, 0.0, 1.0])),
    # edge-on to the whole workspace: the plane only touches its boundary
    ("edge-on-at-boundary", update("markers", 0, center=[-1.0, 2.0, 1.0], normal=[-1.0, 0.0, 0.0])),
]


@pytest.mark.parametrize("mutate", [c[1] for c in FACING_AWAY], ids=[c[0] for c in FACING_AWAY])
def test_marker_facing_away_warns(mutate):
    d = base()
    mutate(d)
    with pytest.warns(ScenarioWarning) as record:
        sc = load_scenario(d)
    assert len(record) == 1
    w = record[0].message
    assert w.key == "markers[0].normal"
    assert "faces away from the whole workspace" in str(w) and "flip it or move the marker" in str(w)
    # the geometry stays well defined
    reg = analytic_rna(sc)
    assert reg.rna.is_valid


def test_marker_facing_the_workspace_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scenario(base())
        load_scenario("paper_sim")


# ------------------------------------------------------------------ function arguments
@pytest.fixture(scope="module")
def sc():
    return load_scenario(base())


@pytest.fixture(scope="module")
def region(sc):
    return analytic_rna(sc)


GOOD_CAM = CameraConfig(1.0, 0.8, 640, 480, 0.4)
GOOD_PTS = np.array([[0.0, 2.0, 1.0], [0.0, 2.2, 1.0], [0.0, 2.0, 1.2]])
GOOD_CENTRES = np.array([[2.0, 0.0, 0.4], [3.0, 1.0, 0.4]])

# (id, arguments of best_view, argument named, words saying what is allowed)
BEST_VIEW_CASES = [
    ("camera-dict", ({"h_fov": 1.0}, GOOD_PTS, GOOD_CENTRES), "camera", "expected a fovgym.CameraConfig"),
    ("camera-none", (None, GOOD_PTS, GOOD_CENTRES), "camera", "expected a fovgym.CameraConfig"),
    ("camera-zero-aperture", (replace(GOOD_CAM, h_fov=0.0), GOOD_PTS, GOOD_CENTRES), "camera.h_fov", "(0, pi)"),
    ("camera-pi-aperture", (replace(GOOD_CAM, v_fov=math.pi), GOOD_PTS, GOOD_CENTRES), "camera.v_fov", "(0, pi)"),
    ("camera-nan-aperture", (replace(GOOD_CAM, v_fov=NAN), GOOD_PTS, GOOD_CENTRES), "camera.v_fov", "(0, pi)"),
    ("camera-width-zero", (replace(GOOD_CAM, width=0), GOOD_PTS, GOOD_CENTRES), "camera.width", ">= 1 px"),
    ("camera-height-float", (replace(GOOD_CAM, height=480.0), GOOD_PTS, GOOD_CENTRES), "camera.height",
     ">= 1 px"),
    ("camera-tilt-reversed", (replace(GOOD_CAM, tilt_limits=(1.0, -1.0)), GOOD_PTS, GOOD_CENTRES),
     "camera.tilt_limits", "min <= max"),
    ("camera-tilt-nan", (replace(GOOD_CAM, tilt_limits=(NAN, 1.0)), GOOD_PTS, GOOD_CENTRES),
     "camera.tilt_limits", "-pi/2 <= min"),
    ("points-2d", (GOOD_CAM, GOOD_PTS[:, :2], GOOD_CENTRES), "points", "(N, 3)"),
    ("points-1d", (GOOD_CAM, GOOD_PTS[0], GOOD_CENTRES), "points", "(N, 3)"),
    ("points-3d", (GOOD_CAM, GOOD_PTS[None], GOOD_CENTRES), "points", "(N, 3)"),
    ("points-empty", (GOOD_CAM, np.zeros((0, 3)), GOOD_CENTRES), "points", "at least one feature point"),
    ("points-none", (GOOD_CAM, None, GOOD_CENTRES), "points", "(N, 3)"),
    ("points-strings", (GOOD_CAM, [["a", "b", "c"]], GOOD_CENTRES), "points", "(N, 3)"),
    ("points-ragged", (GOOD_CAM, [[1.0, 2.0, 3.0], [1.0, 2.0]], GOOD_CENTRES), "points", "(N, 3)"),
    ("points-complex", (GOOD_CAM, GOOD_PTS + 1j, GOOD_CENTRES), "points", "real numbers"),
    ("points-nan", (GOOD_CAM, np.where(GOOD_PTS == 1.2, NAN, GOOD_PTS), GOOD_CENTRES), "points", "finite"),
    ("points-inf", (GOOD_CAM, np.where(GOOD_PTS == 2.2, INF, GOOD_PTS), GOOD_CENTRES), "points", "finite"),
    ("centres-2d", (GOOD_CAM, GOOD_PTS, GOOD_CENTRES[:, :2]), "centres", "(M, 3)"),
    ("centres-3d", (GOOD_CAM, GOOD_PTS, GOOD_CENTRES[None]), "centres", "(M, 3)"),
    ("centres-scalar", (GOOD_CAM, GOOD_PTS, 0.4), "centres", "(M, 3)"),
    ("centres-strings", (GOOD_CAM, GOOD_PTS, "0 0 0.4"), "centres", "(M, 3)"),
    ("centres-nan", (GOOD_CAM, GOOD_PTS, [[NAN, 0.0, 0.4]]), "centres", "finite"),
    ("centres-inf", (GOOD_CAM, GOOD_PTS, [[0.0, 0.0, -INF]]), "centres", "finite"),
]


@pytest.mark.parametrize("args,name,allowed", [c[1:] for c in BEST_VIEW_CASES], ids=[c[0] for c in BEST_VIEW_CASES])
def test_best_view_bad_arguments(args, name, allowed):
    with pytest.raises(ValueError) as info:
        best_view(*args)
    msg = str(info.value)
    assert msg.startswith(f"{name}: "), msg
    assert allowed in msg, msg
    assert_raised_in_fovgym(info)


BAD_RESOLUTIONS = [0, -0.1, NAN, INF, "0.1", True, None, [0.1], np.float32(0.0)]


@pytest.mark.parametrize("resolution", BAD_RESOLUTIONS, ids=[repr(r) for r in BAD_RESOLUTIONS])
def test_exact_rna_bad_resolution(sc, resolution):
    with pytest.raises(ValueError, match=r"^resolution: expected a positive number of metres") as info:
        exact_rna(sc, resolution=resolution, use_cache=False)
    assert_raised_in_fovgym(info)


def test_exact_rna_resolution_too_fine(sc):
    """A resolution that would need billions of grid nodes is refused up front (it used
    to run out of memory inside numpy)."""
    with pytest.raises(ValueError, match=r"^resolution: 1e-05 m needs .* expected at most 4,000,000") as info:
        exact_rna(sc, resolution=1e-5, use_cache=False)
    assert "at least about" in str(info.value)
    assert_raised_in_fovgym(info)


@pytest.mark.parametrize("workspace", [(-1e4, -1e4, 1e4, 1e4), (-1e6, -1.0, 1e6, 1.0)], ids=["square", "long"])
def test_exact_rna_suggested_resolution_is_accepted(workspace):
    """The resolution named in the message is accepted by the grid check (elongated
    workspaces too); only the check runs here, the grid is not built."""
    d = base()
    d["workspace"] = list(workspace)
    d["start"], d["goal"] = [0.0, 0.0, 0.0], [0.5, 0.5]
    d["obstacles"] = []
    sc = load_scenario(d)
    with pytest.raises(ValueError) as info:
        exact_rna(sc, resolution=0.05, use_cache=False)
    suggested = float(re.search(r"at least about ([0-9.e+-]+) m", str(info.value)).group(1))
    xmin, ymin, xmax, ymax = workspace
    nodes = (np.floor((xmax - xmin) / suggested) + 2) * (np.floor((ymax - ymin) / suggested) + 2)
    assert nodes <= exact_module.MAX_GRID_NODES


def test_exact_rna_resolution_coarser_than_workspace(sc):
    """Not an error: a single cell over the whole workspace still gives valid regions."""
    reg = exact_rna(sc, resolution=100.0, use_cache=False)
    for g in (reg.rna, reg.rnh, reg.rnv):
        assert g.is_valid


NOT_SCENARIOS = [("string", "paper_sim"), ("dict", {"name": "x"}), ("none", None), ("path", Path("paper_sim.yaml"))]


@pytest.mark.parametrize("build", [analytic_rna, exact_rna], ids=["analytic", "exact"])
@pytest.mark.parametrize("value", [c[1] for c in NOT_SCENARIOS], ids=[c[0] for c in NOT_SCENARIOS])
def test_region_needs_a_loaded_scenario(build, value):
    with pytest.raises(ScenarioError, match=r"scenario: expected a fovgym.Scenario .*load_scenario") as info:
        build(value)
    assert info.value.key == "scenario"
    assert_raised_in_fovgym(info)


BAD_XY = [
    ("three-columns", np.zeros((3, 3)), "(K, 2)"),
    ("flat-three", np.zeros(3), "(K, 2)"),
    ("three-d", np.zeros((2, 2, 2)), "(K, 2)"),
    ("scalar", 1.0, "(K, 2)"),
    ("none", None, "(K, 2)"),
    ("nan", [[NAN, 0.0]], "finite"),
    ("inf", [[0.0, INF], [1.0, 1.0]], "finite"),
]
BAD_XY += [
    ("strings", [["a", "b"]], "(K, 2)"),       # fixed in region.py (f8aaa79): used to be numpy's message
    ("ragged", [[1.0, 2.0], [3.0]], "(K, 2)"),
]


@pytest.mark.parametrize("method", ["contains", "signed_distance"])
@pytest.mark.parametrize("xy,allowed", [c[1:] for c in BAD_XY], ids=[c[0] for c in BAD_XY])
def test_region_queries_bad_points(region, method, xy, allowed):
    with pytest.raises(ValueError) as info:
        getattr(region, method)(xy)
    assert str(info.value).startswith("xy: ") and allowed in str(info.value), str(info.value)
    assert_raised_in_fovgym(info)


def test_region_queries_accept_empty_and_single_points(region):
    assert region.contains(np.zeros((0, 2))).shape == (0,)
    assert region.contains([0.5, 0.5]).shape == (1,)


PLAN_CASES = [
    ("scenario-string", dict(scenario="paper_sim"), "scenario", "expected a fovgym.Scenario"),
    ("scenario-dict", dict(scenario={"name": "x"}), "scenario", "expected a fovgym.Scenario"),
    ("region-none", dict(region=None), "region", "expected a fovgym.geometry.rna.RNARegion"),
    ("region-polygon", dict(region=shapely.box(0, 0, 1, 1)), "region", "expected a fovgym.geometry.rna.RNARegion"),
    ("settings-dict", dict(settings={"quad_segs": 3}), "settings", "expected a PathConfig"),
    ("margin-nan", dict(safety_margin=NAN), "safety_margin", "finite number >= 0 m"),
    ("margin-negative", dict(safety_margin=-0.1), "safety_margin", "finite number >= 0 m"),
    ("margin-string", dict(safety_margin="0.1"), "safety_margin", "finite number >= 0 m"),
    ("margin-bool", dict(safety_margin=True), "safety_margin", "finite number >= 0 m"),
    ("radius-inf", dict(robot_radius=INF), "robot_radius", "finite number >= 0 m"),
    ("radius-none", dict(robot_radius=None), "robot_radius", "finite number >= 0 m"),
    ("radius-array", dict(robot_radius=np.array([0.3, 0.3])), "robot_radius", "finite number >= 0 m"),
]


@pytest.mark.parametrize("overrides,name,allowed", [c[1:] for c in PLAN_CASES], ids=[c[0] for c in PLAN_CASES])
def test_plan_path_bad_arguments(sc, region, overrides, name, allowed):
    kwargs = dict(scenario=sc, region=region, safety_margin=0.15, robot_radius=0.3, settings=PathConfig())
    kwargs.update(overrides)
    with pytest.raises(ValueError) as info:
        plan_path(**kwargs)
    msg = str(info.value)
    if isinstance(info.value, ScenarioError):
        assert info.value.key == name and msg.startswith(f"<argument>: {name}: "), msg
    else:
        assert msg.startswith(f"{name}: "), msg
    assert allowed in msg, msg
    assert not isinstance(info.value, NoPathError)
    assert_raised_in_fovgym(info)


SETTINGS_CASES = [
    ("tolerance-nan", dict(simplify_tolerance=NAN), "simplify_tolerance", "> 0 m"),
    ("tolerance-inf", dict(simplify_tolerance=INF), "simplify_tolerance", "> 0 m"),
    ("tolerance-zero", dict(simplify_tolerance=0.0), "simplify_tolerance", "> 0 m"),
    ("vertices-float", dict(max_vertices=2.5), "max_vertices", "integer >= 8"),
    ("vertices-small", dict(max_vertices=4), "max_vertices", "integer >= 8"),
    ("quad-string", dict(quad_segs="3"), "quad_segs", "integer >= 1"),
    ("quad-float", dict(quad_segs=1.5), "quad_segs", "integer >= 1"),
    ("endpoints-string", dict(allow_endpoints_in_rna="no"), "allow_endpoints_in_rna", "True or False"),
]


@pytest.mark.parametrize("kwargs,name,allowed", [c[1:] for c in SETTINGS_CASES], ids=[c[0] for c in SETTINGS_CASES])
def test_path_settings_bad_values(kwargs, name, allowed):
    with pytest.raises(ValueError) as info:
        PathConfig(**kwargs)
    assert str(info.value).startswith(f"PathConfig.{name}: ") and allowed in str(info.value), str(info.value)
    assert_raised_in_fovgym(info)


ENDPOINT_CASES = [
    ("start-nan", dict(start=(NAN, 0.0)), "start"),
    ("start-one-number", dict(start=(1.0,)), "start"),
    ("goal-string", dict(goal="home"), "goal"),
    ("goal-inf", dict(goal=(0.0, INF)), "goal"),
    ("goal-matrix", dict(goal=np.zeros((2, 2))), "goal"),
]


@pytest.mark.parametrize("kwargs,name", [c[1:] for c in ENDPOINT_CASES], ids=[c[0] for c in ENDPOINT_CASES])
def test_plan_bad_endpoints(sc, region, kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}: expected finite \(x, y\) or \(x, y, yaw\)") as info:
        plan(sc, region, **kwargs)
    assert_raised_in_fovgym(info)


@pytest.mark.parametrize("cls", [ConfigError, ScenarioError])
def test_errors_survive_copy_and_pickle(cls):
    """Ray copies and pickles a trial's exception; a lost message would hide the bad key."""
    err = cls("recipe.yaml", "agent.shield.margin", "unknown key 'margin'")
    for twin in (copy.copy(err), pickle.loads(pickle.dumps(err))):
        assert type(twin) is cls and str(twin) == str(err)
        assert (twin.source, twin.key, twin.problem) == (err.source, err.key, err.problem)


# ------------------------------------------------------------------ counts
def count_inputs() -> int:
    """Broken inputs tried in this file (each parametrised case once)."""
    return (len(DICT_CASES) + len(YAML_CASES) + 1 + len(FACING_AWAY) + len(BEST_VIEW_CASES)
            + len(BAD_RESOLUTIONS) + 1 + 2 + 2 * len(NOT_SCENARIOS) + 2 * len(BAD_XY)
            + len(PLAN_CASES) + len(SETTINGS_CASES) + len(ENDPOINT_CASES))


def test_case_count():
    assert count_inputs() >= 40
    assert len(DICT_CASES) + len(YAML_CASES) >= 40


def test_a_batch_of_one_action_is_refused_by_the_single_env():
    env = gym.make("fovgym/FovNav-v2")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: expected shape \(2,\).*got shape \(1, 2\).*gym.make_vec"):
        env.step(np.zeros((1, 2), np.float32))
    env.close()


def test_a_config_mistake_is_an_env_config_error_not_a_scenario_error_by_name():
    from fovgym.core.errors import EnvConfigError

    with pytest.raises(EnvConfigError, match="FovNav-v2 config: rewrd: unknown key") as info:
        gym.make("fovgym/FovNav-v2", config={"rewrd": {}})
    assert isinstance(info.value, fovgym.ScenarioError)          # still caught as before, for one release
