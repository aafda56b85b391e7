"""How well one region holds another: areas in front of the markers.

The paper's (Ma et al.) regions are one-sided (they lie on the side the markers face),
while the exact region also marks the ground behind the markers, where the pinhole
geometry sees the points through the plates. Comparisons are made "in front of the
markers": the workspace minus the ground half-plane behind each marker whose normal is
closer to horizontal than to vertical (the same half-planes the RNA planner keeps out
of, ``fovgym.planners.agents.behind_marker``), each bounded by the vertical plane
through the marker's centre across its horizontal normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from fovgym.geometry.rna.region import RNARegion
from fovgym.geometry.scenario import Scenario, check_scenario


def front_of_markers(scenario: Scenario) -> shapely.Geometry:
    """The workspace minus the half-planes behind its (near-vertical) markers, world x, y, m."""
    check_scenario(scenario)
    xmin, ymin, xmax, ymax = scenario.workspace
    front = shapely.box(xmin, ymin, xmax, ymax)
    reach = 4.0 * math.hypot(xmax - xmin, ymax - ymin)
    for marker in scenario.markers:
        normal = np.asarray(marker.normal, dtype=np.float64)
        n_xy = normal[:2] / np.linalg.norm(normal)
        if np.linalg.norm(n_xy) < math.sqrt(0.5):
            continue
        n_xy = n_xy / np.linalg.norm(n_xy)
        side = np.array([-n_xy[1], n_xy[0]])
        c = np.asarray(marker.center[:2], dtype=np.float64)
        behind = shapely.Polygon([c + reach * side, c - reach * side, c - reach * side - reach * n_xy,
                                  c + reach * side - reach * n_xy])
        front = shapely.difference(front, behind)
    return front


@dataclass(frozen=True)
class Fidelity:
    """Areas (m^2) in front of the markers: ``exact`` the exact RNA, ``candidate`` the
    region tested, ``missed`` the part of the exact RNA outside it; ``coverage`` =
    1 - missed / exact (1 when the exact RNA is empty) and ``ratio`` = candidate / exact
    (inf when the exact RNA is empty and the candidate is not)."""

    exact: float
    candidate: float
    missed: float

    @property
    def coverage(self) -> float:
        return 1.0 - self.missed / self.exact if self.exact > 0 else 1.0

    @property
    def ratio(self) -> float:
        if self.exact > 0:
            return self.candidate / self.exact
        return 1.0 if self.candidate <= 0 else math.inf


def fidelity(candidate: RNARegion, exact: RNARegion, scenario: Scenario,
             front: shapely.Geometry | None = None) -> Fidelity:
    """How much of ``exact``'s RNA ``candidate``'s RNA holds, in front of the markers."""
    for name, region in (("candidate", candidate), ("exact", exact)):
        if not isinstance(region, RNARegion):
            raise ValueError(f"{name}: expected an RNARegion, got {type(region).__name__}")
    front = front_of_markers(scenario) if front is None else front
    ex = shapely.intersection(exact.rna, front)
    cand = shapely.intersection(candidate.rna, front)
    return Fidelity(exact=float(ex.area), candidate=float(cand.area),
                    missed=float(shapely.difference(ex, candidate.rna).area))
