"""Accuracy report: the paper's analytic RNA against the exact region, and the exact region
under the camera model, per scenario."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import shapely

from fovgym.core.timing import median_seconds
from fovgym.geometry.detection import VisibilityModel
from fovgym.geometry.rna import exact as exact_module
from fovgym.geometry.rna.analytic import analytic_rna
from fovgym.geometry.rna.exact import exact_rna
from fovgym.geometry.rna.hidden import hidden_region
from fovgym.geometry.scenario import Scenario


@dataclass
class RegionReport:
    """Areas in m^2, ratios in [0, 1], times in ms (all over the scenario's workspace).
    ``exact_cached_ms`` is a load from the on-disk cache (the in-process cache is faster).
    ``camera_rna`` is the exact RNA under the camera model (FovNav-v1: the FOV-only RNA
    united with where some point is undetectable), ``hidden_ms`` the time to compute that
    hidden region cold."""

    scenario: str
    exact_rna: float
    exact_rnh: float
    exact_rnv: float
    analytic_rna: float
    analytic_rnh: float
    analytic_rnv: float
    iou: float
    exact_covered: float
    coupling_area: float
    straight_in_exact_rna_m: float
    camera_rna: float
    straight_in_camera_rna_m: float
    hidden_ms: float
    analytic_ms: float
    exact_cold_s: float
    exact_cached_ms: float

    ROW_HEADER = ("| scenario | RNA exact | RNA analytic | RNH exact / analytic | RNV exact / analytic "
                  "| IoU | exact covered | coupling | RNA camera model | analytic ms | exact cold s | disk cache ms "
                  "| hidden region ms |\n"
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|")

    def row(self) -> str:
        return (f"| {self.scenario} | {self.exact_rna:.2f} | {self.analytic_rna:.2f} "
                f"| {self.exact_rnh:.2f} / {self.analytic_rnh:.2f} | {self.exact_rnv:.2f} / {self.analytic_rnv:.2f} "
                f"| {self.iou:.2f} | {self.exact_covered:.0%} | {self.coupling_area:.2f} | {self.camera_rna:.2f} "
                f"| {self.analytic_ms:.2f} | {self.exact_cold_s:.2f} | {self.exact_cached_ms:.2f} "
                f"| {self.hidden_ms:.0f} |")


def _median_ms(fn, repeats: int = 15) -> float:
    return 1000.0 * median_seconds(fn, repeats)


def compare_regions(scenario: Scenario, resolution: float = 0.05):
    """(report, exact region, analytic region, camera-model region) for one scenario; the
    exact region is computed cold (cache bypassed) once for the timing, then read back from
    the cache; likewise the hidden region of the camera model."""
    analytic = analytic_rna(scenario)
    analytic_ms = _median_ms(lambda: analytic_rna(scenario))
    start = time.perf_counter()
    exact = exact_rna(scenario, resolution=resolution, use_cache=False)
    cold = time.perf_counter() - start
    exact_rna(scenario, resolution=resolution)                # fills the cache

    def from_disk() -> None:
        exact_module._MEMORY.clear()                          # time the on-disk cache
        exact_rna(scenario, resolution=resolution)

    cached_ms = _median_ms(from_disk)
    start = time.perf_counter()
    hidden_region(scenario, use_cache=False)
    hidden_ms = 1000.0 * (time.perf_counter() - start)
    camera = exact_rna(scenario, resolution=resolution, model=VisibilityModel.CAMERA)
    ws = shapely.box(*scenario.workspace)
    a_rna = analytic.rna.intersection(ws)
    inter = a_rna.intersection(exact.rna).area
    union = a_rna.union(exact.rna).area
    line = shapely.LineString([scenario.start[:2], scenario.goal])
    report = RegionReport(
        scenario=scenario.name,
        exact_rna=exact.rna.area, exact_rnh=exact.rnh.area, exact_rnv=exact.rnv.area,
        analytic_rna=a_rna.area, analytic_rnh=analytic.rnh.intersection(ws).area,
        analytic_rnv=analytic.rnv.intersection(ws).area,
        iou=inter / union if union > 0 else 1.0,
        exact_covered=inter / exact.rna.area if exact.rna.area > 0 else 1.0,
        coupling_area=exact.rna.difference(exact.rnh.union(exact.rnv)).area,
        straight_in_exact_rna_m=line.intersection(exact.rna).length,
        camera_rna=camera.rna.area, straight_in_camera_rna_m=line.intersection(camera.rna).length,
        hidden_ms=hidden_ms, analytic_ms=analytic_ms, exact_cold_s=cold, exact_cached_ms=cached_ms)
    return report, exact, analytic, camera


def report_dict(report: RegionReport) -> dict:
    return asdict(report)
