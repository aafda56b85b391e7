"""Pose quality along the planners' paths: OpenCV's PnP pose error against the pixel margin,
the distance and the view angle, on the shipped scenarios.

Runs the RNA planner and the straight line (there are no v2 policies yet; the shipped PPO
policies are v0/v1 ones, whose marker images carry no tag) in ``fovgym/FovNav-v2`` on every
shipped scenario, with :class:`fovgym.rl.detector_view.DetectorView` rendering the camera
image and running OpenCV at every step. For every (step, marker) it records whether OpenCV
decodes the tag, the pose error of ``solvePnP(SOLVEPNP_IPPE_SQUARE)`` against the marker's
true pose in the camera frame (cm, degrees), the smallest pixel margin of the marker's
feature points, its distance and view angle, the env's verdict and the camera model's under
``V2_DETECTION`` (so the same frames also measure the agreement on the shipped scenarios).

Outputs (``--out``, default ``docs/``): ``detection_pose.json``, ``detection_pose_tables.md`` and
``detection_pose.png``.

Run (needs the ``[vision]`` extra; about 5 minutes on 2 cores)::

    nice -n 10 python scripts/detection_pose.py
    python scripts/detection_pose.py --seeds 10000 --scenario paper_sim --out /tmp/pose    # a try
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

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401  (registers the ids)
from fovgym.core.atomic_files import json_safe
from fovgym.geometry.camera import in_image, project
from fovgym.geometry.detection import V2_DETECTION, DetectionModel
from fovgym.geometry.scenario import shipped_scenarios
from fovgym.rl.detector_view import DetectorView
from fovgym.rl.policy_specs import parse_policy

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ("rna_planner", "straight")
MARGIN_EDGES = [0, 10, 25, 50, 100, 200, 400, 10000]
DISTANCE_EDGES = [0, 1, 2, 3, 4, 6, 10]
ANGLE_EDGES = [0, 20, 40, 60, 70, 80, 90]
BOUND_CM, BOUND_DEG = 10.0, 5.0
"""A pose is "good" within 10 cm and 5 degrees (reported as a share of the decoded markers)."""


def _step_rows(env, info, label: str, name: str, seed: int, step: int) -> list[dict]:
    u = env.unwrapped
    sc, state = u.scenario, u.world.state()
    cam = sc.camera
    model = DetectionModel.from_scenario(replace(sc, detection=V2_DETECTION))
    uv = project(cam, model.points, state.centre, state.pan, state.tilt)
    seen = model.detectable(state.centre[None])[0] & in_image(cam, uv)
    counts = [len(m.feature_points()) for m in sc.markers]
    bounds = np.cumsum([0] + counts)
    rows = []
    for k, m in enumerate(sc.markers):
        a, b = bounds[k], bounds[k + 1]
        pts = uv[a:b]
        margin = float(np.min([pts[:, 0], cam.width - pts[:, 0], pts[:, 1], cam.height - pts[:, 1]]))
        u_axis, w_axis = m.axes()
        h = m.plate_half_side
        plate = np.array([m.center + h * (i * u_axis + j * w_axis) for i in (-1, 0, 1) for j in (-1, 0, 1) if i or j])
        puv = project(cam, plate, state.centre, state.pan, state.tilt)
        plate_margin = float(np.min([puv[:, 0], cam.width - puv[:, 0], puv[:, 1], cam.height - puv[:, 1]]))
        d = state.centre - m.center
        dist = float(np.linalg.norm(d))
        rows.append({"policy": label, "scenario": name, "seed": seed, "step": step, "marker": k,
                     "detected": bool(info["detected"][k]), "pose_cm": float(info["pose_error"][k, 0]),
                     "pose_deg": float(info["pose_error"][k, 1]), "margin_px": margin, "distance_m": dist,
                     "angle_deg": math.degrees(math.acos(float(np.clip(d @ m.normal / dist, -1, 1)))),
                     "env_in_view": bool(np.asarray(info["env_visible"])[a:b].all()),
                     "env_all_in_view": float(info["env_cost"]) == 0.0,
                     "model_v2": bool(seen[a:b].all()), "plate_margin_px": plate_margin,
                     "apparent_px": cam.fx * m.size * float(d @ m.normal) / dist ** 2})
    return rows


def episodes(scenarios: list[str], seeds: list[int]) -> tuple[list[dict], list[dict], float]:
    """Per-(step, marker) rows, per-episode rows and the seconds per step."""
    rows, eps = [], []
    steps_total, t0 = 0, time.perf_counter()
    for name in scenarios:
        env = DetectorView(gym.make("fovgym/FovNav-v2", scenario=name))
        for label in POLICIES:
            policy = parse_policy(label).build(env)
            for seed in seeds:
                obs, info = env.reset(seed=seed)
                policy.reset()
                rows += _step_rows(env, info, label, name, seed, 0)
                step, done, success = 0, False, False
                while not done:
                    obs, _, terminated, truncated, info = env.step(policy.act(obs))
                    step += 1
                    rows += _step_rows(env, info, label, name, seed, step)
                    done, success = terminated or truncated, bool(info.get("is_success", False))
                eps.append({"policy": label, "scenario": name, "seed": seed, "steps": step, "success": success})
                steps_total += step + 1
        env.close()
    return rows, eps, (time.perf_counter() - t0) / max(steps_total, 1)


def _stats(sel: list[dict]) -> dict:
    dec = [r for r in sel if r["detected"]]
    cm = np.array([r["pose_cm"] for r in dec])
    deg = np.array([r["pose_deg"] for r in dec])
    if not len(dec):
        return {"n": len(sel), "decoded": 0}
    return {"n": len(sel), "decoded": len(dec), "cm_median": float(np.median(cm)),
            "cm_p95": float(np.percentile(cm, 95)), "cm_max": float(cm.max()), "deg_median": float(np.median(deg)),
            "deg_p95": float(np.percentile(deg, 95)), "deg_max": float(deg.max()),
            "good": float(np.mean((cm <= BOUND_CM) & (deg <= BOUND_DEG)))}


def binned(rows: list[dict], key: str, edges: list[float]) -> list[dict]:
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = [r for r in rows if lo <= r[key] < hi]
        if sel:
            out.append({"bin": f"{lo:g}-{hi:g}", **_stats(sel)})
    return out


def summary(rows: list[dict], eps: list[dict]) -> dict:
    """The tables: by margin, distance and angle (markers the env has in view), by policy, by verdict."""
    in_view = [r for r in rows if r["env_in_view"]]
    hit = np.array([r["detected"] for r in rows])
    model = np.array([r["model_v2"] for r in rows])
    env = np.array([r["env_in_view"] for r in rows])
    return {"by_margin": binned(in_view, "margin_px", MARGIN_EDGES),
            "by_distance": binned(in_view, "distance_m", DISTANCE_EDGES),
            "by_angle": binned(in_view, "angle_deg", ANGLE_EDGES),
            "by_policy": {p: {"all": _stats([r for r in rows if r["policy"] == p]),
                              "env_in_view": _stats([r for r in in_view if r["policy"] == p]),
                              "success": float(np.mean([e["success"] for e in eps if e["policy"] == p])),
                              "steps_every_marker_decoded": _every_marker_decoded(rows, p)}
                          for p in POLICIES},
            "by_verdict": {"env: every point in view": _stats(in_view),
                           "env: a point out of view": _stats([r for r in rows if not r["env_in_view"]])},
            "misses_in_view": _misses(in_view),
            "agreement": {"pairs": len(rows),
                          "env_scenario_limits": float((env == hit).mean()),
                          "found_of_env_in_view": float(hit[env].mean()) if env.any() else float("nan"),
                          "model_v2": float((model == hit).mean()),
                          "found_of_model_v2": float(hit[model].mean()) if model.any() else float("nan")}}


def _misses(in_view: list[dict]) -> dict:
    """The markers the env has in view that OpenCV does not decode, by the likely cause."""
    out = {"plate within 12 px of the image edge": 0, "smaller than 25 px": 0, "other": 0}
    for r in in_view:
        if r["detected"]:
            continue
        key = ("plate within 12 px of the image edge" if r["plate_margin_px"] < 12.0
               else "smaller than 25 px" if r["apparent_px"] < 25.0 else "other")
        out[key] += 1
    return out


def _per_step(rows: list[dict], policy: str, test) -> float:
    """Share of the policy's steps on which ``test`` holds for every marker."""
    steps: dict[tuple, bool] = {}
    for r in rows:
        if r["policy"] == policy:
            key = (r["scenario"], r["seed"], r["step"])
            steps[key] = steps.get(key, True) and bool(test(r))
    return float(np.mean(list(steps.values())))


def _good(r: dict) -> bool:
    return r["detected"] and r["pose_cm"] <= BOUND_CM and r["pose_deg"] <= BOUND_DEG


def _every_marker_decoded(rows: list[dict], policy: str) -> dict:
    return {"decoded": _per_step(rows, policy, lambda r: r["detected"]),
            "decoded_and_good": _per_step(rows, policy, _good),
            "none_good": _per_step(rows, policy, lambda r: not _good(r))}


def pack(rows: list[dict]) -> dict:
    """Rows as columns and values (a JSON file a fifth the size)."""
    columns = list(rows[0])
    return {"columns": columns, "values": [[r[c] for c in columns] for r in rows]}


def unpack(packed: dict) -> list[dict]:
    return [dict(zip(packed["columns"], v)) for v in packed["values"]]


def figure(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5), sharey="row")
    keys = (("margin_px", "smallest pixel margin of the marker's points, px"), ("distance_m", "distance, m"),
            ("angle_deg", "view angle, deg"))
    for policy, colour in zip(POLICIES, ("tab:blue", "tab:orange")):
        sel = [r for r in rows if r["policy"] == policy and r["detected"] and r["env_in_view"]]
        for col, (key, label) in enumerate(keys):
            x = [r[key] for r in sel]
            axes[0, col].scatter(x, [max(r["pose_cm"], 1e-2) for r in sel], s=4, alpha=0.35, color=colour,
                                 label=policy)
            axes[1, col].scatter(x, [max(r["pose_deg"], 1e-3) for r in sel], s=4, alpha=0.35, color=colour,
                                 label=policy)
            axes[1, col].set_xlabel(label)
    for col in range(3):
        axes[0, col].set_yscale("log")
        axes[1, col].set_yscale("log")
        axes[0, col].axhline(BOUND_CM, color="k", ls=":", lw=0.8)
        axes[1, col].axhline(BOUND_DEG, color="k", ls=":", lw=0.8)
    for row in range(2):
        axes[row, 0].set_xscale("symlog", linthresh=10)
        axes[row, 0].set_xlim(left=0)
    axes[0, 0].set_ylabel("PnP translation error, cm")
    axes[1, 0].set_ylabel("PnP rotation error, deg")
    axes[0, 0].legend(markerscale=3)
    fig.suptitle("OpenCV's square-tag PnP (IPPE) per decoded marker, steps where the env has all its points in view "
                 "(FovNav-v2, shipped scenarios)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _table(title: str, header: str, items: list[tuple[str, dict]]) -> list[str]:
    lines = ["", title, "", f"| {header} | (step, marker) pairs | decoded | translation cm: median / p95 / max | "
             "rotation deg: median / p95 / max | within 10 cm and 5 deg |", "|---|---|---|---|---|---|"]
    for name, s in items:
        if not s.get("decoded"):
            lines.append(f"| {name} | {s['n']} | 0 | | | |")
            continue
        lines.append(f"| {name} | {s['n']} | {100 * s['decoded'] / s['n']:.1f}% | {s['cm_median']:.1f} / "
                     f"{s['cm_p95']:.1f} / {s['cm_max']:.1f} | {s['deg_median']:.1f} / {s['deg_p95']:.1f} / "
                     f"{s['deg_max']:.1f} | {100 * s['good']:.1f}% |")
    return lines


def markdown(result: dict) -> str:
    s = result["summary"]
    lines = ["# Pose quality along the planners' paths: the tables", "",
             "Made by `" + result["command"] + "` (`scripts/detection_pose.py`; every number is in "
             "`docs/detection_pose.json`); what it means: [Detection](detection.md).", "",
             f"{result['episodes']} episodes ({', '.join(POLICIES)}; seeds {result['seeds']}) on "
             f"{len(result['scenarios'])} shipped scenarios, {s['agreement']['pairs']} (step, marker) pairs, "
             f"{result['seconds_per_step']:.2f} s per step with the render and OpenCV."]
    lines += _table("By the smallest pixel margin of the marker's feature points (steps where the env has all "
                    "of them in view):", "margin px", [(b["bin"], b) for b in s["by_margin"]])
    lines += _table("By distance to the marker (same steps):", "distance m", [(b["bin"], b) for b in s["by_distance"]])
    lines += _table("By view angle (same steps):", "angle deg", [(b["bin"], b) for b in s["by_angle"]])
    lines += _table("By the env's verdict on the marker:", "env", list(s["by_verdict"].items()))
    lines += _table("By policy (steps where the env has the marker in view):", "policy",
                    [(p, v["env_in_view"]) for p, v in s["by_policy"].items()])
    lines += ["", "Per step (every marker of the scenario):", "",
              "| policy | success | steps with every marker decoded | ... and every pose within 10 cm and 5 deg | "
              "steps with no pose within 10 cm and 5 deg |", "|---|---|---|---|---|"]
    lines += [f"| {p} | {100 * v['success']:.0f}% | {100 * v['steps_every_marker_decoded']['decoded']:.1f}% | "
              f"{100 * v['steps_every_marker_decoded']['decoded_and_good']:.1f}% | "
              f"{100 * v['steps_every_marker_decoded']['none_good']:.1f}% |" for p, v in s["by_policy"].items()]
    lines += ["", "The markers the env has in view that OpenCV does not decode, by cause: "
              + ", ".join(f"{k}: {v}" for k, v in s["misses_in_view"].items()) + "."]
    a = s["agreement"]
    lines += ["", f"Agreement on these frames: the env's verdict (each scenario's own `detection:` section) agrees "
              f"with OpenCV on {100 * a['env_scenario_limits']:.1f}% of the pairs and OpenCV decodes "
              f"{100 * a['found_of_env_in_view']:.1f}% of the markers it has in view; the camera model under "
              f"`V2_DETECTION` agrees on {100 * a['model_v2']:.1f}% and OpenCV decodes "
              f"{100 * a['found_of_model_v2']:.1f}% of its detectable."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    parser.add_argument("--scenario", action="append", default=None, help="a shipped scenario (default all)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[10000, 10001, 10002])
    parser.add_argument("--from-json", action="store_true",
                        help="only redraw the Markdown and the figure from OUT/detection_pose.json")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    if args.from_json:
        result = json.loads((args.out / "detection_pose.json").read_text())
        rows = unpack(result["rows"]) if "columns" in result["rows"] else result["rows"]
        result["summary"], result["rows"] = summary(rows, result["episode_rows"]), pack(rows)
        (args.out / "detection_pose.json").write_text(json.dumps(json_safe(result, digits=4)) + "\n")
        (args.out / "detection_pose_tables.md").write_text(markdown(result))
        figure(rows, args.out / "detection_pose.png")
        return 0
    scenarios = args.scenario or shipped_scenarios()
    rows, eps, per_step = episodes(scenarios, args.seeds)
    result = {"command": "nice -n 10 python scripts/detection_pose.py", "scenarios": scenarios, "seeds": args.seeds,
              "episodes": len(eps), "seconds_per_step": per_step, "v2_detection": vars(V2_DETECTION),
              "summary": summary(rows, eps), "episode_rows": eps, "rows": pack(rows)}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "detection_pose.json").write_text(json.dumps(json_safe(result, digits=4)) + "\n")
    (args.out / "detection_pose_tables.md").write_text(markdown(result))
    figure(rows, args.out / "detection_pose.png")
    print(markdown(result))
    print(f"wrote {args.out}/detection_pose{{.json,_tables.md,.png}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
