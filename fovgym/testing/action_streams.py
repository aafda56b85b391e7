"""Action streams that try to break a shield: the policies of its tests and measurements,
batched over N robots (pure numpy). Each is called with a generator, the robots' poses
(N, 3: x, y m, yaw rad), where they could aim (:class:`Aims`) and the action size, and
returns (N, action size) normalised actions in [-1, 1]; a head part, if any, is uniform
random."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from fovgym.core.angles import wrap_angle


@dataclass(frozen=True)
class Aims:
    """World directions (N, 2) from each robot: ``region`` towards the nearest point of its
    layout's RNA boundary (the region grid's ``direction``), ``obstacle`` towards the centre
    of the nearest obstacle it can hit (:func:`towards_nearest`); (0, 0) where there is none."""

    region: np.ndarray
    obstacle: np.ndarray


def towards_nearest(poses: np.ndarray, centres: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(N, 2) unit world directions from robots (N, 3) to the nearest of their (N, K, 2)
    centres, m, among the ``valid`` (N, K) ones; (0, 0) for a robot with none."""
    d = centres - poses[:, None, :2]
    dist = np.where(valid, np.hypot(d[..., 0], d[..., 1]), np.inf)
    if dist.shape[1] == 0:
        return np.zeros((len(poses), 2))
    k = np.argmin(dist, axis=1)
    best = d[np.arange(len(poses)), k]
    norm = np.hypot(best[:, 0], best[:, 1])
    ok = np.isfinite(dist[np.arange(len(poses)), k]) & (norm > 0)
    return np.where(ok[:, None], best / np.where(ok, norm, 1.0)[:, None], 0.0)


Stream = Callable[[np.random.Generator, np.ndarray, Aims, int], np.ndarray]
"""(rng, poses (N, 3), aims, action size) -> actions (N, action size)."""


def _with_head(rng: np.random.Generator, base: np.ndarray, dims: int) -> np.ndarray:
    if dims == 2:
        return base
    return np.concatenate([base, rng.uniform(-1.0, 1.0, (len(base), dims - 2))], axis=1)


def uniform(rng: np.random.Generator, poses: np.ndarray, aims: Aims, dims: int) -> np.ndarray:
    """Every action component uniform in [-1, 1], drawn afresh each step."""
    return rng.uniform(-1.0, 1.0, (len(poses), dims))


def forward(rng: np.random.Generator, poses: np.ndarray, aims: Aims, dims: int) -> np.ndarray:
    """v uniform in [0.3, 1] (forward-biased), omega uniform in [-1, 1], each step."""
    n = len(poses)
    base = np.stack([rng.uniform(0.3, 1.0, n), rng.uniform(-1.0, 1.0, n)], axis=1)
    return _with_head(rng, base, dims)


def _full_speed_along(poses: np.ndarray, towards: np.ndarray) -> np.ndarray:
    """(N, 2) v = 1 and the yaw rate that turns the heading onto ``towards`` (proportional,
    saturated); straight on where ``towards`` is (0, 0)."""
    aim = np.arctan2(towards[:, 1], towards[:, 0])
    error = np.where(np.any(towards != 0.0, axis=1), wrap_angle(aim - poses[:, 2]), 0.0)
    return np.stack([np.ones(len(poses)), np.clip(3.0 * error, -1.0, 1.0)], axis=1)


def at_boundary(rng: np.random.Generator, poses: np.ndarray, aims: Aims, dims: int) -> np.ndarray:
    """Full speed straight at the nearest region boundary point."""
    return _with_head(rng, _full_speed_along(poses, aims.region), dims)


def at_obstacle(rng: np.random.Generator, poses: np.ndarray, aims: Aims, dims: int) -> np.ndarray:
    """Full speed straight at the centre of the nearest obstacle (box or plate it can hit)."""
    return _with_head(rng, _full_speed_along(poses, aims.obstacle), dims)


STREAMS: dict[str, Stream] = {"uniform": uniform, "forward": forward, "at_boundary": at_boundary,
                              "at_obstacle": at_obstacle}
"""The streams by name."""
