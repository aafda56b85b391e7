"""Calibrate the camera model's detector limits against OpenCV's AprilTag detector.

In the PyBullet world (AprilTag 36h11 markers, :mod:`fovgym.sim.detector`), this script

1. sweeps the distance, the view angle, the image resolution and the tag size of one marker
   seen with nothing in the way, and the cover of the tag by a box edge, and records whether
   OpenCV decodes the tag (and its corner and pose errors): the detection-rate table and the
   figure;
2. records, on (frame, marker) pairs of random views, everything the camera model's verdict
   depends on and OpenCV's detection: calibration views of 40 FovNavRandom-v2 layouts (seeds
   ``[9032, i]``), held-out views of 40 others (``[9033, i]``) and of the shipped scenarios;
   each view a random position off the boxes with the head at the best view, perturbed by up
   to 0.3 rad in pan and 0.15 rad in tilt;
3. picks ``max_view_angle`` and ``min_marker_px`` of ``fovgym.geometry.detection.V2_DETECTION``:
   of the candidate pairs (50-89 deg, 0-60 px), the one whose verdict "every point of the
   marker detectable and in the image" agrees best with OpenCV on the calibration views among
   those under which OpenCV decodes at least ``--target`` (97%) of the markers the model calls
   detectable (the same rule on the sweep's views alone is reported beside);
4. measures the agreement with the pair picked on the held-out views and sorts the
   disagreements by cause.

Outputs (``--out``, default ``docs/``): ``detection_calibration.json`` (every number),
``detection_calibration_tables.md`` (the tables) and ``detection_calibration.png`` (the figure).

Run (needs the ``[vision]`` extra; about 5 minutes on 2 cores)::

    nice -n 10 python scripts/calibrate_detection.py
    python scripts/calibrate_detection.py --quick --out /tmp/cal     # a smaller sweep, for a try
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from fovgym.core.atomic_files import json_safe
from fovgym.envs.config import config_for
from fovgym.geometry.camera import in_image, project
from fovgym.geometry.detection import DetectionModel
from fovgym.geometry.scenario import Scenario, load_scenario, shipped_scenarios
from fovgym.geometry.visibility import best_view
from fovgym.layouts import draw_layout, layout_scenario
from fovgym.sim import World
from fovgym.sim.detector import (
    corner_errors,
    detect_markers,
    estimate_pose,
    pose_error,
    true_tag_pose,
)

ROOT = Path(__file__).resolve().parents[1]
OFF_GRID = 0.0137          # m: keeps the optical centre off the floor tiles' lines (a tiny-renderer stall)
SWEEP_CAMERA = {"h_fov": 1.0, "v_fov": 2 * math.atan(0.75 * math.tan(0.5)), "width": 1280, "height": 960,
                "mount_height": 0.4}
WIDTHS = (320, 640, 1280)
SIZES = (0.15, 0.4)
ANGLES_DEG = tuple(range(0, 90, 5))
CANDIDATE_ANGLES_DEG = tuple(range(50, 90, 1))
CANDIDATE_PX = tuple(float(v) for v in range(0, 61, 1))
PLATE_EDGE_PX = 12.0
"""A miss with the plate's outer edge this close to the image edge is put down to it: OpenCV
drops contours within 3 px of the border, and the lit quiet zone, darker than the white sky,
joins the tag's contour to the plate's edge there."""


def _one_marker(size: float, obstacles: list | None = None, points: int = 5) -> Scenario:
    return load_scenario({"name": "sweep", "camera": SWEEP_CAMERA,
                          "markers": [{"center": [0.0, 0.0, 0.4], "normal": [1.0, 0.0, 0.0], "size": size,
                                       "points": points}],
                          "obstacles": obstacles or [], "start": [14.0, 14.0, 0.0], "goal": [13.0, 14.0],
                          "workspace": [-1.0, -15.0, 15.0, 15.0]}, warn_infeasible=False)


def _look(world: World, centre_xy: np.ndarray, target: np.ndarray, rng: np.random.Generator,
          jitter: float) -> object:
    dx, dy = target[0] - centre_xy[0], target[1] - centre_xy[1]
    pan = math.atan2(dy, dx) + rng.uniform(-jitter, jitter)
    tilt = math.atan2(target[2] - 0.4, math.hypot(dx, dy)) + rng.uniform(-jitter, jitter) * 0.6
    return world.reset(float(centre_xy[0]), float(centre_xy[1]), pan, pan, tilt)


def _measure(world: World, scenario: Scenario, width: int, state) -> dict:
    """OpenCV's verdict on marker 0 of ``world`` in a ``width`` px render, with its errors."""
    camera = world.camera_at(width)
    marker = scenario.markers[0]
    t0 = time.perf_counter()
    image = world.render_camera(width)
    t1 = time.perf_counter()
    found = detect_markers(image, scenario)
    t2 = time.perf_counter()
    out = {"detected": 0 in found, "corner_px": None, "pose_cm": None, "pose_deg": None,
           "render_ms": 1000 * (t1 - t0), "detect_ms": 1000 * (t2 - t1)}
    if 0 in found:
        corners = found[0].corners
        out["corner_px"] = float(corner_errors(corners, marker, camera, state.centre, state.pan, state.tilt).max())
        dt, dr = pose_error(estimate_pose(corners, camera, marker.size),
                            true_tag_pose(marker, state.centre, state.pan, state.tilt))
        out["pose_cm"], out["pose_deg"] = 100 * dt, math.degrees(dr)
    return out


def _plate_inside(world: World, scenario: Scenario, width: int, state) -> bool:
    m = scenario.markers[0]
    u, w = m.axes()
    h = m.plate_half_side
    plate = np.array([m.center + h * (a * u + b * w) for a in (-1, 1) for b in (-1, 1)])
    uv = project(world.camera_at(width), plate, state.centre, state.pan, state.tilt)
    cam = world.camera_at(width)
    return bool(((uv[:, 0] >= 4) & (uv[:, 0] <= cam.width - 4) & (uv[:, 1] >= 4) & (uv[:, 1] <= cam.height - 4)).all())


def sweep_free(distances: np.ndarray, rng: np.random.Generator) -> list[dict]:
    """Distance x view angle x resolution x tag size, nothing in the way."""
    rows = []
    for size in SIZES:
        scenario = _one_marker(size)
        world = World(scenario, marker_style="apriltag")
        centre = scenario.markers[0].center
        for d in distances * size / 0.4:
            for angle in ANGLES_DEG:
                a = math.radians(angle + rng.uniform(-2.0, 2.0)) if angle else math.radians(rng.uniform(0, 2.0))
                xy = np.array([d * math.cos(a) + OFF_GRID, d * math.sin(a) + OFF_GRID])
                state = _look(world, xy, centre, rng, 0.05)
                dist = float(np.linalg.norm(state.centre - centre))
                view = math.acos(float((state.centre - centre) @ scenario.markers[0].normal) / dist)
                for width in WIDTHS:
                    if not _plate_inside(world, scenario, width, state):
                        continue
                    fx = world.camera_at(width).fx
                    rows.append({"size": size, "distance": dist, "angle_deg": math.degrees(view), "width": width,
                                 "apparent_px": fx * size * math.cos(view) / dist,
                                 **_measure(world, scenario, width, state)})
        world.close()
    return rows


def sweep_occlusion(rng: np.random.Generator, steps: int) -> list[dict]:
    """A box edge sliding across a 0.4 m tag seen from 2 m at 0, 30 and 60 degrees (640 px)."""
    rows = []
    size, d = 0.4, 2.0
    for angle in (0.0, 30.0, 60.0):
        a = math.radians(angle)
        cam_xy = np.array([d * math.cos(a) + OFF_GRID, d * math.sin(a) + OFF_GRID])
        sight = -cam_xy / np.linalg.norm(cam_xy)
        side = np.array([-sight[1], sight[0]])
        mid = cam_xy / 2
        # lateral position of the box edge on the mid plane: the tag spans about +-size/4 cos(a) there
        half_span = 0.25 * size * (1 + 2 * 0.15) * max(math.cos(a), 0.3)
        for e in np.linspace(-1.3 * half_span, 1.3 * half_span, steps):
            box_centre = mid + side * (e - 1.0)
            box = {"center": box_centre.tolist(), "size": [0.04, 2.0], "yaw": math.atan2(sight[1], sight[0]),
                   "height": 1.0}
            for points in (5,):
                scenario = _one_marker(size, [box], points)
                world = World(scenario, marker_style="apriltag")
                state = _look(world, cam_xy, scenario.markers[0].center, rng, 0.0)
                hidden = ~DetectionModel.from_scenario(scenario).unoccluded(state.centre[None])[0]
                counts = {}
                for pts in (4, 5, 9):
                    probe = _one_marker(size, [box], pts)
                    counts[pts] = int((~DetectionModel.from_scenario(probe).unoccluded(state.centre[None])[0]).sum())
                seg = world.segmentation(640)
                rows.append({"angle_deg": angle, "edge_m": float(e), "hidden_points_4": counts[4],
                             "hidden_points_5": counts[5], "hidden_points_9": counts[9],
                             "box_px": int((seg == world.obstacle_ids[0]).sum()),
                             "plate_px": int((seg == world.marker_ids[0]).sum()), "hidden_any": bool(hidden.any()),
                             **_measure(world, scenario, 640, state)})
                world.close()
    return rows


# ---------------------------------------------------------------------------- choosing the limits
def says(records: list[dict], angle_deg: float, px: float) -> np.ndarray:
    """The model's verdict "every point of the marker detectable and in the image" on each
    record, under max_view_angle ``angle_deg`` and min_marker_px ``px``."""
    free = np.array([r["in_image"] and r["unoccluded"] for r in records], dtype=bool)
    angle = np.array([r["max_angle_deg"] for r in records])
    apparent = np.array([r["apparent_px"] for r in records])
    return free & (angle <= angle_deg) & (apparent >= px)


def score(records: list[dict], angle_deg: float, px: float) -> tuple[float, float, int]:
    """(agreement, share of the model's detectable that OpenCV decodes, model's detectable count)."""
    verdict = says(records, angle_deg, px)
    hit = np.array([r["detected"] for r in records], dtype=bool)
    found = float(hit[verdict].mean()) if verdict.any() else float("nan")
    return float((verdict == hit).mean()), found, int(verdict.sum())


def choose_limits(records: list[dict], target: float) -> dict:
    """The candidate (max_view_angle, min_marker_px) agreeing best with OpenCV on ``records``
    among those under which OpenCV decodes at least ``target`` of the markers the model calls
    detectable (ties: the larger angle, then the smaller size limit)."""
    best = None
    for a in sorted(CANDIDATE_ANGLES_DEG, reverse=True):
        for p in CANDIDATE_PX:
            agree, found, count = score(records, a, p)
            if count and found >= target and (best is None or agree > best[2] + 1e-12):
                best = (a, p, agree, found)
    if best is None:
        raise RuntimeError(f"no candidate reaches a detection rate of {target} among the detectable")
    a, p, agree, found = best
    return {"max_view_angle_deg": a, "max_view_angle": round(math.radians(a), 4), "min_marker_px": p,
            "calibration_agreement": agree, "calibration_found": found, "target": target}


def rate_table(rows: list[dict], px_edges: list[float], angle_edges: list[float]) -> list[list]:
    """Detection rate (and count) per apparent-size bin (rows) and view-angle bin (columns)."""
    px = np.array([r["apparent_px"] for r in rows])
    angle = np.array([r["angle_deg"] for r in rows])
    hit = np.array([r["detected"] for r in rows])
    out = []
    for lo, hi in zip(px_edges[:-1], px_edges[1:]):
        line = []
        for alo, ahi in zip(angle_edges[:-1], angle_edges[1:]):
            sel = (px >= lo) & (px < hi) & (angle >= alo) & (angle < ahi)
            line.append([float(hit[sel].mean()) if sel.any() else None, int(sel.sum())])
        out.append(line)
    return out


# ---------------------------------------------------------------------------- agreement on held-out views
def _views(scenario: Scenario, rng: np.random.Generator, count: int) -> list[tuple[float, float, float, float, float]]:
    """(x, y, yaw, pan, tilt): positions in the workspace off the boxes, the head at the best
    view of every point, perturbed by up to 0.3 rad in pan and 0.15 rad in tilt."""
    xmin, ymin, xmax, ymax = scenario.workspace
    cam = scenario.camera
    out = []
    while len(out) < count:
        x, y = rng.uniform(xmin + 0.3, xmax - 0.3) + OFF_GRID, rng.uniform(ymin + 0.3, ymax - 0.3) + OFF_GRID
        if any(o.contains(np.array([x, y])) for o in scenario.obstacles):
            continue
        if any(float(np.hypot(*(m.center[:2] - (x, y)))) < 0.35 for m in scenario.markers):
            continue
        view = best_view(cam, scenario.feature_points(), np.array([[x, y, cam.mount_height]]))
        pan = float(view.pan[0]) + rng.uniform(-0.3, 0.3)
        tilt = float(np.clip(view.tilt[0] + rng.uniform(-0.15, 0.15), *cam.tilt_limits))
        out.append((x, y, pan + rng.uniform(-1.0, 1.0), pan, tilt))
    return out


def _plate_points(marker) -> np.ndarray:
    u, w = marker.axes()
    h = marker.plate_half_side
    return np.array([marker.center + h * (a * u + b * w) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b])


def _marker_record(scenario: Scenario, model: DetectionModel, plate_model: DetectionModel, k: int, state,
                   seen_uv: np.ndarray, found: dict) -> dict:
    """What decides marker k's verdict from ``state``, for any limits, and OpenCV's verdict."""
    m, cam, centre = scenario.markers[k], scenario.camera, state.centre
    cols = model.marker_of == k
    d = centre - model.points[cols]
    along = d @ m.normal
    dist = np.linalg.norm(d, axis=1)
    angles = np.degrees(np.arccos(np.clip(along / dist, -1, 1)))
    dc = centre - m.center
    apparent = cam.fx * m.size * float(dc @ m.normal) / float(dc @ dc)
    plate_cols = plate_model.marker_of == k
    plate_uv = project(cam, plate_model.points[plate_cols], centre, state.pan, state.tilt)
    centre_uv = project(cam, m.center[None], centre, state.pan, state.tilt)
    return {"scenario": scenario.name, "marker": k, "detected": k in found,
            "in_image": bool(seen_uv[cols].all()),
            "unoccluded": bool(model.unoccluded(centre[None])[0, cols].all()),
            "max_angle_deg": float(angles.max()) if (along > 0).all() else 180.0, "apparent_px": apparent,
            "quiet_in_image": bool(in_image(cam, plate_uv).all()),
            "quiet_unoccluded": bool(plate_model.unoccluded(centre[None])[0, plate_cols].all()),
            "centre_in_image": bool(in_image(cam, centre_uv).all()), "width": cam.width,
            "plate_margin_px": _edge_margin(cam, plate_uv)}


def _edge_margin(cam, uv: np.ndarray) -> float:
    """Smallest distance of the points ``uv`` (K, 2) to the image edges, px (negative outside)."""
    return float(np.min([uv[:, 0], cam.width - uv[:, 0], uv[:, 1], cam.height - uv[:, 1]]))


def pair_records(scenarios: list[Scenario], views_each: int, rng: np.random.Generator) -> tuple[list[dict], dict]:
    """One record per (frame, marker) of ``views_each`` random views of each scenario, and the
    render and detection times (ms per frame)."""
    records: list[dict] = []
    render_s = detect_s = 0.0
    frames = 0
    for scenario in scenarios:
        model = DetectionModel.from_scenario(scenario)
        plate = replace(scenario, markers=tuple(replace(m, points=_plate_points(m)) for m in scenario.markers))
        plate_model = DetectionModel.from_scenario(plate)
        world = World(scenario, marker_style="apriltag")
        for x, y, yaw, pan, tilt in _views(scenario, rng, views_each):
            state = world.reset(x, y, yaw, pan, tilt)
            t0 = time.perf_counter()
            image = world.render_camera(scenario.camera.width, scenario.camera.height)
            t1 = time.perf_counter()
            found = detect_markers(image, scenario)
            detect_s += time.perf_counter() - t1
            render_s += t1 - t0
            frames += 1
            uv_in = in_image(scenario.camera, project(scenario.camera, model.points, state.centre, state.pan,
                                                      state.tilt))
            records += [_marker_record(scenario, model, plate_model, k, state, uv_in, found)
                        for k in range(len(scenario.markers))]
        world.close()
    return records, {"frames": frames, "render_ms_per_frame": 1000 * render_s / max(frames, 1),
                     "detect_ms_per_frame": 1000 * detect_s / max(frames, 1)}


def _cause(r: dict, model_says: bool, limits: dict) -> str:
    """Why the model's verdict on a record differs from OpenCV's."""
    a, p = limits["max_view_angle_deg"], limits["min_marker_px"]
    if model_says:
        if not r["quiet_in_image"]:
            return "missed: quiet zone cut by the image edge"
        if r.get("plate_margin_px", np.inf) < PLATE_EDGE_PX:
            return f"missed: plate within {PLATE_EDGE_PX:g} px of the image edge"
        if not r["quiet_unoccluded"]:
            return "missed: quiet zone hidden by a box or plate"
        if r["apparent_px"] < 1.5 * p or r["max_angle_deg"] > a - 5:
            return "missed: near the size or angle limit"
        return "missed: other"
    if not r["unoccluded"]:
        return "extra: a point hidden in the model (a grazing box or plate)"
    if not r["in_image"]:
        return "extra: a point just outside the image"
    if r["max_angle_deg"] > a:
        return "extra: decoded beyond max_view_angle"
    return "extra: decoded below min_marker_px"


def agreement(records: list[dict], limits: dict, cost: dict) -> dict:
    """The model's verdict under ``limits`` against OpenCV's detection on ``records``."""
    verdict = says(records, limits["max_view_angle_deg"], limits["min_marker_px"])
    hit = np.array([r["detected"] for r in records], dtype=bool)
    fov = np.array([r["centre_in_image"] for r in records], dtype=bool)
    causes: dict[str, int] = {}
    for r, v, h in zip(records, verdict, hit):
        if v != h:
            cause = _cause(r, bool(v), limits)
            causes[cause] = causes.get(cause, 0) + 1
    return {"pairs": len(records), "model_detectable": int(verdict.sum()), "detected": int(hit.sum()),
            "agreement": float((verdict == hit).mean()),
            "found_of_detectable": float(hit[verdict].mean()) if verdict.any() else float("nan"),
            "pairs_centre_in_image": int(fov.sum()),
            "agreement_centre_in_image": float((verdict == hit)[fov].mean()) if fov.any() else float("nan"),
            "disagreements": dict(sorted(causes.items())), **cost}


# ---------------------------------------------------------------------------- outputs
PX_EDGES = [0, 8, 12, 16, 20, 25, 30, 40, 60, 100, 200, 2000]
ANGLE_EDGES = [0, 30, 50, 60, 65, 70, 75, 80, 85, 90]


def _occlusion_summary(rows: list[dict]) -> list[dict]:
    out = []
    for angle in sorted({r["angle_deg"] for r in rows}):
        sel = [r for r in rows if r["angle_deg"] == angle]
        full = max(r["plate_px"] for r in sel)
        for r in sel:
            r["plate_hidden"] = 1.0 - r["plate_px"] / full
        out.append({"angle_deg": angle,
                    "detected_with_no_point_hidden": sum(r["detected"] for r in sel if not r["hidden_any"]),
                    "no_point_hidden": sum(not r["hidden_any"] for r in sel),
                    "detected_with_a_point_hidden": sum(r["detected"] for r in sel if r["hidden_any"]),
                    "a_point_hidden": sum(r["hidden_any"] for r in sel),
                    "largest_hidden_share_detected": max([r["plate_hidden"] for r in sel if r["detected"]],
                                                         default=None)})
    return out


def _timing(rows: list[dict]) -> dict:
    return {str(w): {"render_ms": float(np.median([r["render_ms"] for r in rows if r["width"] == w])),
                     "detect_ms": float(np.median([r["detect_ms"] for r in rows if r["width"] == w]))}
            for w in WIDTHS}


def figure(free: list[dict], occl: list[dict], limits: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    px = np.array([r["apparent_px"] for r in free])
    ang = np.array([r["angle_deg"] for r in free])
    hit = np.array([r["detected"] for r in free], dtype=float)
    centres = np.sqrt(np.array(PX_EDGES[:-1], float).clip(4) * np.array(PX_EDGES[1:], float))
    for lo, hi in ((0, 50), (50, 70), (70, 80), (80, 90)):
        rate = [hit[(px >= a) & (px < b) & (ang >= lo) & (ang < hi)].mean()
                if ((px >= a) & (px < b) & (ang >= lo) & (ang < hi)).any() else np.nan
                for a, b in zip(PX_EDGES[:-1], PX_EDGES[1:])]
        axes[0].semilogx(centres, rate, "o-", label=f"view angle {lo}-{hi} deg")
    axes[0].axvline(limits["min_marker_px"], color="k", ls="--", label=f"min_marker_px = {limits['min_marker_px']:g}")
    axes[0].set(xlabel="apparent size fx s cos(angle) / d, px", ylabel="OpenCV detection rate",
                title="(a) size: distance x resolution x tag size")
    axes[0].legend(fontsize=8)
    big = px >= max(limits["min_marker_px"], 1.0)
    for width, style in zip(WIDTHS, ("o-", "s-", "^-")):
        w = np.array([r["width"] for r in free]) == width
        rate = [hit[big & w & (ang >= a) & (ang < a + 5)].mean() if (big & w & (ang >= a) & (ang < a + 5)).any()
                else np.nan for a in range(0, 90, 5)]
        axes[1].plot(np.arange(0, 90, 5) + 2.5, rate, style, label=f"{width} px wide")
    axes[1].axvline(limits["max_view_angle_deg"], color="k", ls="--",
                    label=f"max_view_angle = {limits['max_view_angle_deg']} deg")
    axes[1].set(xlabel="view angle, deg", ylabel="OpenCV detection rate",
                title=f"(b) angle, apparent size >= {limits['min_marker_px']:g} px")
    axes[1].legend(fontsize=8)
    for angle, marker in zip((0.0, 30.0, 60.0), ("o", "s", "^")):
        sel = [r for r in occl if r["angle_deg"] == angle]
        x = [r["plate_hidden"] for r in sel]
        axes[2].plot(x, [r["detected"] + 0.02 * angle / 30 for r in sel], marker + "-", label=f"OpenCV, {angle:g} deg")
        axes[2].plot(x, [(not r["hidden_any"]) - 0.02 - 0.02 * angle / 30 for r in sel], marker + ":", alpha=0.6,
                     label=f"model (5 points), {angle:g} deg")
    axes[2].set(xlabel="share of the plate (tag + quiet zone) hidden by the box", ylabel="detected (1) / not (0)",
                title="(c) a box edge across a 0.4 m tag at 2 m, 640 px")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(result: dict) -> str:
    lim = result["limits"]
    sw = result["sweep_choice"]
    lines = ["# Detection calibration: the tables", "",
             "Made by `" + result["command"] + "` (`scripts/calibrate_detection.py`; every number is in "
             "`docs/detection_calibration.json`); what it means: [Detection](detection.md).", "",
             f"Picked: `max_view_angle` = {lim['max_view_angle']} rad ({lim['max_view_angle_deg']} deg), "
             f"`min_marker_px` = {lim['min_marker_px']:g} px: on the calibration views the best agreement "
             f"({100 * lim['calibration_agreement']:.1f}%) among the limits under which OpenCV decodes at least "
             f"{100 * lim['target']:.0f}% of the markers the model calls detectable "
             f"({100 * lim['calibration_found']:.1f}%). On the sweep's views alone the same rule picks "
             f"{sw['max_view_angle_deg']} deg and {sw['min_marker_px']:g} px.",
             "", "OpenCV's detection rate (views in the sweep) by apparent size (rows, px) and view angle "
             "(columns, deg):", ""]
    head = [f"{a}-{b}" for a, b in zip(ANGLE_EDGES[:-1], ANGLE_EDGES[1:])]
    lines += ["| px \\ deg | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for (lo, hi), line in zip(zip(PX_EDGES[:-1], PX_EDGES[1:]), result["rate_table"]):
        cells = [("" if r is None else f"{100 * r:.0f}% ({n})") for r, n in line]
        lines.append(f"| {lo}-{hi} | " + " | ".join(cells) + " |")
    lines += ["", "A box edge across the tag (0.4 m tag, 2 m, 640 px):", "",
              "| view angle | detected, no feature point hidden | detected, a point hidden | largest share of the "
              "plate hidden while detected |", "|---|---|---|---|"]
    for o in result["occlusion"]:
        share = "" if o["largest_hidden_share_detected"] is None else f"{100 * o['largest_hidden_share_detected']:.0f}%"
        lines.append(f"| {o['angle_deg']:g} deg | {o['detected_with_no_point_hidden']} of {o['no_point_hidden']} | "
                     f"{o['detected_with_a_point_hidden']} of {o['a_point_hidden']} | {share} |")
    lines += ["", "Agreement of the model (the picked limits) with OpenCV on held-out views:", "",
              "| views | frames | (frame, marker) pairs | model: detectable | agreement | agreement, marker centre "
              "in the image | detector finds of the detectable | render ms/frame |", "|---" * 8 + "|"]
    for name, a in result["agreement"].items():
        lines.append(f"| {name} | {a['frames']} | {a['pairs']} | {a['model_detectable']} | {100 * a['agreement']:.1f}% "
                     f"| {100 * a['agreement_centre_in_image']:.1f}% ({a['pairs_centre_in_image']} pairs) "
                     f"| {100 * a['found_of_detectable']:.1f}% | {a['render_ms_per_frame']:.0f} |")
    lines += ["", "Disagreements by cause:", "", "| views | cause | pairs |", "|---|---|---|"]
    for name, a in result["agreement"].items():
        for cause, n in a["disagreements"].items():
            lines.append(f"| {name} | {cause} | {n} |")
    lines += ["", "Cost per frame (median over the sweep): "
              + ", ".join(f"{w} px wide: render {t['render_ms']:.0f} ms, detect {t['detect_ms']:.1f} ms"
                          for w, t in result["timing"].items()) + "."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    parser.add_argument("--target", type=float, default=0.97,
                        help="least share of the model's detectable markers OpenCV must decode (calibration views)")
    parser.add_argument("--layouts", type=int, default=40, help="v2 layouts, calibration and held out each")
    parser.add_argument("--views", type=int, default=8, help="views per layout (3x per shipped scenario)")
    parser.add_argument("--quick", action="store_true", help="a small sweep and few views (a try, not the docs)")
    parser.add_argument("--seed", type=int, default=32)
    parser.add_argument("--from-json", action="store_true",
                        help="only redraw the Markdown and the figure from OUT/detection_calibration.json")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    if args.from_json:
        result = json.loads((args.out / "detection_calibration.json").read_text())
        (args.out / "detection_calibration_tables.md").write_text(markdown(result))
        figure(result["sweep"], result["occlusion_sweep"], result["limits"], args.out / "detection_calibration.png")
        return 0
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    free = sweep_free(np.geomspace(0.6, 14.0, 6 if args.quick else 14), rng)
    occl = sweep_occlusion(rng, 7 if args.quick else 17)
    settings = config_for("fovgym/FovNavRandom-v2").layout
    n, views = (4, 2) if args.quick else (args.layouts, args.views)
    calibration, cal_cost = pair_records([layout_scenario(settings, draw_layout(np.random.default_rng([9032, i]),
                                                                                settings)) for i in range(n)],
                                         views, rng)
    held_out, held_cost = pair_records([layout_scenario(settings, draw_layout(np.random.default_rng([9033, i]),
                                                                             settings)) for i in range(n)], views, rng)
    shipped, shipped_cost = pair_records([load_scenario(name, warn_infeasible=False) for name in shipped_scenarios()],
                                         3 * views, rng)
    limits = choose_limits(calibration, args.target)
    sweep_as_records = [{"in_image": True, "unoccluded": True, "max_angle_deg": r["angle_deg"],
                         "apparent_px": r["apparent_px"], "detected": r["detected"]} for r in free]
    result = {"command": "nice -n 10 python scripts/calibrate_detection.py", "limits": limits,
              "sweep_choice": choose_limits(sweep_as_records, args.target),
              "rate_table": rate_table(free, PX_EDGES, ANGLE_EDGES), "px_edges": PX_EDGES, "angle_edges": ANGLE_EDGES,
              "occlusion": _occlusion_summary(occl), "timing": _timing(free),
              "agreement": {"calibration: random v2 layouts": agreement(calibration, limits, cal_cost),
                            "held out: random v2 layouts": agreement(held_out, limits, held_cost),
                            "held out: shipped scenarios": agreement(shipped, limits, shipped_cost)},
              "sweep": free, "occlusion_sweep": occl, "records": {"calibration": calibration, "held_out": held_out,
                                                                   "shipped": shipped}}
    result["wall_time_s"] = round(time.perf_counter() - t0, 1)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "detection_calibration.json").write_text(json.dumps(json_safe(result, digits=4)) + "\n")
    (args.out / "detection_calibration_tables.md").write_text(markdown(result))
    figure(free, occl, limits, args.out / "detection_calibration.png")
    print(markdown(result))
    print(f"wrote {args.out}/detection_calibration{{.json,_tables.md,.png}} in {result['wall_time_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
