"""Filled contours of a grid as shapely polygons (contourpy), shared by the exact and the
conservative region."""

from __future__ import annotations

import contourpy
import numpy as np
import shapely


def filled_polygons(xs: np.ndarray, ys: np.ndarray, values: np.ndarray, lower: float, upper: float) -> list:
    """Polygons (with holes) where ``lower <= values <= upper`` on the grid ``values[j, i]`` at
    nodes (xs[i], ys[j]), m; rings with fewer than 4 points are dropped."""
    gen = contourpy.contour_generator(xs, ys, values, name="serial", fill_type=contourpy.FillType.OuterOffset)
    points_list, offsets_list = gen.filled(lower, upper)
    polygons = []
    for pts, offsets in zip(points_list, offsets_list):
        rings = [pts[offsets[k]:offsets[k + 1]] for k in range(len(offsets) - 1)]
        rings = [r for r in rings if len(r) >= 4]
        if rings:
            polygons.append(shapely.Polygon(rings[0], rings[1:]))
    return polygons
