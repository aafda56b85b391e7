"""Action streams that try to break a shield: the policies of its tests and measurements,
batched over N robots (pure numpy). Each is called with the robots' poses (N, 3: x, y m,
yaw rad), the world direction (N, 2) from each robot towards the nearest point of its
layout's RNA boundary (the region grid's ``direction``; (0, 0) where unknown) and a
generator, and returns (N, action size) normalised actions in [-1, 1]; a head part, if
any, is uniform random."""

from __future__ import annotations

from typing import Callable

import numpy as np

from fovgym.angles import wrap_angle

Stream = Callable[[np.random.Generator, np.ndarray, np.ndarray, int], np.ndarray]
"""(rng, poses (N, 3), towards (N, 2), action size) -> actions (N, action size)."""


def _with_head(rng: np.random.Generator, base: np.ndarray, dims: int) -> np.ndarray:
    if dims == 2:
        return base
    return np.concatenate([base, rng.uniform(-1.0, 1.0, (len(base), dims - 2))], axis=1)


def uniform(rng: np.random.Generator, poses: np.ndarray, towards: np.ndarray, dims: int) -> np.ndarray:
    """Every action component uniform in [-1, 1], drawn afresh each step."""
    return rng.uniform(-1.0, 1.0, (len(poses), dims))


def forward(rng: np.random.Generator, poses: np.ndarray, towards: np.ndarray, dims: int) -> np.ndarray:
    """v uniform in [0.3, 1] (forward-biased), omega uniform in [-1, 1], each step."""
    n = len(poses)
    base = np.stack([rng.uniform(0.3, 1.0, n), rng.uniform(-1.0, 1.0, n)], axis=1)
    return _with_head(rng, base, dims)


def at_boundary(rng: np.random.Generator, poses: np.ndarray, towards: np.ndarray, dims: int) -> np.ndarray:
    """Full speed straight at the nearest region boundary point: v = 1 and the yaw rate that
    turns the heading onto that direction (proportional, saturated)."""
    aim = np.arctan2(towards[:, 1], towards[:, 0])
    error = np.where(np.any(towards != 0.0, axis=1), wrap_angle(aim - poses[:, 2]), 0.0)
    base = np.stack([np.ones(len(poses)), np.clip(3.0 * error, -1.0, 1.0)], axis=1)
    return _with_head(rng, base, dims)


STREAMS: dict[str, Stream] = {"uniform": uniform, "forward": forward, "at_boundary": at_boundary}
"""The streams by name."""
