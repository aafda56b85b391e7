"""OpenCV as the judge of "in view": the evaluation mode ``fovgym eval --visibility detector``.

:class:`DetectorView` wraps a PyBullet FovNav env of a v2 id (its markers are AprilTag 36h11
tags). After the reset and after every step it renders ``camera_image()`` at the scenario
camera's resolution, runs :func:`fovgym.sim.detector.detect_tags` and replaces the env's
verdict in ``info`` with the detector's: a marker is in view when OpenCV decodes its tag, and
then all its feature points are (a detector sees a tag whole). The episode itself runs as in
the env (the policy's observation, the reward and the termination are the env's, from its
camera model); what is scored changes:

- ``info["visible"]``: (N,) bool, the points of the decoded markers (the points a random
  layout lacks read False, as in the env);
- ``info["visible_fraction"]``: the share of the layout's points that are;
- ``info["cost"]``: 1.0 on a step with a marker not decoded, else 0.0;
- ``info["detected"]``: (K,) bool, per marker;
- ``info["pose_error"]``: (K, 2) float, per marker the error of OpenCV's square-tag PnP
  (:func:`fovgym.sim.detector.estimate_pose`) against the marker's true pose in the camera
  frame: translation in cm and rotation in degrees (NaN for a marker not decoded);
- ``info["env_visible"]``, ``info["env_cost"]``: the env's own verdict, kept.

``info["margins"]`` stays the env's (the projected feature points' pixel distances to the
image edges), so the margin columns of an evaluation mean what they mean elsewhere. It needs
OpenCV (the ``[vision]`` extra) and costs a render and a detection per step (about 50-250 ms
at 640-1280 px wide, docs/detection.md).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from fovgym.core.errors import ConfigError
from fovgym.envs import env_version
from fovgym.sim.detector import cv2_module, detect_markers, estimate_pose, pose_error, true_tag_pose

VISIBILITY_MODES = ("env", "detector")
"""``fovgym eval --visibility``: the env's own model (default) or OpenCV's detection."""
DETECTOR_MIN_VERSION = 2
"""The first env version whose markers are AprilTags (v0 and v1 keep a pattern no detector decodes)."""


def check_visibility(visibility: str, env_id: str) -> None:
    """Raise ConfigError unless ``visibility`` is one of :data:`VISIBILITY_MODES` and, for the
    detector, ``env_id`` is a PyBullet id of version >= 2 and OpenCV is installed."""
    if visibility not in VISIBILITY_MODES:
        raise ConfigError("--visibility", "", f"expected one of {', '.join(VISIBILITY_MODES)}, got {visibility!r}")
    if visibility != "detector":
        return
    if env_version(env_id) < DETECTOR_MIN_VERSION:
        raise ConfigError("--visibility", "detector", f"needs a v{DETECTOR_MIN_VERSION} env id (its markers are "
                          f"AprilTags that OpenCV decodes), got {env_id} (v{env_version(env_id)})")
    try:
        cv2_module()
    except ImportError as exc:
        raise ConfigError("--visibility", "detector", str(exc)) from None


class DetectorView(gym.Wrapper):
    """The env with OpenCV's verdict in ``info`` (see the module notes); ``env`` is a PyBullet
    FovNav env of a v2 id (``gym.make("fovgym/FovNav-v2", ...)``, wrappers allowed)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        if not hasattr(env.unwrapped, "camera_image"):
            raise ValueError(f"env: expected a PyBullet FovNav env (with camera_image()), got {env.unwrapped!r}")
        if getattr(env.unwrapped, "marker_style", None) != "apriltag":
            raise ValueError("env: its markers are not AprilTags (a v0 or v1 id); use a v2 id for the detector")
        cv2_module()

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._judge(info)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._judge(info)

    def _judge(self, info: dict[str, Any]) -> dict[str, Any]:
        env = self.env.unwrapped
        scenario = env.scenario
        found = detect_markers(env.camera_image(), scenario)
        counts = [len(m.feature_points()) for m in scenario.markers]
        detected = np.array([k in found for k in range(len(counts))], dtype=bool)
        visible = np.zeros_like(np.asarray(info["visible"], dtype=bool))
        visible[:sum(counts)] = np.repeat(detected, counts)
        state = env.world.state()
        errors = np.full((len(counts), 2), np.nan)
        for k, detection in found.items():
            marker = scenario.markers[k]
            dt, dr = pose_error(estimate_pose(detection.corners, scenario.camera, marker.size),
                                true_tag_pose(marker, state.centre, state.pan, state.tilt))
            errors[k] = (100.0 * dt, math.degrees(dr))
        out = dict(info)
        out["env_visible"], out["env_cost"] = info["visible"], info["cost"]
        out["visible"] = visible
        out["visible_fraction"] = float(visible.sum() / max(sum(counts), 1))
        out["cost"] = 0.0 if detected.all() else 1.0
        out["detected"] = detected
        out["pose_error"] = errors
        return out
