"""``fovgym eval --visibility detector``: OpenCV's detection as the judge of "in view"
(fovgym.rl.detector_view). Skips, naming the extra, without OpenCV."""

from __future__ import annotations

import importlib.util
import json
import warnings

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401  (registers the ids)
from fovgym.core.errors import ConfigError
from fovgym.rl.detector_view import DetectorView, check_visibility

pytestmark = pytest.mark.skipif(importlib.util.find_spec("cv2") is None,
                                reason="needs OpenCV, the [vision] extra: pip install 'fovgym[vision]'")


def test_info_carries_the_detectors_verdict_and_pose_errors():
    env = DetectorView(gym.make("fovgym/FovNav-v2", scenario="paper_experiment"))
    try:
        _, info = env.reset(seed=0)
        for _ in range(3):
            _, _, _, _, info = env.step(np.array([0.5, 0.0]))
        assert info["detected"].shape == (2,) and info["detected"].all()
        assert info["cost"] == 0.0 and info["visible"][:10].all() and info["visible_fraction"] == 1.0
        assert info["pose_error"].shape == (2, 2) and np.isfinite(info["pose_error"]).all()
        assert (info["pose_error"][:, 0] < 20.0).all()               # cm, the markers at 2-3 m
        assert "env_visible" in info and "env_cost" in info
    finally:
        env.close()


def test_an_undecoded_marker_costs():
    env = DetectorView(gym.make("fovgym/FovNav-v2", scenario="paper_experiment"))
    try:
        _, info = env.reset(seed=0)
        assert info["detected"].all()
        world = env.unwrapped.world
        state = world.state()
        world.reset(state.x, state.y, state.yaw, state.pan + np.pi, 0.0)      # the head turned away from the wall
        judged = env._judge(info)
        assert not judged["detected"].any() and judged["cost"] == 1.0
        assert np.isnan(judged["pose_error"]).all() and not judged["visible"].any()
    finally:
        env.close()


def test_the_detector_needs_a_v2_id():
    with pytest.raises(ConfigError, match="v2"):
        check_visibility("detector", "fovgym/FovNav-v1")
    with pytest.raises(ConfigError, match="expected one of"):
        check_visibility("camera", "fovgym/FovNav-v2")
    check_visibility("env", "fovgym/FovNav-v0")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v1 = gym.make("fovgym/FovNav-v1", scenario="paper_experiment")
    try:
        with pytest.raises(ValueError, match="AprilTags"):
            DetectorView(v1)
    finally:
        v1.close()


def test_fovgym_eval_with_the_detector_writes_the_usual_table(tmp_path, capsys):
    from fovgym.cli import main

    main(["eval", "rna_planner", "--env", "fovgym/FovNav-v2", "--scenario", "paper_experiment", "--seeds", "0",
          "--visibility", "detector", "--out", str(tmp_path), "--no-figures"])
    table = (tmp_path / "summary.md").read_text()
    assert "| rna_planner | 1 | 100% | 100% |" in table
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["meta"]["visibility"] == "detector"
    assert "steps all in view" in capsys.readouterr().out


@pytest.mark.slow
def test_the_calibration_script_runs(tmp_path):
    """``scripts/calibrate_detection.py --quick``: a minute; the docs' run takes five."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "scripts" / "calibrate_detection.py"
    subprocess.run([sys.executable, str(script), "--quick", "--out", str(tmp_path)], check=True, timeout=600)
    result = json.loads((tmp_path / "detection_calibration.json").read_text())
    assert 0 < result["limits"]["max_view_angle"] <= 1.5708
    assert (tmp_path / "detection_calibration.png").stat().st_size > 10_000
    assert result["agreement"]["held out: shipped scenarios"]["agreement"] > 0.8
