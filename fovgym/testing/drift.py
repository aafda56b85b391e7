"""The PyBullet :class:`~fovgym.sim.World` against :mod:`fovgym.sim.motion`, open loop: the same
start and command sequence in both, and the largest errors over the run (m, rad). The motion
model's accuracy test (tests/sim/test_motion.py) and the physics-settings sweep
(scripts/physics_settings.py) both measure it this way."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fovgym.sim import World
from fovgym.sim import motion as mo

if TYPE_CHECKING:
    from fovgym.geometry.scenario import Scenario
    from fovgym.sim import WorldConfig

COMMAND_LIMITS = np.array([1.3, 1.8, 2.5, 2.5])
"""Default command ranges (v m/s, omega rad/s, pan and tilt rates rad/s): 30 % beyond the
robot's limits, so the clipping is exercised too."""


@dataclass(frozen=True)
class Drift:
    """Largest errors of the World against the model over one drive.

    Attributes:
        position: base position, m.
        yaw: base heading, rad.
        head: pan or tilt joint, rad.
        centre: the real optical centre against the ideal mount above the real pose, m.
        unicycle: an ideal unicycle (clipped commands take effect at once) on the same
            commands against the World, m: what the comparison must tell apart.
        step_s: median wall time of one World control step, s.
        collision_step: the step at which the World hit a plate, a box or the workspace's
            edge (the model knows none of them; the drive stops there), or None.
    """

    position: float
    yaw: float
    head: float
    centre: float
    unicycle: float
    step_s: float
    collision_step: int | None = None


def random_commands(rng: np.random.Generator, steps: int, held: bool,
                    limits: np.ndarray = COMMAND_LIMITS) -> np.ndarray:
    """(steps, 4) commands (v, omega, pan rate, tilt rate), uniform within ``limits``: a new
    one every step, or (``held``) each held for 1 to 10 steps."""
    if not held:
        return rng.uniform(-limits, limits, size=(steps, 4))
    rows: list[np.ndarray] = []
    while len(rows) < steps:
        rows += [rng.uniform(-limits, limits)] * int(rng.integers(1, 11))
    return np.array(rows[:steps])


def _unicycle(x: float, y: float, yaw: float, v: float, omega: float, dt: float) -> tuple[float, float, float]:
    if abs(omega) < 1e-12:
        return x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), yaw
    r = v / omega
    return (x + r * (math.sin(yaw + omega * dt) - math.sin(yaw)),
            y - r * (math.cos(yaw + omega * dt) - math.cos(yaw)), yaw + omega * dt)


def drive(scenario: Scenario, config: WorldConfig, commands: np.ndarray,
          model: WorldConfig | None = None) -> Drift:
    """Run the World (from the scenario's start) and the model on ``commands`` ((T, 4), see
    :func:`random_commands`) and return the largest errors (up to a collision, where the
    drive stops). ``model``: the settings the model is derived from (default ``config``;
    e.g. the envs' 60 Hz, to ask whether a World setting keeps the batched env's motion)."""
    par = mo.MotionConfig.from_world_config(config if model is None else model)
    pos = yaw_err = head_err = centre = uni_err = 0.0
    times = []
    hit = None
    with World(scenario, config) as w:
        s = w.state()
        base = [np.array([s.x]), np.array([s.y]), np.array([s.yaw]), np.array([s.v]), np.array([s.omega])]
        head = [np.array([s.pan_joint]), np.array([s.tilt_joint])]
        uni = (s.x, s.y, s.yaw)
        lo, hi = scenario.camera.tilt_limits
        for i, (v, om, pr, tr) in enumerate(np.asarray(commands, dtype=float)):
            w.apply(v, om, pr, tr)
            t0 = time.perf_counter()
            w.step()
            times.append(time.perf_counter() - t0)
            s = w.state()
            if w.in_collision():
                hit = i
                break
            base = list(mo.step_base(par, *base, v, om, out=tuple(base)))
            head = list(mo.step_head(par, *head, pr, tr, (lo, hi))[:2])
            vc, oc = mo.clip_commands(par, [v], [om])
            uni = _unicycle(*uni, vc[0], oc[0], config.control_dt)
            pos = max(pos, math.hypot(s.x - base[0][0], s.y - base[1][0]))
            yaw_err = max(yaw_err, abs(math.remainder(s.yaw - base[2][0], 2 * math.pi)))
            head_err = max(head_err, abs(s.pan_joint - head[0][0]), abs(s.tilt_joint - head[1][0]))
            ideal = mo.optical_centre([s.x], [s.y], scenario.camera.mount_height)[0]
            centre = max(centre, float(np.linalg.norm(s.centre - ideal)))
            uni_err = max(uni_err, math.hypot(s.x - uni[0], s.y - uni[1]))
    return Drift(pos, yaw_err, head_err, centre, uni_err, float(np.median(times)), hit)
