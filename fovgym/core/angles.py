"""The one angle wrap of fovgym (pure Python/numpy)."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle, out: np.ndarray | None = None):
    """``angle`` wrapped to (-pi, pi], rad: a float for a number, an array (elementwise,
    into ``out`` when given, which may be ``angle`` itself) for an array or ``out``."""
    if out is None and not isinstance(angle, np.ndarray):
        return math.pi - (math.pi - angle) % TWO_PI
    out = np.subtract(math.pi, angle, out=out)
    np.mod(out, TWO_PI, out=out)
    np.subtract(math.pi, out, out=out)
    return out
