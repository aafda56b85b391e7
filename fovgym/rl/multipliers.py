"""Lagrange multiplier updates of PPO-Lagrangian (:mod:`fovgym.rl.lagrangian`), chosen in the
recipe by name (``agent.lagrangian.multiplier``, :data:`MULTIPLIERS`); no torch or SB3 here.

Each update takes J_c, the mean cost of the episodes that ended in the last rollout (cost per
episode: steps with a point out of view), and returns the multiplier lambda >= 0 that weighs
the cost advantage in the next policy update.

* :class:`GradientAscent`: lambda <- clip(lambda + lr (J_c - limit), 0, lambda_max): projected
  gradient ascent, which is integral control only, so it overshoots and oscillates (Stooke,
  Achiam & Abbeel 2020).
* :class:`PIDMultiplier`: lambda = clip(Kp e + Ki I + Kd max(0, dJ), 0, lambda_max), e = J_c -
  limit, I = max(0, I + e) (the integral clamped at 0, so a long feasible stretch cannot wind
  it below 0), dJ = J~_t - J~_{t-d_delay}, J~ an exponential moving average of J_c
  (``d_ema``) (Stooke, Achiam & Abbeel 2020, "Responsive Safety in Reinforcement Learning by
  PID Lagrangian Methods"; OmniSafe's CPPOPID gains are Kp 0.1, Ki 0.01, Kd 0.01, d_delay 10,
  EMA 0.95).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from enum import Enum


class MultiplierKind(str, Enum):
    """How the Lagrange multiplier follows the episode cost (``agent.lagrangian.multiplier``)."""

    GRADIENT = "gradient"
    """projected gradient ascent (:class:`GradientAscent`)."""
    PID = "pid"
    """PID-Lagrangian (:class:`PIDMultiplier`)."""


def _check(name: str, value: float, *, positive: bool = False) -> float:
    value = float(value)
    ok = value == value and abs(value) != float("inf") and (value > 0 if positive else value >= 0)
    if not ok:
        raise ValueError(f"{name}: expected a finite number {'>' if positive else '>='} 0, got {value!r}")
    return value


@dataclass
class GradientAscent:
    """lambda <- clip(lambda + lr (J_c - cost_limit), 0, lambda_max) after each rollout.

    Attributes:
        cost_limit: allowed mean cost per episode.
        lr: step size (cost units per step of lambda).
        value: the multiplier now (starts at the initial multiplier).
        lambda_max: upper bound.
    """

    cost_limit: float
    lr: float = 0.035
    value: float = 0.0
    lambda_max: float = 100.0

    def __post_init__(self) -> None:
        self.cost_limit = _check("cost_limit", self.cost_limit)
        self.lr = _check("lambda_lr", self.lr)
        self.value = _check("lambda_init", self.value)
        self.lambda_max = _check("lambda_max", self.lambda_max, positive=True)
        self.value = min(self.value, self.lambda_max)

    def update(self, episode_cost: float) -> float:
        """One step from the mean episode cost ``episode_cost``; returns the new lambda."""
        self.value = float(min(max(self.value + self.lr * (episode_cost - self.cost_limit), 0.0), self.lambda_max))
        return self.value


@dataclass
class PIDMultiplier:
    """lambda = clip(kp e + ki I + kd max(0, J~_t - J~_{t-d_delay}), 0, lambda_max) (module doc).

    Attributes:
        cost_limit: allowed mean cost per episode.
        kp, ki, kd: the gains (per cost unit).
        d_delay: updates between the two smoothed costs of the D term (>= 1).
        d_ema: weight of the old value in the moving average J~ of the D term, in [0, 1)
            (0: J~ is the last J_c).
        lambda_max: upper bound.
        value: the multiplier now (``lambda_init`` before the first update).
        integral: I, the sum of the errors clamped at 0.
    """

    cost_limit: float
    kp: float = 0.1
    ki: float = 0.01
    kd: float = 0.01
    d_delay: int = 10
    d_ema: float = 0.95
    lambda_max: float = 100.0
    value: float = 0.0
    integral: float = 0.0
    _smoothed: float | None = field(default=None, repr=False)
    _history: deque = field(default_factory=deque, repr=False)

    def __post_init__(self) -> None:
        self.cost_limit = _check("cost_limit", self.cost_limit)
        for name in ("kp", "ki", "kd"):
            setattr(self, name, _check(name, getattr(self, name)))
        if int(self.d_delay) != self.d_delay or self.d_delay < 1:
            raise ValueError(f"d_delay: expected an integer >= 1, got {self.d_delay!r}")
        self.d_delay = int(self.d_delay)
        if not 0.0 <= self.d_ema < 1.0:
            raise ValueError(f"d_ema: expected a number in [0, 1), got {self.d_ema!r}")
        self.lambda_max = _check("lambda_max", self.lambda_max, positive=True)
        self.value = min(_check("lambda_init", self.value), self.lambda_max)
        self._history = deque(self._history, maxlen=self.d_delay)

    def update(self, episode_cost: float) -> float:
        """One PID step from the mean episode cost ``episode_cost``; returns the new lambda.

        The D term compares J~ now with J~ ``d_delay`` updates ago (the oldest one kept while
        fewer than ``d_delay`` updates have passed; 0 on the first update)."""
        error = float(episode_cost) - self.cost_limit
        self.integral = max(0.0, self.integral + error)
        j = float(episode_cost)
        self._smoothed = j if self._smoothed is None else self.d_ema * self._smoothed + (1.0 - self.d_ema) * j
        before = self._history[0] if self._history else self._smoothed
        derivative = max(0.0, self._smoothed - before)
        self._history.append(self._smoothed)
        raw = self.kp * error + self.ki * self.integral + self.kd * derivative
        self.value = float(min(max(raw, 0.0), self.lambda_max))
        return self.value


Multiplier = GradientAscent | PIDMultiplier
"""Either multiplier: ``value`` (lambda now) and ``update(episode_cost) -> lambda``."""

MULTIPLIERS: dict[MultiplierKind, type] = {MultiplierKind.GRADIENT: GradientAscent, MultiplierKind.PID: PIDMultiplier}
"""The multiplier class of each :class:`MultiplierKind`."""
