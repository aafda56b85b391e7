"""Measure the RNA shield (fovgym.shield): steps out of view, interventions and slowdown,
in the motion model (the native batched env) and in PyBullet, on v0 and v1, on plate
layouts, random v1 layouts with obstacles and every shipped scenario, under four action
streams (uniform random, forward-biased random, full speed at the nearest region boundary,
full speed at the nearest obstacle) and every shipped policy through the ``shielded:`` spec of ``fovgym eval``.

    python scripts/shield_measure.py motion   --out docs/shield_motion.json
    python scripts/shield_measure.py pybullet --out docs/shield_pybullet.json
    python scripts/shield_measure.py policies --out docs/shield_policies.json
    python scripts/shield_measure.py policies --versions v1 --out docs/shield_policies_v1.json
    python scripts/shield_measure.py table    --out docs/shield_motion.json   # markdown tables of all three

Each part writes one JSON atomically after every row (a run cut short keeps its rows).
An episode counts towards the claim ("0 steps out of view") when it starts in the safe set
(``Shield.backup_safe`` at the reset); steps of the other episodes are reported apart.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401
from fovgym.core.atomic_files import write_json_atomic
from fovgym.envs.contact import obstacle_rectangles
from fovgym.rl.episode import run_episode
from fovgym.rl.evaluate import env_id_for
from fovgym.rl.policy import shipped_policies
from fovgym.rl.policy_specs import ShieldedPolicy, parse_policy
from fovgym.rl.seeds import parse_seeds
from fovgym.shield import RNAShield, Shield
from fovgym.testing.action_streams import STREAMS, Aims, towards_nearest
from fovgym.testing.shield_check import run_batched

SCENARIOS = ("paper_sim", "paper_experiment", "tilted_acute", "tilted_obtuse", "three_markers", "occluded_corridor")
PLATES = {"layout": {"boundary_offset": [-1.0, 0.3], "plate_clearance": 0.45}}
RANDOM_CASES = [  # (label, env id, scenario, config)
    ("v0 plate layouts", "fovgym/FovNavRandom-v0", None, PLATES),
    ("v1 random layouts (obstacles, plates)", "fovgym/FovNavRandom-v1", None, {}),
    ("v1 plate layouts", "fovgym/FovNavRandom-v1", None, PLATES),
]
SCENARIO_CASES = [(f"{v} {s}", f"fovgym/FovNav-{v}", s, {}) for v in ("v0", "v1") for s in SCENARIOS]
POLICIES = ("shipped:ppo_random", "shipped:ppo_random_no_rna")
V1_POLICIES = ("shipped:ppo_random_v1", "shipped:ppo_random_v1_no_rna")
"""Measured on the v1 cases when shipped (``fovgym eval`` refuses v0 policies on v1 ids)."""


def _write(out: Path, part: str, rows: list[dict], started: float, extra: dict | None = None) -> None:
    write_json_atomic(out, {"part": part, "machine": f"{platform.node()} ({platform.machine()}, shared 2-core)",
                            "wall_time_s": round(time.time() - started, 1), **(extra or {}), "rows": rows})


# ------------------------------------------------------------------ motion model
def part_motion(args: argparse.Namespace) -> None:
    started, rows = time.time(), []
    for label, env_id, scenario, config in RANDOM_CASES + SCENARIO_CASES:
        t = time.time()
        runs = run_batched(env_id, tuple(STREAMS), num_envs=args.num_envs, steps=args.steps, seed=0,
                           scenario=scenario, config=config, shielded=(True, False), max_episode_steps=args.max_steps)
        for (stream, shielded), counts in runs.items():
            rows.append({"case": label, "env": env_id, "scenario": scenario or "random", "stream": stream,
                         "shielded": shielded, **counts.as_dict()})
            print(rows[-1], flush=True)
        rows[-1]["seconds_all_streams"] = round(time.time() - t, 1)
        _write(args.out, "motion", rows, started, {"num_envs": args.num_envs, "steps": args.steps})


# ------------------------------------------------------------------ PyBullet, action streams
class StreamPolicy:
    """A named action stream as a one-robot policy in a PyBullet env (the region grid's
    direction to the nearest boundary point at the robot's cell, the nearest obstacle of the
    layout read at the first step after each reset)."""

    def __init__(self, env: gym.Env, stream: str, seed: int) -> None:
        self.env, self.stream, self.rng = env.unwrapped, STREAMS[stream], np.random.default_rng(seed)
        self._centres: np.ndarray | None = None

    def reset(self) -> None:
        self._centres = None

    def act(self, obs: Any) -> np.ndarray:
        u = self.env
        st, g = u.world.state(), u.region.grid
        ny, nx = g.sdf.shape
        i = min(max(int((st.x - g.origin[0]) // g.resolution), 0), nx - 1)
        j = min(max(int((st.y - g.origin[1]) // g.resolution), 0), ny - 1)
        if self._centres is None:
            self._centres = obstacle_rectangles(u.scenario, u.config.world_config())[0][None, :, :2]
        pose = np.array([[st.x, st.y, st.yaw]])
        aims = Aims(np.asarray(g.direction[j, i], dtype=np.float64)[None],
                    towards_nearest(pose, self._centres, np.ones(self._centres.shape[:2], dtype=bool)))
        return self.stream(self.rng, pose, aims, u.action_space.shape[0])[0]


def part_pybullet(args: argparse.Namespace) -> None:
    started, rows = time.time(), []
    for label, env_id, scenario, config in RANDOM_CASES + SCENARIO_CASES:
        episodes = args.random_episodes if scenario is None else args.scenario_episodes
        kwargs = {"config": config, "max_episode_steps": args.max_steps}
        if scenario is not None:
            kwargs["scenario"] = scenario
        for stream in STREAMS:
            for shielded in (True, False):
                t = time.time()
                base = gym.make(env_id, **kwargs)
                env = RNAShield(base) if shielded else base
                probe = env.shield if shielded else Shield()
                row = {"case": label, "env": env_id, "scenario": scenario or "random", "stream": stream,
                       "shielded": shielded, "episodes": episodes, "unsafe_starts": 0, "steps": 0, "out_of_view": 0,
                       "out_of_view_safe_start": 0, "interventions": 0, "collisions": 0,
                       "collisions_safe_start": 0, "worst_cases": []}
                for seed in range(episodes):
                    policy = StreamPolicy(env, stream, seed)
                    env.reset(seed=seed)
                    policy.reset()
                    safe = bool(probe.backup_safe(base)[0])
                    row["unsafe_starts"] += int(not safe)
                    k = 0
                    while True:
                        _, _, term, trunc, info = env.step(policy.act(None).astype(np.float32))
                        k += 1
                        row["steps"] += 1
                        if info["cost"] > 0:
                            row["out_of_view"] += 1
                            row["out_of_view_safe_start"] += int(safe)
                            if len(row["worst_cases"]) < 10:
                                row["worst_cases"].append({"seed": seed, "step": k, "safe_start": safe,
                                                           "margins": [round(float(m), 2) for m in info["margins"]],
                                                           "visible_fraction": float(info["visible_fraction"])})
                        if term or trunc:
                            hit = bool(info["collision"] or info["out_of_workspace"])
                            row["collisions"] += int(hit)
                            row["collisions_safe_start"] += int(hit and safe)
                            break
                row["interventions"] = env.interventions if shielded else 0
                row["seconds"] = round(time.time() - t, 1)
                env.close()
                print({k: v for k, v in row.items() if k != "worst_cases"}, flush=True)
                rows.append(row)
                _write(args.out, "pybullet", rows, started, {"max_steps": args.max_steps})


# ------------------------------------------------------------------ PyBullet, shipped policies
def _policy_cases(args: argparse.Namespace) -> list[tuple[str, str, str, dict, list[int]]]:
    random_seeds = list(parse_seeds(args.policy_seeds))
    readme = {"layout": {**PLATES["layout"], "pool_size": 256}}          # the README's headline layouts
    cases = [("v0 random layouts (test seeds)", "fovgym/FovNavRandom-v0", "random", {}, random_seeds),
             ("v0 plate layouts (README headline)", "fovgym/FovNavRandom-v0", "random", readme, random_seeds)]
    cases += [(f"v0 {s}", "fovgym/FovNavRandom-v0", s, {}, list(range(args.scenario_episodes))) for s in SCENARIOS]
    if "v0" not in args.versions:
        cases = []
    if "v1" in args.versions and all(name.partition(":")[2] in shipped_policies() for name in V1_POLICIES):
        cases += [("v1 random layouts (test seeds)", "fovgym/FovNavRandom-v1", "random", {}, random_seeds)]
        cases += [(f"v1 {s}", "fovgym/FovNavRandom-v1", s, {}, list(range(args.scenario_episodes))) for s in SCENARIOS]
    return cases


def part_policies(args: argparse.Namespace) -> None:
    started, rows = time.time(), []
    for label, env_id, scenario, config, seeds in _policy_cases(args):
        for name in (V1_POLICIES if env_id.endswith("-v1") else POLICIES):
            times: dict[str, dict[int, float]] = {}
            for text in (name, f"shielded:{name}"):
                t = time.time()
                spec = parse_policy(text)
                cfg = {**config, **spec.interface}      # the sections the policy was trained with
                env = gym.make(env_id_for(spec.env_id or env_id, scenario), scenario=scenario, config=cfg)
                policy = spec.build(env)
                shield = policy.shield if isinstance(policy, ShieldedPolicy) else None
                probe = shield.shield if shield is not None else Shield()
                row = {"case": label, "env": env_id_for(spec.env_id or env_id, scenario), "scenario": scenario,
                       "policy": spec.label, "shielded": shield is not None, "episodes": len(seeds), "steps": 0,
                       "out_of_view": 0, "out_of_view_safe_start": 0, "unsafe_starts": 0, "success": 0,
                       "collisions": 0}
                times[text] = {}
                for seed in seeds:
                    ep = run_episode(env, policy, seed, spec.label, scenario, float("nan"))
                    # the start is re-created to ask whether it was in the safe set
                    env.reset(seed=seed)
                    safe = bool(probe.backup_safe(env)[0])
                    row["unsafe_starts"] += int(not safe)
                    row["steps"] += ep.steps
                    row["out_of_view"] += int(ep.cost)
                    row["out_of_view_safe_start"] += int(ep.cost) if safe else 0
                    row["success"] += int(ep.success)
                    row["collisions"] += int(ep.collision)
                    if ep.success:
                        times[text][seed] = ep.time_to_goal
                row["interventions"] = shield.interventions if shield is not None else 0
                row["intervention_rate"] = row["interventions"] / max(row["steps"], 1)
                row["mean_time_to_goal_s"] = float(np.mean(list(times[text].values()))) if times[text] else math.nan
                row["seconds"] = round(time.time() - t, 1)
                env.close()
                if shield is not None:
                    both = sorted(set(times[name]) & set(times[text]))
                    ratios = [times[text][s] / times[name][s] for s in both]
                    row["slowdown_median"] = float(np.median(ratios)) if ratios else math.nan
                    row["slowdown_episodes"] = len(both)
                print(row, flush=True)
                rows.append(row)
                _write(args.out, "policies", rows, started)


# ------------------------------------------------------------------ tables for the docs
def part_table(args: argparse.Namespace) -> None:
    """Markdown tables from the three JSONs (``--out`` names the motion one; the others
    sit beside it as shield_pybullet.json and shield_policies.json)."""
    import json
    folder = args.out.parent
    for part in ("motion", "pybullet"):
        path = folder / f"shield_{part}.json"
        if not path.exists():
            continue
        data = json.loads(path.read_text())
        print(f"\n{part}: {path} ({data['wall_time_s']} s)\n")
        print("| case | stream | episodes (unsafe starts) | steps | out of view, shielded | interventions | "
              "out of view, plain | collisions, shielded / plain |")
        print("|---|---|---|---|---|---|---|---|")
        groups: dict[tuple[str, str, bool], dict[str, int]] = {}
        for r in data["rows"]:                       # the shipped scenarios of one version summed
            case = r["case"] if r["scenario"] == "random" else \
                f"{r['case'].split()[0]} shipped scenarios ({len(SCENARIOS)})"
            g = groups.setdefault((case, r["stream"], r["shielded"]), dict.fromkeys(
                ("episodes", "unsafe_starts", "steps", "out_of_view", "out_of_view_safe_start", "interventions",
                 "collisions", "collisions_safe_start"), 0))
            for key in g:
                g[key] += r[key]
        for (case, stream, shielded), r in groups.items():
            if not shielded:
                continue
            q = groups.get((case, stream, False), {})
            print(f"| {case} | {stream} | {r['episodes']} ({r['unsafe_starts']}) | {r['steps']} | "
                  f"{r['out_of_view_safe_start']} | {r['interventions'] / max(r['steps'], 1):.1%} | "
                  f"{q.get('out_of_view', 'n/a')} of {q.get('steps', 'n/a')} | "
                  f"{r['collisions_safe_start']} / {q.get('collisions', 'n/a')} |")
        rows = [r for r in data["rows"] if r["shielded"]]
        print(f"\ntotal shielded: {sum(r['steps'] for r in rows)} steps, "
              f"{sum(r['out_of_view_safe_start'] for r in rows)} out of view (safe starts), "
              f"{sum(r['out_of_view'] for r in rows)} all, {sum(r['interventions'] for r in rows)} interventions, "
              f"{sum(r['episodes'] for r in rows)} episodes, {sum(r['unsafe_starts'] for r in rows)} unsafe starts, "
              f"{sum(r['collisions_safe_start'] for r in rows)} collisions (safe starts)")
    for path in sorted(folder.glob("shield_policies*.json")):
        data = json.loads(path.read_text())
        print(f"\npolicies: {path} ({data['wall_time_s']} s)\n")
        print("| case | policy | episodes | success, plain / shielded | steps out of view, plain / shielded | "
              "collisions, plain / shielded | interventions | time to goal s, plain / shielded | "
              "slowdown (median ratio) |")
        print("|---|---|---|---|---|---|---|---|---|")
        rows = {(r["case"], r["policy"]): r for r in data["rows"]}
        for r in data["rows"]:
            if r["shielded"]:
                continue
            q = rows[(r["case"], f"shielded:{r['policy']}")]
            print(f"| {r['case']} | {r['policy']} | {r['episodes']} | {r['success']} / {q['success']} | "
                  f"{r['out_of_view']} of {r['steps']} / {q['out_of_view']} of {q['steps']} | "
                  f"{r['collisions']} / {q['collisions']} | {q['intervention_rate']:.1%} | "
                  f"{_num(r['mean_time_to_goal_s'])} / {_num(q['mean_time_to_goal_s'])} | "
                  f"{_num(q['slowdown_median'])} ({q['slowdown_episodes']} episodes) |")
        print(f"\ntotal shielded: {sum(r['steps'] for r in data['rows'] if r['shielded'])} steps, "
              f"{sum(r['out_of_view'] for r in data['rows'] if r['shielded'])} out of view; plain: "
              f"{sum(r['steps'] for r in data['rows'] if not r['shielded'])} steps, "
              f"{sum(r['out_of_view'] for r in data['rows'] if not r['shielded'])} out of view")


def _num(value: "float | None") -> str:
    """A time or ratio for the tables: 2 decimals, or n/a (no episode reached the goal)."""
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.2f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("part", choices=("motion", "pybullet", "policies", "table"))
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--num-envs", type=int, default=32, help="motion: sub-envs per run")
    p.add_argument("--steps", type=int, default=300, help="motion: steps per run")
    p.add_argument("--max-steps", type=int, default=150, help="episode time limit of the streams, steps")
    p.add_argument("--random-episodes", type=int, default=10, help="pybullet: episodes per random-layout case")
    p.add_argument("--scenario-episodes", type=int, default=3, help="episodes per shipped scenario")
    p.add_argument("--policy-seeds", default="10000-10029", help="policies: seeds of the random-layout cases")
    p.add_argument("--versions", nargs="+", choices=("v0", "v1"), default=["v0", "v1"],
                   help="policies: the env versions whose shipped policies to measure")
    args = p.parse_args()
    {"motion": part_motion, "pybullet": part_pybullet, "policies": part_policies, "table": part_table}[args.part](args)


if __name__ == "__main__":
    main()
