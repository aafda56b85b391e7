"""Interval estimates over training runs (Agarwal et al., *Deep Reinforcement Learning at
the Edge of the Statistical Precipice*, NeurIPS 2021): mean and interquartile mean (IQM)
with stratified bootstrap confidence intervals, probability of improvement, and
performance profiles.

The unit of sampling is a training run (one seed), never an episode: a score matrix has
shape ``(n_runs, n_tasks)``, one row per run and one column per task (here an evaluation
set such as the test seeds, the unseen layouts or ``paper_sim``). A *stratified* bootstrap
resamples the runs with replacement independently within each task (column), as rliable
does; with one task it is the ordinary bootstrap over runs.

Computed with scipy only: the IQM is ``scipy.stats.trim_mean(x, 0.25)`` of all scores, the
intervals are ``scipy.stats.bootstrap`` percentile intervals with one sample per task
(scipy resamples each sample independently: the stratified bootstrap). rliable 1.2.0 is
not used: it does not import with numpy 2 (its ``arch`` dependency breaks).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
N_RESAMPLES = 2000
"""Bootstrap resamples per interval (rliable's default)."""


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores (25% cut off each end,
    ``scipy.stats.trim_mean``; with n scores ``int(0.25 n)`` are cut at each end)."""
    return float(stats.trim_mean(np.asarray(scores, dtype=float).ravel(), 0.25))


def mean(scores: np.ndarray) -> float:
    """Mean of all scores."""
    return float(np.mean(np.asarray(scores, dtype=float)))


AGGREGATES: dict[str, Callable[[np.ndarray], float]] = {"mean": mean, "iqm": iqm}
_ALONG: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "mean": lambda a: np.mean(a, axis=-1), "iqm": lambda a: stats.trim_mean(a, 0.25, axis=-1)}
"""The aggregates along the last axis (vectorised over bootstrap resamples)."""


def _rng_kwargs(seed: int) -> dict:
    """scipy >= 1.15 takes ``rng``; older versions ``random_state``."""
    name = "rng" if "rng" in inspect.signature(stats.bootstrap).parameters else "random_state"
    return {name: np.random.default_rng(seed)}


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its confidence interval (same unit as the scores)."""

    value: float
    low: float
    high: float

    def as_dict(self) -> dict[str, float]:
        return {"value": self.value, "low": self.low, "high": self.high}


def _matrix(scores: np.ndarray | Sequence) -> np.ndarray:
    m = np.asarray(scores, dtype=float)
    if m.ndim == 1:
        m = m[:, None]
    if m.ndim != 2 or m.shape[0] < 1 or m.shape[1] < 1:
        raise ValueError(f"scores: expected a (runs, tasks) matrix with at least one run, got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError("scores: every score must be finite")
    return m


def _degenerate(samples: Sequence[np.ndarray]) -> bool:
    return all(len(s) < 2 or np.all(s == s[0]) for s in samples)


def stratified_bootstrap(samples: Sequence[np.ndarray], statistic: Callable[..., float],
                         confidence: float = CONFIDENCE, n_resamples: int = N_RESAMPLES,
                         seed: int = 0, vectorized: bool = False) -> Estimate:
    """``statistic(*samples)`` with a percentile CI from resampling each sample (stratum)
    independently with replacement (``scipy.stats.bootstrap``). When no sample can vary
    (one run, or equal scores) the interval is the point itself. A ``vectorized``
    statistic takes an ``axis`` keyword (scipy's convention)."""
    samples = [np.asarray(s, dtype=float) for s in samples]
    value = float(statistic(*samples, axis=-1)) if vectorized else float(statistic(*samples))
    if _degenerate(samples):
        return Estimate(value, value, value)
    res = stats.bootstrap(samples, statistic, n_resamples=n_resamples, confidence_level=confidence,
                          method="percentile", vectorized=vectorized, paired=False, **_rng_kwargs(seed))
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    # percentile ends of a statistic that is constant under resampling may come back as nan
    return Estimate(value, value if np.isnan(low) else low, value if np.isnan(high) else high)


def aggregate_estimate(scores: np.ndarray | Sequence, aggregate: str = "iqm", confidence: float = CONFIDENCE,
                       n_resamples: int = N_RESAMPLES, seed: int = 0) -> Estimate:
    """``aggregate`` (``mean`` or ``iqm``) of a ``(runs, tasks)`` score matrix (or a vector of
    one task's run scores) with a stratified bootstrap CI over runs."""
    if aggregate not in AGGREGATES:
        raise ValueError(f"aggregate: expected one of {sorted(AGGREGATES)}, got {aggregate!r}")
    m = _matrix(scores)
    along = _ALONG[aggregate]

    def statistic(*cols: np.ndarray, axis: int = -1) -> np.ndarray:
        return along(np.concatenate(cols, axis=-1))
    return stratified_bootstrap([m[:, j] for j in range(m.shape[1])], statistic, confidence, n_resamples, seed,
                                vectorized=True)


def probability_of_improvement_point(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y): for each task the probability that a random run of X scores above a random
    run of Y (ties count one half, a Mann-Whitney U statistic over ``n_x * n_y`` pairs),
    averaged over tasks. ``x``: ``(n_x, tasks)``, ``y``: ``(n_y, tasks)``."""
    x, y = _matrix(x), _matrix(y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"probability of improvement: x has {x.shape[1]} tasks, y has {y.shape[1]}")
    per_task = []
    for j in range(x.shape[1]):
        diff = x[:, j][:, None] - y[:, j][None, :]
        per_task.append(float(np.mean((diff > 0) + 0.5 * (diff == 0))))
    return float(np.mean(per_task))


def probability_of_improvement(x: np.ndarray | Sequence, y: np.ndarray | Sequence, confidence: float = CONFIDENCE,
                               n_resamples: int = N_RESAMPLES, seed: int = 0) -> Estimate:
    """P(X > Y) (:func:`probability_of_improvement_point`) with a CI from resampling the runs
    of X and of Y independently within each task."""
    x, y = _matrix(x), _matrix(y)
    tasks = x.shape[1]
    if y.shape[1] != tasks:
        raise ValueError(f"probability of improvement: x has {tasks} tasks, y has {y.shape[1]}")
    samples = [x[:, j] for j in range(tasks)] + [y[:, j] for j in range(tasks)]

    def statistic(*cols: np.ndarray) -> float:
        return probability_of_improvement_point(np.column_stack(cols[:tasks]), np.column_stack(cols[tasks:]))
    return stratified_bootstrap(samples, statistic, confidence, n_resamples, seed)


def performance_profile(scores: np.ndarray | Sequence, taus: np.ndarray) -> np.ndarray:
    """Score distribution: for each threshold ``tau`` the fraction of all (run, task) scores
    strictly above it (Agarwal et al.'s run-score distribution)."""
    m = _matrix(scores).ravel()
    return np.array([float(np.mean(m > t)) for t in np.asarray(taus, dtype=float)])


def performance_profile_band(scores: np.ndarray | Sequence, taus: np.ndarray, confidence: float = CONFIDENCE,
                             n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise stratified-bootstrap percentile band ``(low, high)`` of
    :func:`performance_profile`, each of shape ``(len(taus),)``."""
    m = _matrix(scores)
    taus = np.asarray(taus, dtype=float)
    rng = np.random.default_rng(seed)
    n, tasks = m.shape
    curves = np.empty((n_resamples, len(taus)))
    for b in range(n_resamples):
        pick = rng.integers(0, n, size=(n, tasks))
        sample = np.take_along_axis(m, pick, axis=0)
        curves[b] = performance_profile(sample, taus)
    alpha = (1.0 - confidence) / 2.0
    return np.quantile(curves, alpha, axis=0), np.quantile(curves, 1.0 - alpha, axis=0)


__all__ = ["AGGREGATES", "CONFIDENCE", "Estimate", "N_RESAMPLES", "aggregate_estimate", "iqm", "mean",
           "performance_profile", "performance_profile_band", "probability_of_improvement",
           "probability_of_improvement_point", "stratified_bootstrap"]
