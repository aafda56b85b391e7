"""Batched motion model of the PyBullet robot (pure numpy: no pybullet, no gymnasium).

One call advances N robots at once; every state quantity is an array of shape (N,).
Frames and units as in :mod:`fovgym.sim.world`: world z up, yaw from +x towards +y,
metres, radians, seconds. The base reference point (x, y) is the midpoint of the driven
axle projected on the ground; v is the forward speed of that point, omega the yaw rate.

Model (identified against :class:`fovgym.sim.World`, see docs/motion_model.md):

* Commands are clipped to +-max_linear_speed and +-max_yaw_rate and turned into wheel
  rim-speed targets ``v -+ omega * track / 2`` (:meth:`fovgym.sim.World.apply`).
* In every physics step each wheel motor applies the impulse that reaches its target,
  limited to ``wheel_torque * physics_dt``; the two wheels couple through the base, whose
  wheel-space mass matrix is diagonal in (v, omega) with the effective mass and yaw
  inertia of :class:`MotionConfig`. The bounded impulses are the exact solution of that
  2-variable box problem (what PyBullet's solver converges to).
* Before the motors act, the base's centre of mass behind the axle adds the
  velocity-product terms of the wheels' lateral constraint (see :class:`MotionConfig`).
* Within a physics step (v, omega) is constant. As in PyBullet, the base's centre of mass
  moves along a straight chord and the heading turns by omega * dt (default); or the
  reference point follows the exact arc of curvature omega / v (``integration="arc"``).
* The head joints move at the commanded rates, clipped to the joint speed limits and so
  that one control step does not pass the tilt limits; the optical centre sits
  ``mount_height`` above the reference point (the base does not pitch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.core.deprecation import renamed

if TYPE_CHECKING:
    from fovgym.sim.config import WorldConfig

Array = np.ndarray
_INTEGRATIONS = ("pybullet", "arc")
_SMALL_TURN = 1e-6   # rad, below |omega * dt| the arc uses its Taylor series


@dataclass(frozen=True)
class MotionConfig:
    """Parameters of the batched motion model.

    Attributes:
        physics_dt: physics step, s.
        control_dt: control step, s (a whole number of physics steps).
        max_linear_speed: ``|v|`` command limit, m/s.
        max_yaw_rate: ``|omega|`` command limit, rad/s.
        max_pan_rate: ``|pan joint rate|`` limit, rad/s.
        max_tilt_rate: ``|tilt joint rate|`` limit, rad/s.
        track: distance between the driven wheels' contact points, m.
        wheel_radius: m.
        wheel_force: largest ground force of one wheel, wheel_torque / wheel_radius, N.
        mass: effective mass of the base for forward motion, kg (all links plus the
            wheels' spin inertia / radius^2 per wheel).
        yaw_inertia: effective yaw inertia about the reference point, kg m^2 (the wheels'
            spin inertia included as above).
        base_mass: mass of the base link alone, kg.
        com_offset: the base link's centre of mass ahead of the reference point along the
            heading, m (negative: behind the axle; 0 allowed). While turning, the wheels'
            lateral constraint adds ``base_mass * com_offset * omega^2 / mass`` to dv/dt and
            ``-base_mass * com_offset * v * omega / yaw_inertia`` to domega/dt; and PyBullet
            moves this point, not the reference point, in a straight line per physics step.
        integration: ``"pybullet"`` (default): per physics step the base's centre of mass
            moves along a straight chord and the heading turns by omega * dt, as PyBullet
            integrates it; ``"arc"``: the reference point follows the exact arc of constant
            (v, omega). The two differ by ~2 mm per metre driven on tight turns.
    """

    physics_dt: float
    control_dt: float
    max_linear_speed: float
    max_yaw_rate: float
    max_pan_rate: float
    max_tilt_rate: float
    track: float
    wheel_radius: float
    wheel_force: float
    mass: float
    yaw_inertia: float
    base_mass: float
    com_offset: float = 0.0
    integration: str = "pybullet"

    def __post_init__(self) -> None:
        if self.integration not in _INTEGRATIONS:
            raise ValueError(f"MotionConfig.integration: expected one of {_INTEGRATIONS}, got {self.integration!r}")
        for f in fields(self):
            if f.name == "integration":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or (value <= 0 and f.name != "com_offset"):
                raise ValueError(f"MotionConfig.{f.name}: expected a finite number > 0, got {value!r}")
        if self.base_mass > self.mass:
            raise ValueError(f"MotionConfig.base_mass: expected <= mass={self.mass}, got {self.base_mass}")
        n = self.control_dt / self.physics_dt
        if abs(n - round(n)) > 1e-9 * n:
            raise ValueError(f"MotionConfig.control_dt: expected a whole multiple of physics_dt="
                             f"{self.physics_dt}, got {self.control_dt}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.physics_dt))

    @classmethod
    def from_world_config(cls, config: "WorldConfig", integration: str = "pybullet") -> "MotionConfig":
        """The model of the robot that :class:`fovgym.sim.World` builds with ``config``.

        The masses and inertias are those of the URDF (``fovgym.sim.robot`` constants),
        lumped into the base's effective mass and yaw inertia about the axle midpoint.
        ``integration``: ``"pybullet"`` or ``"arc"`` (see the class docstring).

        Raises:
            ValueError: if ``config`` is not a WorldConfig or ``integration`` is unknown.
        """
        from fovgym.sim import robot as rb  # constants only: loads no pybullet (fovgym.sim is lazy)
        from fovgym.sim.config import WorldConfig
        if not isinstance(config, WorldConfig):
            raise ValueError(f"config: expected a WorldConfig, got {type(config).__name__}")
        r, half = config.wheel_radius, config.track / 2
        spin = rb.WHEEL_INERTIA[1] / r ** 2          # kg, one wheel's spin inertia as a mass at the rim
        mass = rb.BASE_MASS + 2 * rb.WHEEL_MASS + 2 * rb.HEAD_MASS + 2 * spin
        yaw_inertia = (rb.BASE_INERTIA[2] + rb.BASE_MASS * rb.COM_X ** 2            # base, about the axle
                       + 2 * (rb.WHEEL_INERTIA[0] + rb.WHEEL_MASS * half ** 2)     # wheels, rigid with it
                       + 2 * rb.HEAD_INERTIA                                       # head, on the z axis
                       + 2 * spin * half ** 2)
        return cls(physics_dt=1.0 / config.physics_hz, control_dt=config.control_dt,
                   max_linear_speed=config.max_linear_speed, max_yaw_rate=config.max_yaw_rate,
                   max_pan_rate=config.max_pan_rate, max_tilt_rate=config.max_tilt_rate,
                   track=config.track, wheel_radius=r, wheel_force=config.wheel_torque / r,
                   mass=mass, yaw_inertia=yaw_inertia, base_mass=rb.BASE_MASS, com_offset=rb.COM_X,
                   integration=integration)

    @property
    def max_acceleration(self) -> float:
        """Largest forward acceleration (both wheels at full force), m/s^2."""
        return 2 * self.wheel_force / self.mass

    @property
    def max_yaw_acceleration(self) -> float:
        """Largest yaw acceleration (wheels at full opposite force), rad/s^2."""
        return self.wheel_force * self.track / self.yaw_inertia


# ---------------------------------------------------------------------------------- helpers
def _as_batch(name: str, value, n: int | None = None) -> Array:
    """``value`` as a float64 (N,) array (scalars broadcast to N); clear errors."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0 and n is not None:
        a = np.full(n, float(a))
    if a.ndim != 1:
        raise ValueError(f"{name}: expected an array of shape (N,), got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name}: expected shape ({n},) like the other state arrays, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected finite values, got {a[~np.isfinite(a)][:3].tolist()} among them")
    return a


def _check_dt(params: MotionConfig, dt: float | None) -> int:
    """Number of physics steps in ``dt`` (default one control step)."""
    if dt is None:
        return params.substeps
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt: expected a finite number of seconds > 0, got {dt!r}")
    n = dt / params.physics_dt
    if abs(n - round(n)) > 1e-9 * max(n, 1.0) or round(n) < 1:
        raise ValueError(f"dt: expected a whole multiple of physics_dt={params.physics_dt} s, got {dt}")
    return int(round(n))


def clip_commands(params: MotionConfig, v_cmd, omega_cmd) -> tuple[Array, Array]:
    """Base commands clipped to the limits as :meth:`World.apply` does: v m/s, omega rad/s."""
    v = _as_batch("v_cmd", v_cmd)
    omega = _as_batch("omega_cmd", omega_cmd, v.shape[0])
    return (np.clip(v, -params.max_linear_speed, params.max_linear_speed),
            np.clip(omega, -params.max_yaw_rate, params.max_yaw_rate))


def wheel_targets(params: MotionConfig, v, omega) -> tuple[Array, Array]:
    """Rim-speed targets (left, right), m/s, of base speed v m/s and yaw rate omega rad/s."""
    turn = np.multiply(omega, params.track / 2)
    return np.subtract(v, turn), np.add(v, turn)


# ---------------------------------------------------------------------------------- base
def _wheel_impulses(params: MotionConfig, du_l: Array, du_r: Array) -> tuple[Array, Array]:
    """Per-wheel ground impulses, N s, that change the rim speeds by (du_l, du_r) m/s as far
    as the bound ``|impulse| <= wheel_force * physics_dt`` allows.

    Rim speeds respond to impulses as du = A lam with A = [[a + c, a - c], [a - c, a + c]],
    a = 1/mass, c = (track/2)^2 / yaw_inertia. The bounded solution (each wheel either at its
    target or at its bound, pushing towards it) minimises (lam - lam0)^T A (lam - lam0)
    over the box, lam0 = A^-1 du: the unconstrained point if inside, else the best of the
    four edges' minimisers.
    """
    a = 1.0 / params.mass
    c = (params.track / 2) ** 2 / params.yaw_inertia
    d, o = a + c, a - c                       # A's diagonal and off-diagonal
    det = d * d - o * o
    lam0_l = (d * du_l - o * du_r) / det
    lam0_r = (d * du_r - o * du_l) / det
    bound = params.wheel_force * params.physics_dt
    inside = (np.abs(lam0_l) <= bound) & (np.abs(lam0_r) <= bound)
    if inside.all():
        return lam0_l, lam0_r
    # the four edges at once, rows: left at -bound, left at +bound, right at -bound, right at +bound
    f0 = np.array((lam0_l, lam0_l, lam0_r, lam0_r))
    g0 = np.array((lam0_r, lam0_r, lam0_l, lam0_l))
    sides = _EDGE_SIDES * bound                # (4, 1)
    df = sides - f0                           # the fixed wheel sits on its bound
    g = _clip(g0 - (o / d) * df, -bound, bound)
    dg = g - g0
    cost = d * df * df + 2 * o * df * dg + d * dg * dg
    # the first of (inside: -1, the four edges) with the least cost, as a sequential strict "<" picks
    pick = np.concatenate((np.where(inside, -1.0, np.inf)[None], cost)).argmin(axis=0)
    n = pick.shape[0]
    cols = np.arange(n)
    left = np.concatenate((lam0_l[None], np.broadcast_to(sides[:2], (2, n)), g[2:]))
    right = np.concatenate((lam0_r[None], g[:2], np.broadcast_to(sides[2:], (2, n))))
    return left[pick, cols], right[pick, cols]


_EDGE_SIDES = np.array([-1.0, 1.0, -1.0, 1.0])[:, None]
"""Signs of the bound each edge row of :func:`_wheel_impulses` fixes its wheel at."""


def _clip(a: Array, lo, hi) -> Array:
    """``np.clip`` (the same values) without its Python wrapper: max then min."""
    return np.minimum(np.maximum(a, lo), hi)


def _advance_arc(x: Array, y: Array, yaw: Array, v: Array, omega: Array, dt: float) -> None:
    """Move (x, y, yaw) in place along the arc of constant (v, omega) for dt s."""
    dtheta = omega * dt
    small = np.abs(dtheta) < _SMALL_TURN
    # chord length / dt: v * sin(dth/2) / (dth/2), evaluated safely for small turns
    half = 0.5 * dtheta
    safe = np.where(small, 1.0, half)
    chord = np.where(small, 1.0 - half * half / 6.0, np.sin(safe) / safe) * v * dt
    heading = yaw + half
    x += chord * np.cos(heading)
    y += chord * np.sin(heading)
    yaw += dtheta


def _advance_chord(x: Array, y: Array, yaw: Array, v: Array, omega: Array, dt: float, offset: float) -> None:
    """Move (x, y, yaw) in place as PyBullet does for dt s: the point ``offset`` m ahead of the
    reference point along the heading moves in a straight line at its velocity (v along the
    old heading plus omega x offset) and the heading turns by omega * dt."""
    c0, s0 = np.cos(yaw), np.sin(yaw)
    yaw += omega * dt
    c1, s1 = np.cos(yaw), np.sin(yaw)
    turn = omega * dt
    x += v * dt * c0 + offset * (c0 - c1 - turn * s0)
    y += v * dt * s0 + offset * (s0 - s1 + turn * c0)


def step_base(params: MotionConfig, x, y, yaw, v, omega, v_cmd, omega_cmd, dt: float | None = None,
              out: tuple[Array, Array, Array, Array, Array] | None = None
              ) -> tuple[Array, Array, Array, Array, Array]:
    """Advance N bases by ``dt`` s (default one control step) under constant commands.

    Args:
        params: the model.
        x, y: reference points, world, m; yaw: headings, rad; v: forward speeds, m/s;
            omega: yaw rates, rad/s. Arrays of shape (N,).
        v_cmd, omega_cmd: commands (m/s, rad/s), shape (N,) or scalars; clipped to the
            limits like :meth:`fovgym.sim.World.apply`.
        dt: a whole multiple of ``params.physics_dt``, s.
        out: optional five (N,) float64 arrays for (x, y, yaw, v, omega); may be the inputs.

    Returns:
        (x, y, yaw, v, omega) after dt; yaw wrapped to (-pi, pi].

    Raises:
        ValueError: naming the argument, for mismatched shapes, non-finite values or a bad dt.
    """
    steps = _check_dt(params, dt)
    x_in = _as_batch("x", x)
    n = x_in.shape[0]
    y_in, yaw_in = _as_batch("y", y, n), _as_batch("yaw", yaw, n)
    v_in, om_in = _as_batch("v", v, n), _as_batch("omega", omega, n)
    vc = np.clip(_as_batch("v_cmd", v_cmd, n), -params.max_linear_speed, params.max_linear_speed)
    oc = np.clip(_as_batch("omega_cmd", omega_cmd, n), -params.max_yaw_rate, params.max_yaw_rate)
    if out is None:
        out = tuple(np.empty(n) for _ in range(5))
    else:
        if len(out) != 5 or any(not isinstance(o, np.ndarray) or o.shape != (n,) or o.dtype != np.float64
                                for o in out):
            raise ValueError(f"out: expected five float64 arrays of shape ({n},)")
    ox, oy, oyaw, ov, oom = out
    ox[...] = x_in
    oy[...] = y_in
    oyaw[...] = yaw_in
    ov[...] = v_in
    oom[...] = om_in
    _substeps(params, out, vc, oc, steps)
    return ox, oy, oyaw, ov, oom


def advance_bases(params: MotionConfig, state: tuple[Array, Array, Array, Array, Array], v_cmd: Array,
                  omega_cmd: Array) -> None:
    """:func:`step_base` over one control step, in place and unchecked: for callers that hold
    ``state`` = five float64 (N,) arrays (x, y, yaw, v, omega) and finite (N,) float64
    commands (the batched env checks its actions once). The same numbers as
    :func:`step_base` to the last bit."""
    _substeps(params, state, _clip(v_cmd, -params.max_linear_speed, params.max_linear_speed),
              _clip(omega_cmd, -params.max_yaw_rate, params.max_yaw_rate), params.substeps)


def _substeps(params: MotionConfig, state: tuple[Array, Array, Array, Array, Array], vc: Array, oc: Array,
              steps: int) -> None:
    """``steps`` physics steps of the bases ``state`` (in place) under the clipped commands.

    The speeds are stepped as (2, N) arrays (wheels, or v and omega); with the default
    integration the chord moves of all substeps are summed after the speed loop, with the
    same operations in the same order per element as :func:`_advance_chord` step by step
    (cumulative sums add sequentially), so the result is the same to the last bit."""
    if params.integration == "arc":
        _substeps_arc(params, state, vc, oc, steps)
        return
    ox, oy, oyaw, ov, oom = state
    n = ov.shape[0]
    half = params.track / 2
    h = params.physics_dt
    moment = params.base_mass * params.com_offset
    kv, kw = moment / params.mass * h, moment / params.yaw_inertia * h
    targets = np.array(wheel_targets(params, vc, oc))         # (2, N) rim-speed targets (left, right)
    turns = np.empty((steps + 1, n))                          # yaw before the steps, then each turn
    turns[0] = oyaw
    vh = np.empty((steps, n))
    for k in range(steps):
        if kv:   # velocity-product terms of the offset centre of mass, before the motors act
            dv = kv * oom * oom
            oom -= kw * ov * oom
            ov += dv
        turn = oom * half
        rims = np.array((ov - turn, ov + turn))               # wheel_targets(params, ov, oom)
        lam_l, lam_r = _wheel_impulses(params, *(targets - rims))
        ov += (lam_l + lam_r) / params.mass
        oom += (lam_r - lam_l) * half / params.yaw_inertia
        np.multiply(oom, h, out=turns[k + 1])
        np.multiply(ov, h, out=vh[k])
    # _advance_chord for every substep: headings by sequential sums, then the moves
    headings = np.cumsum(turns, axis=0)                       # (steps + 1, N)
    c, s = np.cos(headings), np.sin(headings)
    turn = turns[1:]
    c0, s0 = c[:-1], s[:-1]
    offset = params.com_offset
    dx = vh * c0 + offset * (c0 - c[1:] - turn * s0)
    dy = vh * s0 + offset * (s0 - s[1:] + turn * c0)
    dx[0] += ox
    dy[0] += oy
    ox[...] = np.cumsum(dx, axis=0)[-1]
    oy[...] = np.cumsum(dy, axis=0)[-1]
    oyaw[...] = headings[-1]
    wrap_angle(oyaw, out=oyaw)


def _substeps_arc(params: MotionConfig, state: tuple[Array, Array, Array, Array, Array], vc: Array, oc: Array,
                  steps: int) -> None:
    """:func:`_substeps` with ``integration="arc"``, one substep at a time."""
    ox, oy, oyaw, ov, oom = state
    tl, tr = wheel_targets(params, vc, oc)
    half = params.track / 2
    h = params.physics_dt
    moment = params.base_mass * params.com_offset
    kv, kw = moment / params.mass * h, moment / params.yaw_inertia * h
    for _ in range(steps):
        if kv:
            dv = kv * oom * oom
            oom -= kw * ov * oom
            ov += dv
        ul, ur = wheel_targets(params, ov, oom)
        lam_l, lam_r = _wheel_impulses(params, tl - ul, tr - ur)
        ov += (lam_l + lam_r) / params.mass
        oom += (lam_r - lam_l) * half / params.yaw_inertia
        _advance_arc(ox, oy, oyaw, ov, oom, h)
    wrap_angle(oyaw, out=oyaw)


# ---------------------------------------------------------------------------------- head
def step_head(params: MotionConfig, pan_joint, tilt_joint, pan_rate_cmd, tilt_rate_cmd,
              tilt_limits: tuple[float, float], dt: float | None = None
              ) -> tuple[Array, Array, Array, Array]:
    """Advance N pan-tilt heads by ``dt`` s (default one control step).

    Args:
        pan_joint: pan joint angles (world pan = yaw + pan_joint), rad, unwrapped; (N,).
        tilt_joint: tilt joint angles (elevation of the optical axis), rad; (N,).
        pan_rate_cmd, tilt_rate_cmd: joint rates, rad/s, (N,) or scalars.
        tilt_limits: (lo, hi) tilt joint limits, rad (``camera.tilt_limits``), or two (N,)
            arrays (a camera per sub-env).

    Returns:
        (pan_joint, tilt_joint, pan_rate, tilt_rate): the new angles and the rates applied,
        clipped to +-max_pan_rate / +-max_tilt_rate and, for the tilt, so that ``dt``
        does not pass the limits (as :meth:`fovgym.sim.World.apply` clips them).
    """
    n_dt = _check_dt(params, dt)
    step = n_dt * params.physics_dt
    pan = _as_batch("pan_joint", pan_joint)
    n = pan.shape[0]
    tilt = _as_batch("tilt_joint", tilt_joint, n)
    pr = np.clip(_as_batch("pan_rate_cmd", pan_rate_cmd, n), -params.max_pan_rate, params.max_pan_rate)
    tr = _as_batch("tilt_rate_cmd", tilt_rate_cmd, n)
    lo, hi = _tilt_limits(tilt_limits, n)
    rate_lo = np.maximum(-params.max_tilt_rate, (lo - tilt) / step)
    rate_hi = np.minimum(params.max_tilt_rate, (hi - tilt) / step)
    tr = np.clip(tr, np.minimum(rate_lo, 0.0), np.maximum(rate_hi, 0.0))
    return pan + pr * step, tilt + tr * step, pr, tr


def _tilt_limits(tilt_limits: Any, n: int) -> tuple["float | Array", "float | Array"]:
    """(lo, hi) rad: two numbers, or two (N,) arrays (a camera per sub-env)."""
    try:
        lo_raw, hi_raw = tilt_limits
    except (TypeError, ValueError):
        raise ValueError(f"tilt_limits: expected (lo, hi) in rad, got {tilt_limits!r}") from None
    if isinstance(lo_raw, np.ndarray) or isinstance(hi_raw, np.ndarray):
        lo, hi = _as_batch("tilt_limits[0]", lo_raw, n), _as_batch("tilt_limits[1]", hi_raw, n)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
            raise ValueError("tilt_limits: expected finite lo <= hi for every sub-env")
        return lo, hi
    try:
        lo, hi = float(lo_raw), float(hi_raw)
    except (TypeError, ValueError):
        raise ValueError(f"tilt_limits: expected (lo, hi) in rad, got {tilt_limits!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"tilt_limits: expected finite lo <= hi, got {tilt_limits!r}")
    return lo, hi


def optical_centre(x, y, mount_height: float, out: Array | None = None) -> Array:
    """(N, 3) optical centres, world, m: ``mount_height`` above the reference points (x, y)."""
    xa = _as_batch("x", x)
    ya = _as_batch("y", y, xa.shape[0])
    if isinstance(mount_height, bool) or not isinstance(mount_height, (int, float)) \
            or not math.isfinite(mount_height) or mount_height <= 0:
        raise ValueError(f"mount_height: expected a finite height > 0 m, got {mount_height!r}")
    if out is None:
        out = np.empty((xa.shape[0], 3))
    elif out.shape != (xa.shape[0], 3):
        raise ValueError(f"out: expected shape ({xa.shape[0]}, 3), got {out.shape}")
    out[:, 0] = xa
    out[:, 1] = ya
    out[:, 2] = mount_height
    return out


def world_pan(yaw, pan_joint) -> Array:
    """World yaw of the optical axis psi = yaw + pan_joint, wrapped to (-pi, pi], rad."""
    return wrap_angle(np.add(yaw, pan_joint))


# ------------------------------------------------------------------------ one robot, fast
def _impulses_one(params: MotionConfig, du_l: float, du_r: float) -> tuple[float, float]:
    """:func:`_wheel_impulses` for one robot with Python floats (same solution, no arrays)."""
    a = 1.0 / params.mass
    c = (params.track / 2) ** 2 / params.yaw_inertia
    d, o = a + c, a - c
    det = d * d - o * o
    lam0_l = (d * du_l - o * du_r) / det
    lam0_r = (d * du_r - o * du_l) / det
    bound = params.wheel_force * params.physics_dt
    if abs(lam0_l) <= bound and abs(lam0_r) <= bound:
        return lam0_l, lam0_r
    best = (math.inf, lam0_l, lam0_r)
    for fixed_left in (True, False):
        f0, g0 = (lam0_l, lam0_r) if fixed_left else (lam0_r, lam0_l)
        for side in (-bound, bound):
            df = side - f0
            g = min(max(g0 - (o / d) * df, -bound), bound)
            dg = g - g0
            cost = d * df * df + 2 * o * df * dg + d * dg * dg
            if cost < best[0]:
                best = (cost, side, g) if fixed_left else (cost, g, side)
    return best[1], best[2]


def predict_one(params: MotionConfig, yaw: float, v: float, omega: float, v_cmd: float, omega_cmd: float
                ) -> tuple[float, float, float]:
    """One robot over the next control step under (v_cmd, omega_cmd), with Python floats
    (~20 us, for per-step use in the PyBullet env): (dx, dy, dyaw), the world displacement of
    the reference point (m) and the turn (rad) over the step. The same model as
    :func:`step_base` (tested equal)."""
    vc = min(max(v_cmd, -params.max_linear_speed), params.max_linear_speed)
    oc = min(max(omega_cmd, -params.max_yaw_rate), params.max_yaw_rate)
    half = params.track / 2
    tl, tr = vc - oc * half, vc + oc * half
    h = params.physics_dt
    moment = params.base_mass * params.com_offset
    kv, kw = moment / params.mass * h, moment / params.yaw_inertia * h
    arc = params.integration == "arc"
    offset = params.com_offset
    x = y = 0.0
    heading = yaw
    for _ in range(params.substeps):
        if kv:
            dv = kv * omega * omega
            omega -= kw * v * omega
            v += dv
        lam_l, lam_r = _impulses_one(params, tl - (v - omega * half), tr - (v + omega * half))
        v += (lam_l + lam_r) / params.mass
        omega += (lam_r - lam_l) * half / params.yaw_inertia
        dth = omega * h
        if arc:
            chord = v * h * (math.sin(0.5 * dth) / (0.5 * dth) if abs(dth) >= _SMALL_TURN else 1.0 - dth * dth / 24.0)
            x += chord * math.cos(heading + 0.5 * dth)
            y += chord * math.sin(heading + 0.5 * dth)
        else:
            c0, s0 = math.cos(heading), math.sin(heading)
            c1, s1 = math.cos(heading + dth), math.sin(heading + dth)
            x += v * h * c0 + offset * (c0 - c1 - dth * s0)
            y += v * h * s0 + offset * (s0 - s1 + dth * c0)
        heading += dth
    return x, y, heading - yaw

__getattr__ = renamed(__name__, {'MotionParams': 'MotionConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
