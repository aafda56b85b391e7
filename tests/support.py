"""Helpers shared by several test modules (not a test module: pytest's ``pythonpath``
setting puts tests/ on sys.path). Fixtures live in conftest.py."""

from __future__ import annotations

import hashlib
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

import fovgym  # noqa: F401  (registers the ids)
from fovgym.envs import FOVNAV_ID, FOVNAV_RANDOM_ID

REPO = Path(__file__).resolve().parent.parent
"""The repository checkout the tests run in."""
TESTS = Path(__file__).resolve().parent

# A small valid scenario; every validation case below breaks exactly one thing in it.
BASE_YAML = """\
name: base
camera:
  h_fov: 1.13
  v_fov: 1.0
  width: 640
  height: 480
  mount_height: 0.4
  tilt_limits: [-1.2, 1.2]
markers:
  - center: [0.0, 2.0, 1.0]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 5
  - center: [0.0, -0.5, 1.0]
    normal: [1.0, 0.0, 0.0]
    size: 0.5
    points: 4
start: [2.2, -1.8, 1.57]
goal: [0.2, 3.65]
goal_tolerance: 0.15
workspace: [-1.0, -3.0, 5.0, 5.0]
obstacles:
  - {center: [3.0, 1.0], size: [0.4, 0.6], yaw: 0.3}
"""


def base() -> dict:
    return yaml.safe_load(BASE_YAML)


def setv(*path_and_value):
    *path, value = path_and_value

    def mutate(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return mutate


def delete(*path):
    def mutate(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return mutate


RANDOM_CONFIG = {"layout": {"pool_size": 3}}


def make_env(env_id: str = FOVNAV_ID) -> gym.Env:
    """Module-level factory (picklable for spawned workers)."""
    config = RANDOM_CONFIG if env_id == FOVNAV_RANDOM_ID else {}
    return gym.make(env_id, config=config)


def trajectory_hash(env_id: str, seed: int, steps: int = 150) -> str:
    """SHA-256 of every observation, reward and flag of ``steps`` seeded random steps."""
    env = make_env(env_id)
    digest = hashlib.sha256()
    try:
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        for _ in range(steps):
            for key in sorted(obs):
                digest.update(np.ascontiguousarray(obs[key]).tobytes())
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            digest.update(np.float64(reward).tobytes() + bytes([terminated, truncated]))
            if terminated or truncated:
                obs, _ = env.reset()
    finally:
        env.close()
    return digest.hexdigest()


def random_occluded_scenario(rng: np.random.Generator, detection: dict | None = None, obstacles: tuple = (1, 4)):
    """A random layout for the camera model: 1-3 markers anywhere in the middle of a 10 m
    workspace, facing any way, and box obstacles (``obstacles`` = [lo, hi) count)."""
    while True:
        markers = []
        for _ in range(rng.integers(1, 4)):
            yaw, lean = rng.uniform(-np.pi, np.pi), rng.uniform(-0.4, 0.4)
            markers.append({"center": [float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)),
                                       float(rng.uniform(0.35, 1.5))],
                            "normal": [float(np.cos(yaw) * np.cos(lean)), float(np.sin(yaw) * np.cos(lean)),
                                       float(np.sin(lean))],
                            "size": float(rng.uniform(0.2, 0.5)), "points": int(rng.choice([4, 5, 9]))})
        boxes = [{"center": [float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4))],
                  "size": [float(rng.uniform(0.2, 1.5)), float(rng.uniform(0.2, 1.5))],
                  "yaw": float(rng.uniform(-3, 3)), "height": float(rng.uniform(0.2, 1.6))}
                 for _ in range(rng.integers(*obstacles))]
        doc = {"name": "random-occluded", "camera": {"h_fov": 1.1, "v_fov": 0.85, "width": 640, "height": 480,
                                                     "mount_height": float(rng.uniform(0.3, 0.9))},
               "markers": markers, "obstacles": boxes, "workspace": [-5, -5, 5, 5],
               "start": [4.9, 4.9, 0.0], "goal": [-4.9, -4.9]}
        if detection is not None:
            doc["detection"] = detection
        try:
            return fovgym.load_scenario(doc, warn_infeasible=False)
        except fovgym.ScenarioError:          # a box over the start or goal: draw again
            continue


TINY_RECIPE = ["env.config.layout.pool_size=2"]
"""The v2 recipe (configs/ppo.yaml) on two layouts of its training pool: small datasets."""
TINY_DATASET = "fovgym/tiny-planner-v0"
"""The dataset of the ``tiny_dataset`` fixture (tests/rl/conftest.py)."""
