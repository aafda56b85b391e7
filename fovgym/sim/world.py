"""The PyBullet world: ground, differential-drive robot with a pan-tilt camera, markers
and box obstacles, all in one PyBullet client owned by :class:`World`.

Frames (docs/scenarios.md, "Frames and units"): world z up, ground z = 0, yaw from +x towards +y. Pan psi is the
world yaw of the optical axis (pan joint angle = psi - base yaw), tilt tau its elevation
(positive up). Every PyBullet call passes ``physicsClientId``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Mapping

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.core.cache import cached_file
from fovgym.geometry.scenario import CameraConfig, Scenario, load_scenario
from fovgym.sim import markers as mk
from fovgym.sim.bullet import p, quietly
from fovgym.sim.config import WorldConfig
from fovgym.sim.render import camera_at_resolution, projection_matrix, view_matrix
from fovgym.sim.robot import JOINTS, robot_urdf

GROUND_MARGIN = 4.0   # m, floor drawn beyond the workspace on every side
STATIC_FILTER = 2
"""Bullet's collision filter group of static bodies (btBroadphaseProxy::StaticFilter): every
body of the world but the robot, which is dynamic (group 1)."""


class Connection(str, Enum):
    """How the PyBullet client runs: headless (``"direct"``) or with a window (``"gui"``)."""

    DIRECT = "direct"
    GUI = "gui"

    @classmethod
    def parse(cls, value: "str | Connection") -> "Connection":
        try:
            return cls(value)
        except ValueError:
            allowed = ", ".join(repr(c.value) for c in cls)
            raise ValueError(f"connection: expected one of {allowed}, got {value!r}") from None


@dataclass(frozen=True, slots=True)
class RobotState:
    """Robot state after a reset or a step.

    Attributes:
        x, y: base reference point (base origin projected on the ground), world, m.
        yaw: heading of the base, rad in (-pi, pi].
        v: forward speed of the base along its heading, m/s.
        omega: yaw rate of the base, rad/s.
        pan: psi, world yaw of the optical axis, rad in (-pi, pi].
        tilt: tau, elevation of the optical axis, rad (positive up).
        pan_joint: pan joint angle psi - yaw, rad (unwrapped).
        tilt_joint: tilt joint angle, rad (equals tau on level ground).
        centre: (3,) optical centre, world, m.
        time: simulated time since the last reset, s.
    """

    x: float
    y: float
    yaw: float
    v: float
    omega: float
    pan: float
    tilt: float
    pan_joint: float
    tilt_joint: float
    centre: np.ndarray
    time: float


class World:
    """One PyBullet simulation of a scenario.

    Args:
        scenario: a :class:`Scenario`, or anything :func:`fovgym.load_scenario` accepts.
        config: frequencies and robot limits (defaults: :class:`WorldConfig`).
        connection: ``"direct"`` (headless, default) or ``"gui"``.
        marker_style: what the marker squares show (:class:`fovgym.sim.markers.MarkerStyle`):
            ``"pattern"`` (default; the v0 and v1 ids' images, unchanged) or ``"apriltag"``
            (the v2 ids: AprilTag 36h11 tags, ``scenario.tag_ids()``, that OpenCV decodes).

    Use: ``reset(x, y, yaw, pan, tilt)``, then per control step ``apply(...)``,
    ``step()``, ``state()``; ``render_camera(w, h)`` for the camera image; ``close()``.
    """

    def __init__(self, scenario: "Scenario | str | Mapping", config: WorldConfig | None = None,
                 connection: "str | Connection" = "direct",
                 marker_style: "str | mk.MarkerStyle" = mk.MarkerStyle.PATTERN) -> None:
        self._client: int | None = None
        self.marker_style = mk.MarkerStyle.parse(marker_style)
        self.scenario = load_scenario(scenario)
        self.config = config if config is not None else WorldConfig()
        if not isinstance(self.config, WorldConfig):
            raise ValueError(f"config: expected a WorldConfig or None, got {type(config).__name__}")
        self.connection = Connection.parse(connection)
        urdf = robot_urdf(self.scenario.camera, self.config)   # validates the mount height first
        mode = p.GUI if self.connection is Connection.GUI else p.DIRECT
        self._client = quietly(p.connect, mode)
        if self._client < 0:
            self._client = None
            raise RuntimeError(f"pybullet could not connect ({self.connection.value}); "
                               "only one GUI client may exist per process")
        try:
            self._build(urdf)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ building
    def _build(self, urdf) -> None:
        cid = self._client
        cfg = self.config
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0, 0, -cfg.gravity, physicsClientId=cid)
        # one stepSimulation call per control step, subdivided into the physics steps
        p.setPhysicsEngineParameter(fixedTimeStep=cfg.control_dt, numSubSteps=cfg.substeps,
                                    numSolverIterations=cfg.solver_iterations,
                                    solverResidualThreshold=cfg.solver_residual,
                                    enableConeFriction=int(cfg.cone_friction), physicsClientId=cid)
        if self.connection is Connection.GUI:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=cid)
        self.ground_id = self._build_ground()
        # the URDF's inertials as written (PyBullet's default recomputes the inertia tensors
        # from the collision shapes): fovgym.sim.motion derives its effective mass and yaw
        # inertia from the same numbers (fovgym.sim.robot)
        self.robot_id = p.loadURDF(str(urdf), [0, 0, cfg.wheel_radius], flags=p.URDF_USE_INERTIA_FROM_FILE,
                                   physicsClientId=cid)
        names = {p.getJointInfo(self.robot_id, j, physicsClientId=cid)[1].decode(): j
                 for j in range(p.getNumJoints(self.robot_id, physicsClientId=cid))}
        self._joints = [names[n] for n in JOINTS]           # left, right, pan, tilt
        self._camera_link = self._joints[3]
        self._head_joints = self._joints[2:]                 # pan, tilt
        self._tune_robot()
        # PyBullet reports and resets the base by its centre of mass: keep its offset (base frame)
        com_pos, com_orn = p.getDynamicsInfo(self.robot_id, -1, physicsClientId=cid)[3:5]
        if abs(abs(com_orn[3]) - 1.0) > 1e-9:
            raise RuntimeError("robot URDF: the base inertia must be given in principal axes (no rpy)")
        self._com = tuple(float(c) for c in com_pos)
        tags = self.scenario.tag_ids()
        self.marker_ids = tuple(self._build_marker(m, i, tags[i]) for i, m in enumerate(self.scenario.markers))
        self.obstacle_ids = tuple(self._build_obstacle(o) for o in self.scenario.obstacles)
        self._colliders = frozenset(self.obstacle_ids + self.marker_ids)
        # PyBullet turns a motor's force into the impulse bound force * fixedTimeStep when the
        # motor is set and applies that bound in each of the numSubSteps physics steps: pass
        # force / substeps so that every physics step is bounded by force * physics_dt (with the
        # full force the wheels got substeps times the torque and slipped instead)
        self._forces = [f / cfg.substeps for f in
                        (cfg.wheel_torque, cfg.wheel_torque, cfg.head_torque, cfg.head_torque)]
        self._pan_z = self.scenario.camera.mount_height - cfg.wheel_radius
        self._half_track = cfg.track / 2
        self._tilt_lo, self._tilt_hi = self.scenario.camera.tilt_limits
        self._time = 0.0
        self._state: RobotState | None = None
        x, y, yaw = self.scenario.start
        self.reset(x, y, yaw, yaw, 0.0 if self._tilt_lo <= 0.0 <= self._tilt_hi else self._tilt_lo)

    def _build_ground(self) -> int:
        cid = self._client
        xmin, ymin, xmax, ymax = self.scenario.workspace
        m = GROUND_MARGIN
        bounds = (xmin - m, ymin - m, xmax + m, ymax + m)
        mesh = cached_file("meshes", "floor", "obj", f"floor-mesh v1 bounds={bounds!r} tile=1.0",
                           lambda: mk.obj_bytes(*mk.ground_mesh(bounds)))
        col = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_MESH, fileName=str(mesh), physicsClientId=cid)
        body = p.createMultiBody(0, col, vis, physicsClientId=cid)
        path = cached_file("textures", "floor", "png", "floor-texture v1 px=64 line=2",
                           lambda: mk.png_bytes(mk.grid_texture()))
        tex = p.loadTexture(str(path), physicsClientId=cid)
        p.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=cid)
        p.changeDynamics(body, -1, lateralFriction=1.0, physicsClientId=cid)
        return body

    def _tune_robot(self) -> None:
        cid, rid = self._client, self.robot_id
        p.changeDynamics(rid, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=cid)
        # contactProcessingThreshold=0: a wheel's contact is solved only while it touches. With
        # PyBullet's default (speculative contacts up to 2 cm away) stale points of the rolling
        # sphere took load at 60 Hz, the wheels' traction flickered and the base yawed off the
        # torque-limited response by several mrad per hard command change
        for j in self._joints[:2]:
            p.changeDynamics(rid, j, lateralFriction=1.0, rollingFriction=0.0, spinningFriction=0.0,
                             contactProcessingThreshold=0.0, physicsClientId=cid)
        # the caster is a collision sphere of the base: make it frictionless so it slides
        # like a swivel caster (the chassis box never touches the ground)
        p.changeDynamics(rid, -1, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0,
                         physicsClientId=cid)
        for j in self._joints[2:]:
            p.changeDynamics(rid, j, jointDamping=0.0, physicsClientId=cid)

    def _build_marker(self, marker, index: int, tag_id: int) -> int:
        cid = self._client
        vis_info = mk.marker_visual(marker, pattern_seed=index, style=self.marker_style, tag_id=tag_id)
        half = vis_info.half_side
        mesh = cached_file("meshes", "plate", "obj",
                           f"plate-mesh v1 half={half!r} grid={mk.FACE_GRID} thickness={mk.THICKNESS!r}",
                           lambda: mk.obj_bytes(*mk.plate_mesh(half)))
        vis = p.createVisualShape(p.GEOM_MESH, fileName=str(mesh), physicsClientId=cid)
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half, half, mk.THICKNESS / 2],
                                     collisionFramePosition=[0, 0, -mk.THICKNESS / 2], physicsClientId=cid)
        body = p.createMultiBody(0, col, vis, basePosition=marker.center.tolist(),
                                 baseOrientation=vis_info.orientation, physicsClientId=cid)
        path = cached_file("textures", "marker", "png", vis_info.texture_key(),
                           lambda: mk.png_bytes(vis_info.texture()))
        tex = p.loadTexture(str(path), physicsClientId=cid)
        p.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=cid)
        if len(vis_info.off_plate):
            dot = p.createVisualShape(p.GEOM_SPHERE, radius=mk.DOT_RADIUS * marker.size,
                                      rgbaColor=[c / 255 for c in mk.DOT_RGB] + [1], physicsClientId=cid)
            for point in vis_info.off_plate:
                p.createMultiBody(0, -1, dot, basePosition=point.tolist(), physicsClientId=cid)
        return body

    def _build_obstacle(self, obstacle) -> int:
        cid = self._client
        half = [float(obstacle.size[0]) / 2, float(obstacle.size[1]) / 2, obstacle.height / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.35, 0.45, 0.75, 1],
                                  physicsClientId=cid)
        pos = [float(obstacle.center[0]), float(obstacle.center[1]), obstacle.height / 2]
        orn = p.getQuaternionFromEuler([0, 0, obstacle.yaw], physicsClientId=cid)
        return p.createMultiBody(0, col, vis, basePosition=pos, baseOrientation=orn, physicsClientId=cid)

    # ------------------------------------------------------------------ control loop
    @property
    def camera(self) -> CameraConfig:
        """The scenario's camera (full resolution)."""
        return self.scenario.camera

    @property
    def client(self) -> int | None:
        """The PyBullet client id, None once closed."""
        return self._client

    @property
    def time(self) -> float:
        """Simulated time since the last reset, s."""
        return self._time

    def _cid(self) -> int:
        if self._client is None:
            raise RuntimeError("World is closed; create a new World")
        return self._client

    def reset(self, x: float, y: float, yaw: float, pan: float, tilt: float) -> RobotState:
        """Teleport the robot to rest at (x, y) m with heading ``yaw`` rad, the optical axis at
        world yaw ``pan`` (psi) and elevation ``tilt`` (tau), rad; stops all motors.

        Raises:
            ValueError: for a non-finite value, or ``tilt`` outside ``camera.tilt_limits``.
        """
        cid = self._cid()
        for name, value in (("x", x), ("y", y), ("yaw", yaw), ("pan", pan), ("tilt", tilt)):
            if not math.isfinite(value):
                raise ValueError(f"{name}: expected a finite number, got {value!r}")
        if not self._tilt_lo - 1e-9 <= tilt <= self._tilt_hi + 1e-9:
            raise ValueError(f"tilt: expected a value in camera.tilt_limits "
                             f"[{self._tilt_lo}, {self._tilt_hi}] rad, got {tilt}")
        rid = self.robot_id
        self._forget_contacts()
        orn = p.getQuaternionFromEuler([0.0, 0.0, yaw], physicsClientId=cid)
        cx, cy, cz = self._com
        c, s = math.cos(yaw), math.sin(yaw)
        com = [x + c * cx - s * cy, y + s * cx + c * cy, self.config.wheel_radius + cz]
        p.resetBasePositionAndOrientation(rid, com, orn, physicsClientId=cid)
        p.resetBaseVelocity(rid, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        targets = (0.0, 0.0, wrap_angle(pan - yaw), min(max(tilt, self._tilt_lo), self._tilt_hi))
        for j, q in zip(self._joints, targets):
            p.resetJointState(rid, j, q, 0.0, physicsClientId=cid)
        self._time = 0.0
        self._state = None
        self.apply(0.0, 0.0, 0.0, 0.0)
        return self.state()

    def _forget_contacts(self) -> None:
        """Drop the robot's cached contact manifolds so an episode does not depend on the last one.

        Teleporting the robot keeps Bullet's wheel-ground contact points and their warm-start
        impulses, so the same seed and actions gave trajectories that differed by ~1e-2 after
        some histories (32 of 300 trials). Lifting the robot far above everything and running
        collision detection (no time step) removes them.
        """
        cid = self._cid()
        p.resetBasePositionAndOrientation(self.robot_id, [0.0, 0.0, 1.0e3], [0.0, 0.0, 0.0, 1.0],
                                          physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)

    def apply(self, v: float, omega: float, pan_rate: float = 0.0, tilt_rate: float = 0.0) -> None:
        """Command the motors until the next :meth:`apply`.

        Args:
            v: forward speed of the base, m/s, clipped to +-``max_linear_speed``.
            omega: yaw rate of the base, rad/s (positive = left), clipped to +-``max_yaw_rate``.
            pan_rate: pan joint speed relative to the base, rad/s, clipped to +-``max_pan_rate``
                (the world pan rate is ``omega + pan_rate``).
            tilt_rate: tilt joint speed, rad/s, clipped to +-``max_tilt_rate`` and so that
                one control step does not pass ``camera.tilt_limits``.

        The wheels get velocity motors from differential-drive inverse kinematics; the
        physics moves the base (no teleporting).
        """
        cid = self._cid()
        cfg = self.config
        if not (math.isfinite(v) and math.isfinite(omega) and math.isfinite(pan_rate)
                and math.isfinite(tilt_rate)):
            raise ValueError(f"apply: expected finite v, omega, pan_rate, tilt_rate, got "
                             f"{(v, omega, pan_rate, tilt_rate)!r}")
        v = min(max(v, -cfg.max_linear_speed), cfg.max_linear_speed)
        omega = min(max(omega, -cfg.max_yaw_rate), cfg.max_yaw_rate)
        pan_rate = min(max(pan_rate, -cfg.max_pan_rate), cfg.max_pan_rate)
        tilt = self.state().tilt_joint
        dt = cfg.control_dt
        lo = max(-cfg.max_tilt_rate, (self._tilt_lo - tilt) / dt)
        hi = min(cfg.max_tilt_rate, (self._tilt_hi - tilt) / dt)
        tilt_rate = min(max(tilt_rate, min(lo, 0.0)), max(hi, 0.0))
        r = cfg.wheel_radius
        turn = omega * self._half_track
        p.setJointMotorControlArray(self.robot_id, self._joints, p.VELOCITY_CONTROL,
                                    targetVelocities=[(v - turn) / r, (v + turn) / r, pan_rate, tilt_rate],
                                    forces=self._forces, physicsClientId=cid)

    def step(self) -> None:
        """Advance one control step: ``physics_hz / control_hz`` physics steps (1/control_hz s)."""
        p.stepSimulation(physicsClientId=self._cid())
        self._time += self.config.control_dt
        self._state = None

    def state(self) -> RobotState:
        """The current :class:`RobotState` (cached until the next step or reset)."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    def _read_state(self) -> RobotState:
        cid, rid = self._cid(), self.robot_id
        pos, (qx, qy, qz, qw) = p.getBasePositionAndOrientation(rid, physicsClientId=cid)
        lin, ang = p.getBaseVelocity(rid, physicsClientId=cid)
        pan_js, tilt_js = p.getJointStates(rid, self._head_joints, physicsClientId=cid)
        q_pan, q_tilt = pan_js[0], tilt_js[0]
        # base rotation matrix columns: heading (x), left (y), up (z)
        hx, hy, hz = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qw * qz), 2 * (qx * qz - qw * qy)
        lx, ly, lz = 2 * (qx * qy - qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qw * qx)
        ux, uy, uz = 2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)
        # camera axes in the base frame: right = Rz(q_pan) (0, -1, 0) (independent of the
        # tilt, so psi stays defined when looking straight up or down), forward = Rz Ry(-tilt) x
        cp, sp, ct = math.cos(q_pan), math.sin(q_pan), math.cos(q_tilt)
        right_x = hx * sp - lx * cp
        right_y = hy * sp - ly * cp
        fwd_z = hz * ct * cp + lz * ct * sp + uz * math.sin(q_tilt)
        # base origin = centre of mass - R d, d = centre-of-mass offset in the base frame
        dx, dy, dz = self._com
        rx, ry, rz = hx * dx + lx * dy + ux * dz, hy * dx + ly * dy + uy * dz, hz * dx + lz * dy + uz * dz
        ox, oy, oz = pos[0] - rx, pos[1] - ry, pos[2] - rz
        # velocity of the base origin: v_com - omega x (R d)
        ax, ay, az = ang
        vx = lin[0] - (ay * rz - az * ry)
        vy = lin[1] - (az * rx - ax * rz)
        vz = lin[2] - (ax * ry - ay * rx)
        h = self._pan_z
        centre = np.array((ox + h * ux, oy + h * uy, oz + h * uz))
        return RobotState(
            x=ox, y=oy, yaw=math.atan2(hy, hx),
            v=vx * hx + vy * hy + vz * hz, omega=ax * ux + ay * uy + az * uz,
            pan=math.atan2(right_x, -right_y), tilt=math.asin(max(-1.0, min(1.0, fwd_z))),
            pan_joint=q_pan, tilt_joint=q_tilt, centre=centre, time=self._time)

    def in_collision(self) -> bool:
        """True if the robot touches an obstacle box or a marker (after the last physics step)."""
        for c in p.getContactPoints(bodyA=self.robot_id, physicsClientId=self._cid()):
            if c[2] in self._colliders and c[8] <= 1e-3:
                return True
        return False

    # ------------------------------------------------------------------ camera
    def render_camera(self, width: int = 256, height: int | None = None) -> np.ndarray:
        """The camera image, (height, width, 3) uint8, from the camera link's actual pose.

        Uses the pinhole intrinsics of ``scenario.camera`` scaled to (width, height) px
        (see :meth:`camera_at`); ``height=None`` keeps the camera's aspect ratio. Row 0 is
        the top of the image, column 0 its left edge. Rendered with ER_TINY_RENDERER.
        """
        rgba, _ = self._camera_image(width, height, segmentation=False)
        return np.ascontiguousarray(rgba[:, :, :3], dtype=np.uint8)

    def segmentation(self, width: int = 256, height: int | None = None) -> np.ndarray:
        """(height, width) int: the PyBullet body id seen at each pixel of the camera image
        of :meth:`render_camera` (-1 where no body is seen; ``marker_ids``, ``obstacle_ids``)."""
        _, seg = self._camera_image(width, height, segmentation=True)
        return seg

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The pose :meth:`render_camera` renders from: the optical centre (3,), world m, and
        the (3, 3) rotation whose rows are the camera axes X right, Y down, Z forward in the
        world frame (the camera frame of :mod:`fovgym.geometry.camera` and of OpenCV), read from
        the camera link. A camera-frame point is ``rotation @ (world_point - centre)``."""
        position, rot = self._camera_link_pose()
        m = np.asarray(rot, dtype=np.float64).reshape(3, 3)        # columns: forward, left, up
        return np.asarray(position, dtype=np.float64), np.stack([-m[:, 1], -m[:, 2], m[:, 0]])

    def _camera_link_pose(self) -> tuple[tuple, tuple]:
        cid = self._cid()
        link = p.getLinkState(self.robot_id, self._camera_link, computeForwardKinematics=True,
                              physicsClientId=cid)
        return link[4], p.getMatrixFromQuaternion(link[5], physicsClientId=cid)

    def _camera_image(self, width: int, height: int | None, segmentation: bool) -> tuple[np.ndarray, np.ndarray | None]:
        cid = self._cid()
        cam = camera_at_resolution(self.scenario.camera, width, height)
        position, rot = self._camera_link_pose()
        _, _, rgba, _, seg = p.getCameraImage(
            cam.width, cam.height, viewMatrix=view_matrix(position, rot), projectionMatrix=projection_matrix(cam),
            renderer=p.ER_TINY_RENDERER, flags=0 if segmentation else p.ER_NO_SEGMENTATION_MASK, shadow=0,
            lightDirection=[0.4, -0.3, 1.0], lightAmbientCoeff=0.6, lightDiffuseCoeff=0.4,
            lightSpecularCoeff=0.0, physicsClientId=cid)
        rgba = np.reshape(rgba, (cam.height, cam.width, 4))
        return rgba, (np.reshape(np.asarray(seg, dtype=np.int64), (cam.height, cam.width)) if segmentation else None)

    def first_hits(self, targets: np.ndarray, beyond: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
        """PyBullet ray tests from the optical centre towards world points ``targets`` (N, 3).

        Each ray runs ``beyond`` m past its target. Returns, per ray, the body id of the
        first thing it hits that is not the robot itself (-1 for none) and the distance of
        that hit from the optical centre, m (inf for none). The robot's own links are
        skipped (the camera sits on top of them): a ray that hits one is continued from past
        the hit (at least 5 mm further: a ray starting inside the camera's own box may report
        a hit at its start)."""
        cid = self._cid()
        targets = np.asarray(targets, dtype=np.float64).reshape(-1, 3)
        start = np.array(self.state().centre, dtype=np.float64)
        direction = targets - start
        length = np.linalg.norm(direction, axis=1)
        unit = direction / np.maximum(length, 1e-12)[:, None]
        end = start + unit * (length + beyond)[:, None]
        body = np.full(len(targets), -1, dtype=np.int64)
        dist = np.full(len(targets), np.inf)
        offset = np.zeros(len(targets))
        todo = np.arange(len(targets))
        for _ in range(64):                                  # robot links met along one ray
            if not len(todo):
                break
            froms = start + unit[todo] * offset[todo, None]
            hits = []
            for lo in range(0, len(todo), p.MAX_RAY_INTERSECTION_BATCH_SIZE):
                hits += p.rayTestBatch(froms[lo:lo + p.MAX_RAY_INTERSECTION_BATCH_SIZE].tolist(),
                                       end[todo[lo:lo + p.MAX_RAY_INTERSECTION_BATCH_SIZE]].tolist(),
                                       physicsClientId=cid)
            again = []
            for k, hit in zip(todo, hits):
                if hit[0] == self.robot_id:
                    offset[k] = max(offset[k] + 0.005, float(np.dot(np.asarray(hit[3]) - start, unit[k])) + 1e-4)
                    again.append(k)
                elif hit[0] >= 0:
                    body[k], dist[k] = hit[0], float(np.linalg.norm(np.asarray(hit[3]) - start))
            todo = np.array(again, dtype=np.intp)
        return body, dist

    def scan(self, origin: tuple[float, float], directions: np.ndarray, height: float,
             max_range: float) -> np.ndarray:
        """(B,) distances, m, along horizontal rays from (x, y, ``height``) in the world
        directions (B, 2) (unit) to the first box or marker plate, ``max_range`` where none is
        nearer (one ``rayTestBatch``). The rays test static bodies only (Bullet's static
        collision filter group: the boxes, the plates and the floor), so the robot's own
        links, which the rays start inside, are never hit; the floor is not met by a ray
        above it."""
        cid = self._cid()
        dirs = np.asarray(directions, dtype=np.float64).reshape(-1, 2)
        start = np.array([origin[0], origin[1], height], dtype=np.float64)
        ends = np.column_stack([start[0] + dirs[:, 0] * max_range, start[1] + dirs[:, 1] * max_range,
                                np.full(len(dirs), height)])
        hits = p.rayTestBatch([start.tolist()] * len(dirs), ends.tolist(), collisionFilterMask=STATIC_FILTER,
                              physicsClientId=cid)
        return np.array([h[2] * max_range if h[0] >= 0 else max_range for h in hits], dtype=np.float64)

    def camera_at(self, width: int, height: int | None = None) -> CameraConfig:
        """The camera model of a :meth:`render_camera` image of that size (for ``fovgym.geometry.camera.project``)."""
        return camera_at_resolution(self.scenario.camera, width, height)

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Disconnect the PyBullet client; safe to call more than once."""
        cid, self._client = self._client, None
        if cid is not None:
            try:
                quietly(p.disconnect, physicsClientId=cid)
            except Exception:   # already gone (e.g. the GUI window was closed)
                pass

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass




MAX_CLIENTS = 1024
"""Upper bound of PyBullet client ids (pybullet's own limit per process)."""


def connected_clients() -> int:
    """Number of PyBullet clients connected in this process (a leak check for long runs)."""
    return sum(p.getConnectionInfo(physicsClientId=i)["isConnected"] for i in range(MAX_CLIENTS))
