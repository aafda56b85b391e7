"""The robot URDF: a template in ``assets/`` filled with the wheel and mast sizes.

Body frame: origin at the midpoint of the driven axle at wheel-centre height, x forward,
y left, z up. The optical centre sits directly above the origin at the camera's mount
height; the pan axis (z) and the tilt axis (horizontal) meet there.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from string import Template

from fovgym.core.cache import cached_file
from fovgym.geometry.scenario import CameraConfig
from fovgym.sim.config import WorldConfig

TEMPLATE = Path(__file__).resolve().parent / "assets" / "robot.urdf.in"

CHASSIS_LENGTH = 0.50   # m
CHASSIS_HEIGHT = 0.12   # m
GROUND_CLEARANCE = 0.04  # m, chassis bottom above the ground
CHASSIS_REAR = 0.35     # m, chassis extends from -CHASSIS_REAR to CHASSIS_LENGTH - CHASSIS_REAR
COM_X = -0.05           # m, centre of mass behind the axle: ~80 % of the weight on the wheels
CASTER_RADIUS = 0.03    # m
CASTER_X = -0.28        # m, rear caster
FRONT_CASTER_X = 0.12   # m, front caster: a pitch stop under hard braking
WHEEL_WIDTH = 0.04      # m
HEAD_CLEARANCE = 0.10   # m, free space between the chassis top and the optical centre
# inertials (fovgym.sim.motion derives the base's effective mass and yaw inertia from these)
BASE_MASS = 6.0                      # kg, chassis, casters and mast
BASE_INERTIA = (0.09, 0.14, 0.19)    # kg m^2, principal (x, y, z) about the base's centre of mass
WHEEL_MASS = 0.4                     # kg, each driven wheel
# each wheel about a diameter and about its axle; the axle value includes the gearmotor's
# reflected rotor inertia: with a bare 0.001 kg m^2 wheel the motor could spin a lightly
# loaded wheel up within one 60 Hz physics step and the wheel skidded (docs/motion_model.md)
WHEEL_INERTIA = (0.0033, 0.006)      # kg m^2
HEAD_MASS = 0.15                     # kg, each of the pan stage and the camera head
HEAD_INERTIA = 0.0001                # kg m^2, each head link, about any axis through its origin
JOINTS = ("left_wheel_joint", "right_wheel_joint", "pan_joint", "tilt_joint")


@dataclass(frozen=True)
class RobotGeometry:
    """Dimensions of one robot build, m (body frame)."""

    wheel_radius: float
    track: float
    mount_height: float

    @property
    def chassis_top(self) -> float:
        """Height of the chassis top above the ground, m."""
        return GROUND_CLEARANCE + CHASSIS_HEIGHT

    @property
    def min_mount_height(self) -> float:
        return self.chassis_top + HEAD_CLEARANCE

    @property
    def pan_z(self) -> float:
        """Optical centre above the base origin, m."""
        return self.mount_height - self.wheel_radius


@lru_cache(maxsize=1)
def _template() -> Template:
    return Template(TEMPLATE.read_text())


def robot_urdf(camera: CameraConfig, config: WorldConfig) -> Path:
    """Write (once) and return the URDF of the robot for this camera and config.

    Raises:
        ValueError: if ``camera.mount_height`` leaves no room for the chassis.
    """
    geo = RobotGeometry(config.wheel_radius, config.track, camera.mount_height)
    if camera.mount_height < geo.min_mount_height:
        raise ValueError(f"camera.mount_height: expected >= {geo.min_mount_height:.2f} m for this robot "
                         f"(chassis top {geo.chassis_top:.2f} m), got {camera.mount_height}")
    r = geo.wheel_radius
    chassis_z = GROUND_CLEARANCE + CHASSIS_HEIGHT / 2 - r
    mast_bottom = geo.chassis_top - r
    mast_top = geo.pan_z - 0.09     # the pan stage's neck covers the last 6 cm
    values = {
        "chassis_x": CHASSIS_LENGTH / 2 - CHASSIS_REAR,
        "com_x": COM_X,
        "chassis_z": chassis_z,
        "chassis_length": CHASSIS_LENGTH,
        "chassis_width": geo.track - WHEEL_WIDTH - 0.02,
        "chassis_height": CHASSIS_HEIGHT,
        "caster_x": CASTER_X,
        "front_caster_x": FRONT_CASTER_X,
        "caster_z": CASTER_RADIUS - r,
        "caster_radius": CASTER_RADIUS,
        "mast_z": (mast_bottom + mast_top) / 2,
        "mast_length": mast_top - mast_bottom,
        "wheel_radius": r,
        "wheel_width": WHEEL_WIDTH,
        "half_track": geo.track / 2,
        "pan_z": geo.pan_z,
        "tilt_lower": camera.tilt_limits[0],
        "tilt_upper": camera.tilt_limits[1],
        "tilt_speed": config.max_tilt_rate,
        "head_effort": config.head_torque,
        "base_mass": BASE_MASS,
        "base_ixx": BASE_INERTIA[0],
        "base_iyy": BASE_INERTIA[1],
        "base_izz": BASE_INERTIA[2],
        "wheel_mass": WHEEL_MASS,
        "wheel_ixx": WHEEL_INERTIA[0],
        "wheel_iyy": WHEEL_INERTIA[1],
        "head_mass": HEAD_MASS,
        "head_i": HEAD_INERTIA,
    }
    text = _template().substitute({k: repr(float(v)) for k, v in values.items()})
    return cached_file("urdf", "robot", "urdf", text, text.encode)
