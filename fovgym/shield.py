"""RNA shield: keep the robot's position outside RNA inflated by a margin, around any policy.

The env's best-view tracker keeps every feature point in view wherever the best-view
margin is >= 0 px and the head can follow; RNA is exactly where that margin is < 0. So a
shield that keeps the robot's reference point (the optical centre sits straight above it)
outside RNA inflated by ``margin`` keeps the view, up to what the tracker's field and the
head speed limits allow (measured, see ``docs/agents.md``).

Barrier. ``h(p) = sdf(p) - margin`` (m; ``sdf`` the region's signed distance, negative inside,
read from its 2.5 cm grid). Before an action (v, omega) is applied the shield predicts the
robot's motion with the identified motion model (:func:`fovgym.motion.step_base`, batched
over candidates): the position p1 after the step, then ``brake_steps`` steps of braking
(commands 0, 0) from there. An action is *admissible* when

1. the discrete-time barrier condition holds: ``h(p1) >= (1 - gamma) h(p0)``, and
2. the braking backup stays outside: ``min h`` over p1 and the braking positions is
   ``>= min(0, (1 - gamma) h(p0))``.

The policy's action passes when it is admissible; otherwise it is replaced by the closest
admissible candidate (distance in the normalised action space, the yaw-rate change weighted
by ``omega_weight``: the shield rather turns along the boundary than stops) from a fixed set
(the policy's own action with v scaled by 0.75, 0.5, 0.25, 0, and a ``v_levels`` x
``omega_levels`` grid of (v, omega) in [-1, 1]^2, braking and turning in place included).
If no candidate meets 1, the closest one meeting 2 alone is taken; if none meets 2 (a state
that already broke the invariant, e.g. a start inside the inflated RNA), the one with the
largest backup ``min h``.

Guarantee (in the motion model, for starts with h(p0) >= 0 at rest): braking stops the robot
within ``brake_steps`` steps from any speed (checked at construction), so if the backup of
the action taken at t keeps h >= 0, braking at t + 1 is admissible under condition 2 (its
backup is the same path, one step later, ending at rest). By induction the robot's
position never enters the inflated RNA: h >= 0 at every step. What remains outside it: the
difference between the model and PyBullet (mm per step, ``docs/motion_model.md``), the
grid's resolution, and the tracker (its interpolated best-view field and joint speed
limits); the margin covers the first two, the third is measured. The shield knows nothing
of obstacles or the workspace; a policy that drives the head itself (FovNavPanTilt-v0)
gets its position shielded but not its view.

``info["shield"]`` is 1.0 on a step whose action the shield replaced, else 0.0. Every
wrapper goes through :class:`Shield` (decide, count, penalise, flag); they differ only in
their env's API: :class:`RNAShield` (one PyBullet env), :class:`RNAShieldVector` (the
native batched env), and in :mod:`fovgym.rl` the SB3 ``VecEnvWrapper`` of training and the
shielded policies of ``fovgym eval shielded:SPEC``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

import gymnasium as gym
import numpy as np

from fovgym.envs.vector import FovNavVectorEnv
from fovgym.errors import ConfigError
from fovgym.motion import MotionParams, step_base
from fovgym.rna.region import FAR, DistanceGrid
from fovgym.schema import Section, option, read_dataclass

SdfFunction = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""(sub-env index (K,), x (K,) m, y (K,) m) -> signed distance to RNA (K,), m, negative inside."""

_SCALES = (0.75, 0.5, 0.25, 0.0)
"""The policy's v scaled by these are candidates too (its omega kept)."""
LEVEL_PASSED, LEVEL_BARRIER, LEVEL_BACKUP, LEVEL_BEST_EFFORT = 0, 1, 2, 3
"""How an action was chosen: the policy's passed; replaced by the closest candidate meeting
conditions 1 and 2; meeting 2 only; the largest backup min h (the invariant was broken)."""


@dataclass(frozen=True)
class ShieldSettings:
    """Tuning of the RNA shield (see the module doc)."""

    margin: float = option(0.15, "RNA is inflated by this much, m", lo=0.0)
    gamma: float = option(0.5, "barrier rate: h(next) >= (1 - gamma) h(now)", lo=0.0, hi=1.0, lo_open=True)
    brake_steps: int = option(4, "control steps of the braking backup checked after each action", lo=1)
    v_levels: int = option(5, "candidate forward speeds in [-1, 1]", lo=2)
    omega_levels: int = option(7, "candidate yaw rates in [-1, 1]", lo=2)
    omega_weight: float = option(0.5, "weight of the yaw-rate change in 'closest' (v has 1): below 1 the shield "
                                 "turns rather than brakes", lo=0.0)
    penalty: float = option(0.0, "reward subtracted on a step the shield replaced the action (training)", lo=0.0)

    @classmethod
    def read(cls, values: "Mapping[str, Any] | ShieldSettings | None", source: str = "shield") -> "ShieldSettings":
        """Settings from a mapping (every key checked, :func:`fovgym.schema.read_dataclass`)."""
        if isinstance(values, ShieldSettings):
            return values
        if values is not None and not isinstance(values, Mapping):
            raise ConfigError(source, "", f"expected a mapping of shield settings, got {type(values).__name__}")
        return read_dataclass(Section(dict(values or {}), source, error=ConfigError), cls())


@dataclass
class ShieldResult:
    """What :meth:`ShieldCore.filter` did for N robots.

    Attributes:
        actions: (N, 2) normalised (v, omega) to apply.
        replaced: (N,) bool, the policy's action was replaced.
        level: (N,) int, ``LEVEL_*``.
        h: (N,) barrier value at the current position, m (sdf - margin).
    """

    actions: np.ndarray
    replaced: np.ndarray
    level: np.ndarray
    h: np.ndarray


def grid_sdf(grid: DistanceGrid) -> SdfFunction:
    """Signed distance (m) from a region's look-up grid at the cell holding each point
    (outside the grid: ``FAR``); the index argument is ignored (one layout)."""
    ox, oy = float(grid.origin[0]), float(grid.origin[1])
    res = float(grid.resolution)
    ny, nx = grid.sdf.shape

    def sdf(_idx: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        i = np.floor((x - ox) / res).astype(np.int64)
        j = np.floor((y - oy) / res).astype(np.int64)
        valid = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        return np.where(valid, grid.sdf[np.clip(j, 0, ny - 1), np.clip(i, 0, nx - 1)], FAR)
    return sdf


class ShieldCore:
    """The shield's decision for batches of robots (pure numpy; see the module doc).

    Args:
        motion: the robot's motion model (``MotionParams.from_world_config``).
        settings: :class:`ShieldSettings` (or a mapping of them).
        grid_resolution: cell size of the sdf grid, m (adds to the distance beyond which
            no check is needed).
    """

    def __init__(self, motion: MotionParams, settings: "ShieldSettings | Mapping | None" = None,
                 grid_resolution: float = 0.025) -> None:
        if not isinstance(motion, MotionParams):
            raise ValueError(f"motion: expected a MotionParams, got {type(motion).__name__}")
        self.motion = motion
        self.settings = s = ShieldSettings.read(settings)
        stop = self._steps_to_stop()
        if s.brake_steps < stop:
            raise ConfigError("shield", "brake_steps", f"braking from full speed takes {stop} control steps in "
                              f"this robot's model; expected brake_steps >= {stop}, got {s.brake_steps}")
        v = np.linspace(-1.0, 1.0, s.v_levels)
        w = np.linspace(-1.0, 1.0, s.omega_levels)
        self.grid_actions = np.stack(np.meshgrid(v, w, indexing="ij"), axis=-1).reshape(-1, 2)
        dt = motion.control_dt
        step = motion.max_linear_speed * dt * 1.05 + abs(motion.com_offset) * (motion.max_yaw_rate * dt) ** 2 + 1e-3
        self.step_reach = step + 2 * grid_resolution
        """Largest change of h over one control step, m (a bound: travel plus grid error)."""
        self.brake_reach = 1.25 * self._brake_distance()
        """Bound on the distance braking covers from any speed, m (simulated from the corners, +25%)."""
        self.check_distance = max(step + self.brake_reach + 2 * grid_resolution, self.step_reach / s.gamma)
        """Beyond h > this (m) every action is admissible: no prediction needed."""

    def _brake_distance(self) -> float:
        """Largest displacement of braking (commands 0, 0) from the corners of the speed box, m."""
        m = self.motion
        vs, ws = (m.max_linear_speed, -m.max_linear_speed), (m.max_yaw_rate, 0.0, -m.max_yaw_rate)
        n = len(vs) * len(ws)
        st = [np.zeros(n), np.zeros(n), np.zeros(n), np.repeat(vs, len(ws)).astype(float), np.tile(ws, len(vs))]
        st = step_base(m, *st, 0.0, 0.0, dt=m.control_dt * self.settings.brake_steps)
        return float(np.max(np.hypot(st[0], st[1])))

    def _steps_to_stop(self) -> int:
        m = self.motion
        st = [np.zeros(1), np.zeros(1), np.zeros(1), np.full(1, m.max_linear_speed), np.full(1, m.max_yaw_rate)]
        for k in range(1, 50):
            st = list(step_base(m, *st, 0.0, 0.0))
            if abs(st[3][0]) < 1e-12 and abs(st[4][0]) < 1e-12:
                return k
        raise ValueError("motion: braking does not stop the robot within 50 control steps")

    def predict(self, x, y, yaw, v, omega, actions: np.ndarray, sdf: SdfFunction, idx: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """For K (state, normalised action) pairs of sub-envs ``idx``: (h after the step,
        min h over that position and the braking backup after it), m."""
        m, margin = self.motion, self.settings.margin
        st = step_base(m, x, y, yaw, v, omega, actions[:, 0] * m.max_linear_speed,
                       actions[:, 1] * m.max_yaw_rate)
        h1 = sdf(idx, st[0], st[1]) - margin
        hmin = h1.copy()
        for _ in range(self.settings.brake_steps):
            st = step_base(m, *st, 0.0, 0.0, out=st)
            np.minimum(hmin, sdf(idx, st[0], st[1]) - margin, out=hmin)
        return h1, hmin

    def filter(self, x, y, yaw, v, omega, actions: np.ndarray, sdf: SdfFunction) -> ShieldResult:
        """Shield N robots: state arrays (N,) (x, y m; yaw rad; v m/s; omega rad/s, world),
        ``actions`` (N, 2) normalised (v, omega) in [-1, 1] (clipped here), ``sdf`` the
        signed distance of each robot's layout. Returns the actions to apply."""
        x, y, yaw, v, omega = (np.asarray(a, dtype=np.float64).reshape(-1) for a in (x, y, yaw, v, omega))
        n = x.shape[0]
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, 2):
            raise ValueError(f"actions: expected shape ({n}, 2) of normalised (v, omega), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: expected finite numbers in [-1, 1], got NaN or inf")
        a = np.clip(a, -1.0, 1.0)
        s = self.settings
        idx = np.arange(n)
        h0 = sdf(idx, x, y) - s.margin
        out = a.copy()
        replaced = np.zeros(n, dtype=bool)
        level = np.zeros(n, dtype=np.int8)
        near = np.flatnonzero(h0 <= self.check_distance)
        if near.size == 0:
            return ShieldResult(out, replaced, level, h0)
        # first the policy's own action for the near robots, then candidates for those it fails
        g1n = (1.0 - s.gamma) * h0[near]
        h1, hmin = self.predict(x[near], y[near], yaw[near], v[near], omega[near], a[near], sdf, near)
        fails = ~((h1 >= g1n) & (hmin >= np.minimum(g1n, 0.0)))
        bad = near[fails]
        if bad.size == 0:
            return ShieldResult(out, replaced, level, h0)
        k = bad.size
        own = a[bad][:, None, :] * np.array([[sc, 1.0] for sc in _SCALES])[None]
        cands = np.concatenate([own, np.broadcast_to(self.grid_actions, (k,) + self.grid_actions.shape)], axis=1)
        c = cands.shape[1]
        rep = np.repeat(bad, c)
        h1c, hminc = self.predict(x[rep], y[rep], yaw[rep], v[rep], omega[rep], cands.reshape(-1, 2), sdf, rep)
        h1c, hminc = h1c.reshape(k, c), hminc.reshape(k, c)
        g1 = ((1.0 - s.gamma) * h0[bad])[:, None]
        ok2 = hminc >= np.minimum(g1, 0.0)
        ok1 = (h1c >= g1) & ok2
        diff = cands - a[bad][:, None, :]
        dist = np.hypot(diff[..., 0], s.omega_weight * diff[..., 1])
        any1, any2 = ok1.any(axis=1), ok2.any(axis=1)
        choice = np.where(any1, np.argmin(np.where(ok1, dist, np.inf), axis=1),
                          np.where(any2, np.argmin(np.where(ok2, dist, np.inf), axis=1),
                                   np.argmax(hminc - 1e-6 * dist, axis=1)))
        out[bad] = cands[np.arange(k), choice]
        replaced[bad] = True
        level[bad] = np.where(any1, LEVEL_BARRIER, np.where(any2, LEVEL_BACKUP, LEVEL_BEST_EFFORT))
        return ShieldResult(out, replaced, level, h0)


def motion_of(env: Any) -> MotionParams:
    """The motion model of a fovgym env (PyBullet or batched): from its world config."""
    return MotionParams.from_world_config(env.unwrapped.config.world_config())


# ------------------------------------------------------------------ the robots' states
def require_fovgym_env(env: Any) -> None:
    """Raise TypeError unless ``env`` is a fovgym PyBullet env (possibly wrapped)."""
    for attr in ("world", "region", "config"):
        if not (hasattr(type(env.unwrapped), attr) or attr in vars(env.unwrapped)):
            raise TypeError(f"env: expected a fovgym env (with .{attr}), got {type(env.unwrapped).__name__}")


def env_state(env: Any) -> tuple[tuple[np.ndarray, ...], SdfFunction]:
    """The robot of one fovgym PyBullet env as one row: its state (x, y, yaw, v, omega;
    (1,) arrays, world m, rad, m/s, rad/s) and the signed distance of its region's grid."""
    u = env.unwrapped
    st = u.world.state()
    state = tuple(np.array([value], dtype=np.float64) for value in (st.x, st.y, st.yaw, st.v, st.omega))
    return state, grid_sdf(u.region.grid)


def vector_state(venv: Any) -> tuple[tuple[np.ndarray, ...], SdfFunction]:
    """The batched env's robot states (x, y, yaw, v, omega; (N,) arrays, world m, rad, m/s,
    rad/s) and the signed distance of each sub-env's layout, for :meth:`ShieldCore.filter`.
    The one place that reads :class:`fovgym.envs.vector.FovNavVectorEnv`'s internals."""
    inner = getattr(venv, "unwrapped", venv)
    if not isinstance(inner, FovNavVectorEnv):
        raise TypeError(f"venv: expected a fovgym batched env (FovNavVectorEnv), got {type(inner).__name__}")
    slots, bank = inner._slot, inner._bank

    def sdf(idx: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return bank.region_at(slots[idx], x, y)[1]
    return (inner._x, inner._y, inner._yaw, inner._v, inner._omega), sdf


def robot_state(env: Any) -> tuple[tuple[np.ndarray, ...], SdfFunction]:
    """:func:`vector_state` of a batched env (N sub-envs), else :func:`env_state` (N = 1)."""
    return vector_state(env) if isinstance(getattr(env, "unwrapped", env), FovNavVectorEnv) else env_state(env)


def _apply(core: ShieldCore, state: tuple[np.ndarray, ...], sdf: SdfFunction, actions: np.ndarray
           ) -> tuple[np.ndarray, ShieldResult]:
    """Shield the (N, action size) actions of N robots: the actions to apply (float32, the
    head part clipped to [-1, 1] and otherwise unchanged) and the decision."""
    a = np.asarray(actions, dtype=np.float64)
    n = state[0].shape[0]
    if a.ndim != 2 or a.shape[0] != n or a.shape[1] < 2:
        raise ValueError(f"actions: expected shape ({n}, action size >= 2), got {a.shape}")
    res = core.filter(*state, a[:, :2], sdf)
    out = np.clip(a, -1.0, 1.0)
    out[:, :2] = res.actions
    return out.astype(np.float32), res


def shield_batch(venv: Any, actions: np.ndarray, core: ShieldCore) -> tuple[np.ndarray, ShieldResult]:
    """Shield the actions (N, action size) of a native batched env (before its ``step``):
    the actions to pass on (float32, head part unchanged) and the decision. Counts nothing
    and changes no reward (:class:`Shield` does)."""
    return _apply(core, *vector_state(venv), actions)


# ------------------------------------------------------------------ the shield around steps
class Shield:
    """The RNA shield around the steps of N robots, as every shield wrapper uses it: before a
    step :meth:`before_step` shields the policy's actions (:class:`ShieldCore`) and counts the
    actions and the replaced ones; after it :meth:`after_step` lowers the reward of each step
    whose action was replaced by ``settings.penalty`` and gives ``info["shield"]`` (1.0
    replaced, else 0.0). The wrappers (:class:`RNAShield`, :class:`RNAShieldVector`, and for
    training and evaluation :mod:`fovgym.rl.sb3_shield` and :class:`fovgym.rl.policy_specs.ShieldedPolicy`)
    only adapt this to their APIs.

    Args:
        settings: :class:`ShieldSettings` or a mapping of them.
    """

    def __init__(self, settings: "ShieldSettings | Mapping | None" = None) -> None:
        self.settings = ShieldSettings.read(settings)
        self.steps = 0
        """Actions shielded (every robot, all episodes)."""
        self.interventions = 0
        """Actions the shield replaced."""
        self._core: ShieldCore | None = None
        self._world: Any = None

    def core_for(self, env: Any) -> ShieldCore:
        """The decision part for ``env``'s robot (a PyBullet or batched fovgym env), rebuilt
        when the env's world settings change."""
        world = env.unwrapped.config.world
        if self._core is None or self._world != world:
            self._core = ShieldCore(motion_of(env), self.settings)
            self._world = world
        return self._core

    def before_step(self, env: Any, actions: np.ndarray) -> tuple[np.ndarray, ShieldResult]:
        """The actions ``env`` is to get for the policy's (N, action size) ``actions`` (N = 1
        for a PyBullet env, the sub-envs of a batched one; float32) and the decision."""
        safe, res = _apply(self.core_for(env), *robot_state(env), actions)
        self.steps += len(res.replaced)
        self.interventions += int(res.replaced.sum())
        return safe, res

    def after_step(self, rewards: np.ndarray, replaced: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The (N,) rewards of the step taken, less ``penalty`` where the action was
        ``replaced`` (their dtype kept), and ``info["shield"]``: (N,) 1.0 replaced, else 0.0."""
        rewards = np.asarray(rewards)
        if self.settings.penalty > 0:
            rewards = rewards - rewards.dtype.type(self.settings.penalty) * replaced
        return rewards, replaced.astype(np.float64)


class ShieldCounts:
    """``steps`` (actions shielded) and ``interventions`` (actions replaced) of a wrapper's
    :class:`Shield` (its ``shield``), over the wrapper's life."""

    shield: Shield

    @property
    def steps(self) -> int:
        return self.shield.steps

    @property
    def interventions(self) -> int:
        return self.shield.interventions


class RNAShield(ShieldCounts, gym.Wrapper):
    """Wrap any fovgym PyBullet env: each action's (v, omega) goes through the RNA shield
    (see the module doc) before the env applies it; the head part of a FovNavPanTilt-v0
    action passes unchanged. ``RNAShield(env).unwrapped`` is the env (planners still see it).

    Info keys added on every step: ``shield`` (1.0 replaced, else 0.0), ``shield_level``
    (``LEVEL_*``), ``shield_h`` (m, sdf - margin before the step). With ``penalty`` > 0 the
    reward of a replaced step is lowered by it (for training with the shield inside).

    Args:
        env: a fovgym env (``gym.make("fovgym/FovNav...")``, possibly wrapped).
        settings: :class:`ShieldSettings` or a mapping of them (``margin``, ``gamma``, ...).
    """

    def __init__(self, env: gym.Env, settings: "ShieldSettings | Mapping | None" = None) -> None:
        super().__init__(env)
        require_fovgym_env(env)
        self.shield = Shield(settings)
        self.settings = self.shield.settings

    @property
    def core(self) -> ShieldCore:
        """The decision part, rebuilt when the env's world settings change."""
        return self.shield.core_for(self.env)

    def shield_action(self, action: np.ndarray) -> tuple[np.ndarray, ShieldResult]:
        """The action the env will get for ``action`` (same shape, float32) and the decision."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        dims = self.env.unwrapped.action_space.shape[0]
        if a.shape != (dims,):
            raise ValueError(f"action: expected {dims} numbers in [-1, 1], got shape {np.shape(action)}")
        safe, res = self.shield.before_step(self.env, a[None, :])
        return safe[0], res

    def step(self, action: np.ndarray):
        safe, res = self.shield_action(action)
        obs, reward, terminated, truncated, info = self.env.step(safe)
        rewards, flags = self.shield.after_step(np.array([reward], dtype=np.float64), res.replaced)
        info = dict(info)
        info["shield"] = float(flags[0])
        info["shield_level"] = int(res.level[0])
        info["shield_h"] = float(res.h[0])
        return obs, float(rewards[0]), terminated, truncated, info


class RNAShieldVector(ShieldCounts, gym.vector.VectorWrapper):
    """The RNA shield around a native batched env (``gym.make_vec(..., vectorization_mode=
    "vector_entry_point")``): info gains ``shield`` (N,) 1.0 where the action was replaced.
    With ``penalty`` > 0 the rewards of replaced steps are lowered by it."""

    def __init__(self, env: gym.vector.VectorEnv, settings: "ShieldSettings | Mapping | None" = None) -> None:
        super().__init__(env)
        vector_state(env)                  # fails early on anything but a fovgym batched env
        self.shield = Shield(settings)
        self.settings = self.shield.settings
        self.shield.core_for(env)          # and on settings this robot cannot brake with

    @property
    def core(self) -> ShieldCore:
        """The decision part, rebuilt when the env's world settings change."""
        return self.shield.core_for(self.env)

    def step(self, actions: np.ndarray):
        safe, res = self.shield.before_step(self.env, actions)
        obs, reward, terminated, truncated, info = self.env.step(safe)
        reward, flags = self.shield.after_step(reward, res.replaced)
        info = dict(info)
        info["shield"] = flags
        info["_shield"] = np.ones(res.replaced.shape, dtype=bool)
        return obs, reward, terminated, truncated, info
