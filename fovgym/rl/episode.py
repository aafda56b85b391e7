"""One evaluation episode of one policy, measured: success, path, SPL, view, margins, cost."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import gymnasium as gym
import numpy as np

from fovgym.geometry.camera import BEHIND_PX
from fovgym.planners import NoPathError, RNAPlanner

if TYPE_CHECKING:
    from fovgym.rl.policy import Policy

BEHIND_CAMERA_PX = BEHIND_PX / 2
"""A step whose smallest margin is at or below this (px) had a point behind the camera
(margins about -1e6 px, :data:`fovgym.geometry.camera.BEHIND_PX`): counted in
``Episode.behind_camera_steps``, never reported as a pixel margin."""


@dataclass
class Episode:
    """One episode of one policy. Lengths in m, times in s, margins in px."""

    policy: str
    scenario: str
    seed: int
    success: bool
    collision: bool
    steps: int
    path_length: float
    reference_length: float            # RNA planner's planned path length (nan: no path)
    spl: float
    in_view_fraction: float
    min_margin: float                  # px, over steps with every point in front (nan: none)
    cost: float
    time_to_goal: float                # nan unless success
    ret: float
    behind_camera_steps: int = 0       # steps with a feature point behind the camera
    replaced_actions: int | None = None  # actions the RNA shield replaced (None: no shield)
    time_limit: bool = False           # ended by the time limit (truncated)
    error: str = ""
    trajectory: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    margins: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    times: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def record(self) -> dict[str, Any]:
        """The scalar fields (for JSON/CSV)."""
        out = asdict(self)
        for key in ("trajectory", "margins", "times"):
            out.pop(key)
        return out


def run_episode(env: gym.Env, policy: Policy, seed: int, label: str, scenario: str,
                reference_length: float, frames: list[np.ndarray] | None = None) -> Episode:
    """Run one episode (reset with ``seed``) and measure it; a NoPathError ends it as a failure.
    With a ``frames`` list, ``env.render()`` (an ``rgb_array`` env) is appended after the
    reset and after every step."""
    obs, info = env.reset(seed=seed)
    policy.reset()
    record = (lambda: frames.append(env.render())) if frames is not None else (lambda: None)
    record()
    dt = 1.0 / env.unwrapped.config.world.control_hz
    traj, margins, costs = [info["pose"][:2]], [info["margins"]], []
    ret, steps, error = 0.0, 0, ""
    info_last = info
    terminated = truncated = False
    replaced0 = getattr(policy, "interventions", None)      # a shielded policy counts its replacements
    try:
        while True:
            obs, reward, terminated, truncated, info_last = env.step(policy.act(obs))
            ret += float(reward)
            steps += 1
            traj.append(info_last["pose"][:2])
            margins.append(info_last["margins"])
            costs.append(float(info_last["cost"]))
            record()
            if terminated or truncated:
                break
    except NoPathError as exc:
        error = f"NoPathError: {exc}"
    traj_a, margins_a = np.array(traj), np.array(margins)
    success = bool(info_last.get("is_success", False)) and not error
    length = float(np.hypot(*np.diff(traj_a, axis=0).T).sum()) if len(traj_a) > 1 else 0.0
    step_min = (margins_a[1:] if steps else margins_a).min(axis=1)
    behind = step_min <= BEHIND_CAMERA_PX
    front = step_min[~behind]
    in_view = float(np.mean(np.array(costs) == 0.0)) if costs else float("nan")
    spl = (float(success) * reference_length / max(length, reference_length)
           if math.isfinite(reference_length) and reference_length > 0 else float("nan"))
    return Episode(policy=label, scenario=scenario, seed=seed, success=success,
                   collision=bool(info_last.get("collision", False) or info_last.get("out_of_workspace", False)),
                   steps=steps, path_length=length, reference_length=reference_length, spl=spl,
                   in_view_fraction=in_view, min_margin=float(front.min()) if front.size else float("nan"),
                   behind_camera_steps=int(behind.sum()),
                   cost=float(sum(costs)), time_to_goal=steps * dt if success else float("nan"), ret=ret,
                   replaced_actions=None if replaced0 is None else int(policy.interventions - replaced0),
                   time_limit=bool(truncated and not terminated) and not error, error=error, trajectory=traj_a,
                   margins=margins_a, times=np.arange(len(traj_a)) * dt)


def reference_lengths(env: gym.Env, seeds: Sequence[int]) -> dict[int, float]:
    """Length (m) of the RNA planner's planned path from each seed's start (nan: no path)."""
    planner = RNAPlanner(env.unwrapped)
    out = {}
    for seed in seeds:
        env.reset(seed=seed)
        try:
            planner.reset()
            planner.act()
            out[seed] = float(planner.plan.length)
        except NoPathError:
            out[seed] = float("nan")
    return out

