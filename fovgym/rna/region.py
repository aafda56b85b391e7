"""RNARegion: the ground-plane regions RNA, RNH and RNV and fast queries on them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry


@dataclass
class RNARegion:
    """Regions on the ground plane (world x, y in m) where the camera cannot keep all
    feature points in view: ``rnh`` (horizontal constraint), ``rnv`` (vertical) and ``rna``
    (both together). ``method`` says how they were built ("analytic" or "exact")."""

    rna: BaseGeometry
    rnh: BaseGeometry
    rnv: BaseGeometry
    workspace: tuple[float, float, float, float]
    method: str
    timings: dict[str, float] = field(default_factory=dict)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """(K, 2) world points, m -> (K,) bool: inside RNA."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return shapely.contains_xy(self.rna, xy[:, 0], xy[:, 1])

    def signed_distance(self, xy: np.ndarray) -> np.ndarray:
        """(K, 2) world points -> (K,) distance to the RNA boundary, m, negative inside."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if self.rna.is_empty:
            return np.full(len(xy), np.inf)
        pts = shapely.points(xy)
        d = shapely.distance(self.rna.boundary, pts)
        return np.where(self.contains(xy), -d, d)
