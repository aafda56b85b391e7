"""The shield's decision for batches of robots: accept the policy's action when its plan (the
action, then the backup) keeps every point in view, else the closest candidate whose plan
does (pure numpy; see :mod:`fovgym.shield` for the argument)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from fovgym.core.errors import ConfigError
from fovgym.shield.heads import HeadRule
from fovgym.shield.rollout import RobotStates, ViewModel, rollout, steps_to_stop
from fovgym.shield.settings import LEVEL_BEST_EFFORT, LEVEL_PASSED, LEVEL_REPLACED, ShieldConfig
from fovgym.sim.motion import MotionConfig

_SCALES = (0.75, 0.5, 0.25, 0.0)
"""The policy's v scaled by these are candidates too (its omega kept)."""
_BRAKE = len(_SCALES)
"""Index of the brake, (0, 0), among the candidates (the first of the fixed grid)."""


@dataclass
class ShieldResult:
    """What :meth:`ShieldCore.filter` did for N robots.

    Attributes:
        actions: (N, action size) normalised actions to apply.
        replaced: (N,) bool, the policy's action was replaced.
        level: (N,) int, ``LEVEL_*``.
        margin: (N,) smallest view margin over the applied action's plan, px (``-inf``: a
            point undetectable on it).
    """

    actions: np.ndarray
    replaced: np.ndarray
    level: np.ndarray
    margin: np.ndarray


class ShieldCore:
    """Decide the actions of N robots (see the module doc).

    Args:
        motion: the robot's motion model (``MotionConfig.from_world_config``).
        settings: :class:`ShieldConfig` (or a mapping of them).

    Raises:
        ConfigError: ``backup_steps`` shorter than braking to rest + 1 step for the head.
    """

    def __init__(self, motion: MotionConfig, settings: "ShieldConfig | Mapping | None" = None) -> None:
        if not isinstance(motion, MotionConfig):
            raise ValueError(f"motion: expected a MotionConfig, got {type(motion).__name__}")
        self.motion = motion
        self.settings = s = ShieldConfig.read(settings)
        need = steps_to_stop(motion) + 1
        if s.backup_steps < need:
            raise ConfigError("shield", "backup_steps", f"braking to rest takes {need - 1} control steps in this "
                              f"robot's model and the head needs one more; expected backup_steps >= {need}, "
                              f"got {s.backup_steps}")
        v = np.linspace(-1.0, 1.0, s.v_levels)
        w = np.linspace(-1.0, 1.0, s.omega_levels)
        grid = np.stack(np.meshgrid(v, w, indexing="ij"), axis=-1).reshape(-1, 2)
        self.grid_actions = np.concatenate([np.zeros((1, 2)), grid[np.any(grid != 0.0, axis=1)]])
        """(C, 2) fixed candidates; row 0 is the backup itself, (0, 0)."""

    def safe(self, model: ViewModel, worst: np.ndarray, settled: np.ndarray) -> np.ndarray:
        """(K,) bool: a plan is safe when it settles with every step's margin at least the
        model's ``threshold_px`` (the angle margin in px)."""
        return settled & (worst >= model.threshold_px)

    def filter(self, model: ViewModel, states: RobotStates, actions: np.ndarray, head: HeadRule) -> ShieldResult:
        """Shield N robots: ``actions`` (N, action size) normalised in [-1, 1] (clipped here;
        the first two are (v, omega), the rest the head's, read by ``head``)."""
        n = states.x.shape[0]
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim != 2 or a.shape[0] != n or a.shape[1] != head.action_dim:
            raise ValueError(f"actions: expected shape ({n}, {head.action_dim}) of normalised actions, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: expected finite numbers in [-1, 1], got NaN or inf")
        a = np.clip(a, -1.0, 1.0)
        s = self.settings
        worst, settled = rollout(model, states, a[:, :2], s.backup_steps, head.policy_rates(model, states, a))
        ok = self.safe(model, worst, settled)
        out = a.copy()
        replaced = ~ok
        level = np.where(ok, LEVEL_PASSED, LEVEL_REPLACED).astype(np.int8)
        bad = np.flatnonzero(replaced)
        if bad.size == 0:
            return ShieldResult(out, replaced, level, worst)
        k = bad.size
        own = a[bad][:, None, :2] * np.array([[sc, 1.0] for sc in _SCALES])[None]
        cands = np.concatenate([own, np.broadcast_to(self.grid_actions, (k,) + self.grid_actions.shape)], axis=1)
        c = cands.shape[1]
        rows = np.repeat(bad, c)
        wc, sc = rollout(model, states.take(rows), cands.reshape(-1, 2), s.backup_steps)
        wc, sc = wc.reshape(k, c), sc.reshape(k, c)
        okc = self.safe(model, wc, sc)
        diff = cands - a[bad][:, None, :2]
        dist = np.hypot(diff[..., 0], s.omega_weight * diff[..., 1])
        any_ok, any_settled = okc.any(axis=1), sc.any(axis=1)
        score = np.where(sc | ~any_settled[:, None], wc, -np.inf)
        fallback = np.argmax(score - 1e-9 * dist, axis=1)
        # every plan has an undetectable point (-inf ties, which argmax would settle on the
        # policy's own scaled action): brake, the backup, rather than drive on
        fallback = np.where(np.isfinite(score).any(axis=1), fallback, _BRAKE)
        choice = np.where(any_ok, np.argmin(np.where(okc, dist, np.inf), axis=1), fallback)
        pick = np.arange(k)
        chosen = cands[pick, choice]
        out[bad, :2] = chosen
        if head.action_dim > 2:
            out[bad, 2:] = head.replacement_head(model, states.take(bad), chosen)
        level[bad] = np.where(any_ok, LEVEL_REPLACED, LEVEL_BEST_EFFORT)
        margin = worst.copy()
        margin[bad] = wc[pick, choice]
        return ShieldResult(out, replaced, level, margin)
