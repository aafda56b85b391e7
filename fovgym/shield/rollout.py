"""Batched rollouts of the robot, its tracker head and the camera's view in the motion model
(pure numpy; no PyBullet, no per-step geometry).

A rollout starts from K robot states, applies one action, then ``backup_steps`` steps of the
*backup*: base commands (0, 0) (brake to a stop) while the best-view tracker drives the head
within its joint speed limits. Every step reproduces the native batched env's step
(:class:`fovgym.envs.vector.FovNavVectorEnv`): :func:`fovgym.sim.motion.step_base`, the tracker
aimed at the best view from the step's end pose (the layout's best-view field) with the
base's turn cancelled, :func:`fovgym.sim.motion.step_head`, then the view measured as the env
measures it (every point projected, detectable under the camera model), the robot's
footprint is tested against the layout's obstacles as the env tests it
(:func:`fovgym.envs.contact.touching`, every obstacle grown by ``clearance``) and its
position against the workspace (shrunk by ``clearance``). Frames and units: world, m, rad,
s; margins in px (the paper's distances to the image edges).

Per row the rollout returns the smallest margin over its steps (``-inf`` on a step where
some point is undetectable, or undetectable from a position ``position_margin`` m off the
predicted one, or where the robot touches a grown obstacle or leaves the shrunk workspace:
both end the episode, and a collision pushes the robot off any prediction) and whether it
*settles*: at its last step the base is at rest and the
head reached the tracker's target without hitting a speed limit. A settled end state is a
fixed point of the backup (at rest the target does not move, so the head stays on it), so a
rollout that settles with margin >= m keeps margin >= m for ever under the backup.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.envs.contact import RobotFootprint, touching
from fovgym.geometry.camera import margins, project
from fovgym.sim.motion import MotionConfig, step_base, step_head

if TYPE_CHECKING:
    from fovgym.envs.layout_bank import LayoutBank

REST_SPEED = 1e-6
"""``|v|`` m/s and ``|omega|`` rad/s below this count as at rest."""
SETTLE_ANGLE = 1e-6
"""rad: the head is on the target when the last step's unclipped rate reached it within this."""
_OFFSET_DIRECTIONS = 8


@dataclass
class RobotStates:
    """K robots: base (x, y m; yaw rad; v m/s; omega rad/s), head joints (pan joint rad,
    unwrapped: world pan = yaw + pan_joint; tilt rad) and the layout slot of each, (K,) arrays."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    pan_joint: np.ndarray
    tilt: np.ndarray
    slot: np.ndarray

    def take(self, rows: np.ndarray) -> "RobotStates":
        """The states of ``rows`` (fresh arrays)."""
        return RobotStates(*(np.asarray(a)[rows] for a in (self.x, self.y, self.yaw, self.v, self.omega,
                                                            self.pan_joint, self.tilt, self.slot)))


@dataclass(frozen=True)
class ViewModel:
    """What a rollout needs besides the states: the motion model, the camera (apertures,
    image size, tilt limits), the per-layout tables (best-view field, feature points,
    detectability, obstacle rectangles; a :class:`fovgym.envs.layout_bank.LayoutBank`),
    whether the camera model applies (v1), the position margin of the detectability test,
    m, the angle margin of the image test, rad, the robot's footprint, the workspace (x min,
    y min, x max, y max), m, and the clearance, m: how far every obstacle is grown and the
    workspace shrunk."""

    motion: MotionConfig
    camera: object
    bank: "LayoutBank"
    camera_model: bool
    position_margin: float
    angle_margin: float
    robot: RobotFootprint
    workspace: tuple[float, float, float, float]
    clearance: float

    @property
    def threshold_px(self) -> float:
        """Smallest view margin a safe plan keeps on every step, px (:func:`margin_px`)."""
        return margin_px(self.camera, self.angle_margin)

    def offsets(self) -> np.ndarray:
        """(D, 2) ground offsets, m, at which detectability is also checked (none at 0 m)."""
        if self.position_margin <= 0 or not self.camera_model:
            return np.zeros((0, 2))
        a = np.linspace(0.0, 2 * np.pi, _OFFSET_DIRECTIONS, endpoint=False)
        return self.position_margin * np.stack([np.cos(a), np.sin(a)], axis=1)

    def obstacles(self, slot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The obstacles of the layouts ``slot`` (K,) as :func:`fovgym.envs.contact.touching`
        takes them, every rectangle grown by ``clearance`` on each side (fresh arrays)."""
        bank = self.bank
        rects = bank.rects[slot]
        rects[..., 2:4] += self.clearance
        return rects, bank.rect_parts[slot], bank.rect_valid[slot]

    def outside(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(K,) bool: positions (m) outside the workspace shrunk by ``clearance``."""
        xmin, ymin, xmax, ymax = self.workspace
        c = self.clearance
        return (x < xmin + c) | (x > xmax - c) | (y < ymin + c) | (y > ymax - c)


def margin_px(camera: object, angle: float) -> float:
    """The pixel margin that an angle margin (rad) of the view direction needs anywhere in
    the image: a turn by ``angle`` moves a point at the image edge by about
    ``f (1 + tan^2(half aperture)) angle`` px; the larger of the horizontal and vertical."""
    horizontal = camera.fx * (1.0 + (camera.width / (2.0 * camera.fx)) ** 2)
    vertical = camera.fy * (1.0 + (camera.height / (2.0 * camera.fy)) ** 2)
    return float(angle * max(horizontal, vertical))


def tracker_rates(model: ViewModel, states: RobotStates, yaw0: np.ndarray, pan0: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tracker's (pan joint rate, tilt rate), rad/s, clipped to the speed limits, for the
    step whose base has just moved from heading ``yaw0`` (world pan ``pan0``) to ``states``;
    and (K,) bool: the unclipped rates already reach the target (as the batched env)."""
    m, dt = model.motion, model.motion.control_dt
    target_pan, target_tilt = model.bank.best_view(states.slot, states.x, states.y)
    turn = wrap_angle(states.yaw - yaw0)
    lo, hi = model.camera.tilt_limits
    pan_rate = (wrap_angle(wrap_angle(target_pan) - pan0) - turn) / dt
    tilt_rate = (np.clip(target_tilt, lo, hi) - states.tilt) / dt
    reached = (np.abs(pan_rate) <= m.max_pan_rate + SETTLE_ANGLE / dt) & \
              (np.abs(tilt_rate) <= m.max_tilt_rate + SETTLE_ANGLE / dt)
    return (np.clip(pan_rate, -m.max_pan_rate, m.max_pan_rate),
            np.clip(tilt_rate, -m.max_tilt_rate, m.max_tilt_rate), reached)


def view_margin(model: ViewModel, states: RobotStates) -> np.ndarray:
    """(K,) smallest pixel margin of the layout's feature points seen from each state's
    optical centre and head pose; ``-inf`` where some point is undetectable (camera model),
    also from any of the position-margin offsets."""
    bank, cam = model.bank, model.camera
    k = states.x.shape[0]
    pan = wrap_angle(states.yaw + states.pan_joint)
    centre = np.stack([states.x, states.y, np.full(k, cam.mount_height)], axis=1)
    uv = project(cam, bank.points[states.slot], centre, pan, states.tilt)          # (K, P, 2)
    valid = bank.point_valid[states.slot]
    smallest = margins(cam, uv, over=valid).smallest()
    if model.camera_model:
        off = model.offsets()                       # one look-up for the position and its offsets
        xs = (states.x[None, :] + np.concatenate([[0.0], off[:, 0]])[:, None]).reshape(-1)
        ys = (states.y[None, :] + np.concatenate([[0.0], off[:, 1]])[:, None]).reshape(-1)
        seen = bank.detectable(np.tile(states.slot, len(off) + 1), xs, ys).reshape(len(off) + 1, k, -1).all(axis=0)
        smallest = np.where(np.all(seen | ~valid, axis=1), smallest, -np.inf)
    return smallest


def rollout(model: ViewModel, start: RobotStates, actions: np.ndarray, backup_steps: int,
            head_rates: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Roll K robots out: ``actions`` (K, 2) normalised (v, omega) for one step, then
    ``backup_steps`` steps of the backup (see the module doc).

    Args:
        model: the motion model, camera and layout tables.
        start: the K states (not changed).
        actions: (K, 2) in [-1, 1], scaled by the speed limits.
        backup_steps: steps of braking with the tracker head after the action.
        head_rates: optional (K, 2) (pan joint, tilt) rates, rad/s, of the first step (an
            agent driving the head); None: the tracker drives it on the first step too.

    Returns:
        (worst, settled): (K,) the smallest view margin over the 1 + backup_steps steps, px
        (``-inf``: a point undetectable, a contact or outside the workspace), and (K,)
        bool, the last step ended settled.
    """
    m = model.motion
    st = RobotStates(*(np.array(a, dtype=np.float64) for a in (start.x, start.y, start.yaw, start.v,
                                                                 start.omega, start.pan_joint, start.tilt)),
                     slot=np.asarray(start.slot))
    base = (st.x, st.y, st.yaw, st.v, st.omega)
    k = st.x.shape[0]
    zero = np.zeros(k)
    worst = np.full(k, np.inf)
    reached = np.ones(k, dtype=bool)
    obstacles = model.obstacles(st.slot)
    for step in range(1 + backup_steps):
        yaw0 = st.yaw.copy()
        pan0 = wrap_angle(yaw0 + st.pan_joint)
        if step == 0:
            step_base(m, *base, actions[:, 0] * m.max_linear_speed, actions[:, 1] * m.max_yaw_rate, out=base)
        else:
            step_base(m, *base, zero, zero, out=base)
        pan_rate, tilt_rate, reached = tracker_rates(model, st, yaw0, pan0)
        if step == 0 and head_rates is not None:
            pan_rate, tilt_rate = head_rates[:, 0], head_rates[:, 1]
        st.pan_joint, st.tilt, _, _ = step_head(m, st.pan_joint, st.tilt, pan_rate, tilt_rate,
                                                model.camera.tilt_limits)
        np.minimum(worst, view_margin(model, st), out=worst)
        worst[touching(st.x, st.y, st.yaw, model.robot, *obstacles) | model.outside(st.x, st.y)] = -np.inf
    settled = reached & (np.abs(st.v) < REST_SPEED) & (np.abs(st.omega) < REST_SPEED)
    return worst, settled


def steps_to_stop(motion: MotionConfig) -> int:
    """Control steps braking (commands 0, 0) takes to bring the base to rest (``|v|``, ``|omega|``
    below ``REST_SPEED``) from the worst corner of the speed box."""
    vs = np.array([1.0, 1.0, 1.0, -1.0, -1.0, -1.0, 0.0, 0.0]) * motion.max_linear_speed
    ws = np.array([1.0, 0.0, -1.0, 1.0, 0.0, -1.0, 1.0, -1.0]) * motion.max_yaw_rate
    n = len(vs)
    st = (np.zeros(n), np.zeros(n), np.zeros(n), vs.copy(), ws.copy())
    for k in range(1, 100):
        st = step_base(motion, *st, 0.0, 0.0, out=st)
        if np.all(np.abs(st[3]) < REST_SPEED) and np.all(np.abs(st[4]) < REST_SPEED):
            return k
    raise ValueError("motion: braking does not bring the robot to rest within 100 control steps")
