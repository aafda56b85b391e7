"""The one angle wrap of fovgym (pure Python/numpy)."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """``angle`` wrapped to (-pi, pi], rad: a float for a number, an array for an array."""
    if isinstance(angle, np.ndarray):
        return np.pi - np.mod(np.pi - angle, TWO_PI)
    return math.pi - (math.pi - angle) % TWO_PI
