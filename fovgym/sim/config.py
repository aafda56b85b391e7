"""Configuration of the PyBullet world: frequencies and robot limits."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class WorldConfig:
    """Settings of :class:`fovgym.sim.World`.

    Attributes:
        physics_hz: physics rate, Hz; a multiple of ``control_hz``.
        control_hz: control rate, Hz; one :meth:`World.step` lasts ``1/control_hz`` s.
        max_linear_speed: forward speed limit of the base, m/s (both directions).
        max_yaw_rate: yaw-rate limit of the base, rad/s.
        max_pan_rate: pan joint speed limit, rad/s.
        max_tilt_rate: tilt joint speed limit, rad/s.
        wheel_radius: radius of the driven wheels, m.
        track: distance between the driven wheels' contact points, m.
        wheel_torque: maximum torque of each wheel motor, N m. Each physics step a wheel
            motor reaches its target speed or applies this torque (PyBullet used to get
            substeps times it, see World). With the 7.1 kg robot and its wheels' 0.006 kg m^2
            spin inertia the base accelerates at up to 3.6 m/s^2 and yaws at up to
            20 rad/s^2 (measured, and :mod:`fovgym.sim.motion`'s model), below the wheels'
            friction limit.
        head_torque: maximum torque of the pan and tilt motors, N m.
        gravity: gravitational acceleration, m/s^2 (acts along -z).
        solver_iterations: maximum constraint-solver iterations per physics step (PyBullet's
            default is 50). At the env's 60 Hz, 10 left the contacts unconverged: under hard
            command changes the wheels briefly lost traction and the base drifted up to 14 cm
            and 0.2 rad from the torque-limited response over 200 random steps; at 20 it stays
            within ~2 cm and 0.02 rad of :mod:`fovgym.sim.motion` (docs/motion_model.md), for ~6 %
            more time per step (142 -> 151 us per 60 Hz control step here). Over a 1 s drive
            the pan/tilt joints held at rate 0 drift by < 2e-5 rad.
        solver_residual: the solver stops early once its residual is below this. Keep
            it small: 1e-4 lets the held pan/tilt joints drift by ~6 mrad per second (and
            1e-5 lets the base drift 32 cm from the model in 200 steps).
        cone_friction: PyBullet's friction cone (its default, True) or the pyramid
            approximation (False). Neither is reliably closer to :mod:`fovgym.sim.motion` or
            much cheaper at 60 Hz (scripts/physics_settings.py, docs/motion_model.md
            "Physics settings"); the envs keep the cone.
    """

    physics_hz: int = 240
    control_hz: int = 10
    max_linear_speed: float = 1.0
    max_yaw_rate: float = 1.5
    max_pan_rate: float = 2.0
    max_tilt_rate: float = 2.0
    wheel_radius: float = 0.07
    track: float = 0.42
    wheel_torque: float = 1.2
    head_torque: float = 1.0
    gravity: float = 9.81
    solver_iterations: int = 20
    solver_residual: float = 1e-7
    cone_friction: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.cone_friction, bool):
            raise ValueError(f"WorldConfig.cone_friction: expected True or False, got {self.cone_friction!r}")
        for f in fields(self):
            if f.name == "cone_friction":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"WorldConfig.{f.name}: expected a finite number, got {value!r}")
            if value <= 0 and f.name != "gravity":
                raise ValueError(f"WorldConfig.{f.name}: expected a value > 0, got {value!r}")
        for name in ("physics_hz", "control_hz", "solver_iterations"):
            if int(getattr(self, name)) != getattr(self, name):
                raise ValueError(f"WorldConfig.{name}: expected a whole number, got {getattr(self, name)!r}")
        if self.physics_hz % self.control_hz:
            raise ValueError(f"WorldConfig.physics_hz: expected a multiple of control_hz={self.control_hz}, "
                             f"got {self.physics_hz}")
        if not 0.02 <= self.wheel_radius <= 0.15:
            raise ValueError(f"WorldConfig.wheel_radius: expected 0.02 to 0.15 m, got {self.wheel_radius}")
        if not 0.25 <= self.track <= 1.0:
            raise ValueError(f"WorldConfig.track: expected 0.25 to 1.0 m, got {self.track}")
        if self.gravity < 0:
            raise ValueError(f"WorldConfig.gravity: expected a value >= 0 (it acts along -z), got {self.gravity}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(self.physics_hz) // int(self.control_hz)

    @property
    def control_dt(self) -> float:
        """Duration of one control step, s."""
        return 1.0 / self.control_hz
