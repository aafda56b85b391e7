"""AprilTag 36h11 markers in the PyBullet world and OpenCV as their detector (fovgym.sim.tags,
fovgym.sim.markers' ``apriltag`` style, fovgym.sim.detector, ``FovNavEnv.camera_image``).

The tests that run OpenCV skip, naming the extra, when ``cv2`` is not installed (``pip install
'fovgym[vision]'``; ``[dev]`` includes it)."""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import fovgym
from fovgym.geometry.detection import detectable
from fovgym.geometry.scenario import TAG_FAMILY_SIZE, shipped_scenarios
from fovgym.sim import World
from fovgym.sim import markers as mk
from fovgym.sim.tags import tag_cells

HAS_CV2 = importlib.util.find_spec("cv2") is not None
needs_cv2 = pytest.mark.skipif(not HAS_CV2, reason="needs OpenCV, the [vision] extra: pip install 'fovgym[vision]'")

CORNER_TOLERANCE_PX = 1.0
"""A detected corner lies within this of the projected tag corner (close, frontal view)."""
FRONTAL_TRANSLATION_TOLERANCE_M = 0.005
FRONTAL_ROTATION_TOLERANCE_DEG = 8.0
"""solvePnP's pose of a 0.3 m tag seen head-on from 0.6 m (about 250 px wide): within 5 mm and
8 degrees. Head-on is the worst case of a planar tag's rotation: the two IPPE solutions meet
there and the rotation error grows like the square root of the corner noise (0.05 px of
Gaussian noise on exact projections gives 1.5 degrees median, 0.3 px 3.5 degrees; measured
on renders 1.4-5.4 degrees); the translation is well determined (0.3-3 mm)."""
SURE_PX = 25.0
"""Apparent size fx s cos(angle) / d, px, from which OpenCV decoded 95-100% of the sweep's tags
(``scripts/calibrate_detection.py``)."""
OBLIQUE_ROTATION_TOLERANCE_DEG = 1.0
"""The same tag 30 degrees off its normal, where the rotation is well determined (measured
0.01-0.1 degrees, 0.3 mm)."""


def _frontal_scenario(**marker) -> dict:
    return {"name": "frontal",
            "camera": {"h_fov": 1.13, "v_fov": 0.8873, "width": 640, "height": 480, "mount_height": 0.4},
            "markers": [{"center": [0.0, 0.0, 0.4], "normal": [1.0, 0.0, 0.0], "size": 0.3, "points": 5,
                         "tag_id": 17, **marker}],
            "start": [1.5, 0.0, math.pi], "goal": [3.0, 1.0], "workspace": [-1.0, -3.0, 5.0, 3.0]}


@pytest.fixture(scope="module")
def frontal():
    scenario = fovgym.load_scenario(_frontal_scenario())
    world = World(scenario, marker_style="apriltag")
    yield scenario, world
    world.close()


# ---------------------------------------------------------------------------- textures (no OpenCV)
def test_pattern_textures_of_v0_v1_are_unchanged():
    """The v0/v1 drawing keeps its cache key and its pixels (digests of fovgym 0.2's textures)."""
    scenario = fovgym.load_scenario("paper_sim")
    visual = mk.marker_visual(scenario.markers[0], 0)
    assert visual.texture_key() == (
        "marker-texture v1 px=512 size=0.5 half=0.325 dot=0.05 rgb=(255, 0, 0) seed=0 dots=0.000000:0.000000,"
        "-0.250000:-0.250000,0.250000:-0.250000,0.250000:0.250000,-0.250000:0.250000")
    assert hashlib.sha256(visual.texture().tobytes()).hexdigest()[:16] == "cee28975b37e320b"
    second = mk.marker_visual(scenario.markers[1], 1)
    assert hashlib.sha256(second.texture().tobytes()).hexdigest()[:16] == "9518ed55f37e8cec"


def test_tag_texture_has_its_own_key_and_draws_the_tag():
    marker = fovgym.load_scenario("paper_sim").markers[0]
    tag = mk.marker_visual(marker, 0, style="apriltag", tag_id=5)
    assert tag.texture_key() != mk.marker_visual(marker, 0).texture_key()
    assert "apriltag36h11" in tag.texture_key() and "tag=5" in tag.texture_key()
    assert tag.texture_key() != mk.marker_visual(marker, 0, style="apriltag", tag_id=6).texture_key()
    tex = tag.texture()
    px, half, size = mk.TEXTURE_PX, tag.half_side, tag.size
    # sample the centre of each of the 8 x 8 cells: black border, the tag's bits inside
    cells = tag_cells(5)
    for r in range(8):
        for c in range(8):
            a = -size / 2 + (c + 0.5) * size / 8
            b = size / 2 - (r + 0.5) * size / 8
            col, row = int((a + half) / (2 * half) * px), int((half - b) / (2 * half) * px)
            assert (tex[row, col, 1] > 128) == cells[r, c], (r, c)
    quiet = tex[: int(px * mk.QUIET_ZONE / 1.3) - 2]
    assert (quiet == mk.TAG_WHITE).all()                           # quiet zone white, no dot on it
    red = (tex[..., 0] == 255) & (tex[..., 1] == 0)
    assert red.any() and not (red & (tex[..., 2] > 0)).any()


def test_tag_cells_validate_the_id():
    assert tag_cells(0).shape == (8, 8) and not tag_cells(0)[0].any()
    for bad in (-1, TAG_FAMILY_SIZE, 1.5, True):
        with pytest.raises(ValueError, match="tag_id"):
            tag_cells(bad)


def test_marker_style_is_checked():
    with pytest.raises(ValueError, match="marker_style"):
        World("paper_sim", marker_style="aruco")


def test_detector_without_opencv_names_the_extra(monkeypatch):
    from fovgym.sim import detector

    monkeypatch.setitem(sys.modules, "cv2", None)
    with pytest.raises(ImportError, match=r"\[vision\]"):
        detector.detect_tags(np.zeros((8, 8, 3), np.uint8))


# ---------------------------------------------------------------------------- OpenCV
@needs_cv2
def test_shipped_bits_are_opencvs():
    import cv2

    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    assert dictionary.bytesList.shape[0] == TAG_FAMILY_SIZE
    for tag_id in (0, 1, 7, 100, TAG_FAMILY_SIZE - 1):
        image = cv2.aruco.generateImageMarker(dictionary, tag_id, 8, borderBits=1)
        assert ((image > 127) == tag_cells(tag_id)).all(), tag_id


@needs_cv2
def test_tag_id_and_corners_found_within_1px(frontal):
    from fovgym.sim.detector import corner_errors, detect_tags

    scenario, world = frontal
    for x, pan_offset, tilt in ((0.6137, 0.0, 0.0), (1.2137, 0.12, -0.05), (0.9137, -0.2, 0.08)):
        state = world.reset(x, 0.05, math.pi, math.pi + pan_offset, tilt)
        found = detect_tags(world.render_camera(640))
        assert [d.tag_id for d in found] == [17]
        errors = corner_errors(found[0].corners, scenario.markers[0], scenario.camera, state.centre, state.pan,
                               state.tilt)
        assert errors.max() <= CORNER_TOLERANCE_PX, (x, errors)


@needs_cv2
def test_solvepnp_pose_within_tolerance(frontal):
    from fovgym.sim.detector import detect_markers, estimate_pose, pose_error, true_tag_pose

    scenario, world = frontal
    marker = scenario.markers[0]
    views = ((0.6137, 0.0137, 0.0, FRONTAL_ROTATION_TOLERANCE_DEG),
             (0.6137 * math.cos(0.5236), 0.6137 * math.sin(0.5236), None, OBLIQUE_ROTATION_TOLERANCE_DEG))
    for x, y, pan, rotation_tolerance in views:
        pan = math.atan2(-y, -x) if pan is None else math.pi
        state = world.reset(x, y, pan, pan, 0.0)
        found = detect_markers(world.render_camera(640), scenario)
        estimate = estimate_pose(found[0].corners, scenario.camera, marker.size)
        truth = true_tag_pose(marker, state.centre, state.pan, state.tilt)
        dt, dr = pose_error(estimate, truth)
        assert dt <= FRONTAL_TRANSLATION_TOLERANCE_M and math.degrees(dr) <= rotation_tolerance, (x, y, dt, dr)
        assert abs(estimate.distance - truth.distance) <= FRONTAL_TRANSLATION_TOLERANCE_M


@needs_cv2
def test_estimate_pose_checks_its_arguments(frontal):
    from fovgym.sim.detector import estimate_pose

    scenario, _ = frontal
    with pytest.raises(ValueError, match="corners"):
        estimate_pose(np.zeros((3, 2)), scenario.camera, 0.3)
    with pytest.raises(ValueError, match="tag_size"):
        estimate_pose(np.eye(4, 2) * 100, scenario.camera, -1.0)


@needs_cv2
def test_fully_occluded_marker_is_not_detected_and_the_env_agrees():
    """A box stands between the camera and marker 0; marker 1 is in the open."""
    from fovgym.sim.detector import detect_markers

    doc = _frontal_scenario()
    doc["markers"].append({"center": [0.0, 1.2, 0.4], "normal": [1.0, 0.0, 0.0], "size": 0.3, "points": 4})
    doc["obstacles"] = [{"center": [0.8, 0.1], "size": [0.1, 0.8], "height": 1.0}]
    doc["start"] = [1.6137, 0.6, math.pi]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # the start lies inside RNA under the camera model
        env = gym.make("fovgym/FovNav-v2", scenario=doc,
                       config={"reset": {"start_xy_noise": 0.0, "start_yaw_noise": 0.0}})
    try:
        _, info = env.reset(seed=0)
        unwrapped = env.unwrapped
        found = detect_markers(unwrapped.camera_image(), unwrapped.scenario)
        assert sorted(found) == [1]
        assert not info["visible"][:5].any() and info["visible"][5:9].all()
        state = unwrapped.world.state()
        assert not detectable(unwrapped.scenario, state.centre)[0, :5].any()
    finally:
        env.close()


@needs_cv2
@pytest.mark.parametrize("name", shipped_scenarios())
def test_tags_decode_from_the_start_of_every_shipped_scenario(name):
    """``camera_image()`` of FovNav-v2 at the start pose: OpenCV decodes every marker the env
    has in view there and that is at least ``SURE_PX`` large, with its own tag id, and no other
    tag. (low_boxes' second marker, 22 px in its 320 px image at 6.2 m, is in the 10-25 px band
    where OpenCV decodes some tags and not others: docs/detection.md.)"""
    from fovgym.sim.detector import detect_markers, detect_tags

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make("fovgym/FovNav-v2", scenario=name)
    try:
        _, info = env.reset(seed=0)
        unwrapped = env.unwrapped
        image = unwrapped.camera_image()
        camera = unwrapped.scenario.camera
        assert image.shape == (camera.height, camera.width, 3) and image.dtype == np.uint8
        found = detect_markers(image, unwrapped.scenario)
        counts = [len(m.feature_points()) for m in unwrapped.scenario.markers]
        bounds = np.cumsum([0] + counts)
        in_view = [bool(info["visible"][a:b].all()) for a, b in zip(bounds[:-1], bounds[1:])]
        state = unwrapped.world.state()
        sure = [camera.fx * m.size * float((state.centre - m.center) @ m.normal)
                / float(np.sum((state.centre - m.center) ** 2)) >= SURE_PX for m in unwrapped.scenario.markers]
        assert found and set(found) >= {i for i, (v, big) in enumerate(zip(in_view, sure)) if v and big}
        assert len(detect_tags(image)) == len(found)
        for i, detection in found.items():
            assert detection.tag_id == unwrapped.scenario.tag_ids()[i]
    finally:
        env.close()


@needs_cv2
def test_v1_images_carry_no_tag():
    from fovgym.sim.detector import detect_tags

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make("fovgym/FovNav-v1", scenario="paper_experiment")
    try:
        env.reset(seed=0)
        assert env.unwrapped.marker_style == "pattern"
        assert detect_tags(env.unwrapped.camera_image()) == []
    finally:
        env.close()
