"""The best view by brute force: a dense pan/tilt grid over the whole circle of pans and the
tilt limits, then repeated local zooms around the best grid poses. It is the reference that
:func:`fovgym.geometry.visibility.best_view` is tested against (tests/geometry/test_visibility.py:
within 0.5 px) and timed against (``fovgym bench geometry``)."""

from __future__ import annotations

import math

import numpy as np

from fovgym.geometry.camera import CameraConfig, margins, project

GRID_PANS = 361
GRID_TILTS = 121
_STARTS = 6                     # best grid poses zoomed into
_ZOOMS = 9                      # 31 x 31 poses each, the window a quarter of the last one


def brute_force_margin(cam: CameraConfig, points: np.ndarray, centre: np.ndarray) -> float:
    """Best smallest margin (px) of ``points`` (N, 3, world m) seen from ``centre`` (3,), over
    a 361 x 121 grid of pans (whole circle) and tilts (the limits) and 9 zooms around each of
    the 6 best grid poses (about 96k poses)."""

    def evaluate(pan: np.ndarray, tilt: np.ndarray) -> np.ndarray:
        centres = np.repeat(centre[None], pan.size, axis=0)
        return margins(cam, project(cam, points, centres, pan.ravel(), tilt.ravel())).smallest()

    lo, hi = cam.tilt_limits
    pans, tilts = np.meshgrid(np.linspace(-math.pi, math.pi, GRID_PANS), np.linspace(lo, hi, GRID_TILTS))
    values = evaluate(pans.ravel(), tilts.ravel())
    best = float(values.max())
    for k in np.argsort(values)[-_STARTS:]:
        pan0, tilt0 = pans.ravel()[k], tilts.ravel()[k]
        half_pan, half_tilt = 2 * math.pi / (GRID_PANS - 1), max((hi - lo) / (GRID_TILTS - 1), 1e-4)
        for _ in range(_ZOOMS):
            p, t = np.meshgrid(np.linspace(pan0 - half_pan, pan0 + half_pan, 31),
                               np.clip(np.linspace(tilt0 - half_tilt, tilt0 + half_tilt, 31), lo, hi))
            v = evaluate(p.ravel(), t.ravel())
            j = int(np.argmax(v))
            pan0, tilt0 = p.ravel()[j], t.ravel()[j]
            best = max(best, float(v[j]))
            half_pan, half_tilt = half_pan / 4, half_tilt / 4
    return best
