"""Measure the RNA shield's guarantee in PyBullet: shielded and unshielded straight line and
random policy on every shipped scenario and on random layouts; every step out of view is
listed with why (start inside the inflated RNA, or position outside it but view lost).

    python scripts/shield_check.py --out docs/shield_check.json [--seeds 10000-10099] [--max-steps 300]

Writes one JSON (atomically): per (policy, env) the episodes, steps, steps out of view,
steps with the robot inside the inflated RNA, interventions, and the worst cases.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401
from fovgym.atomic_files import write_json_atomic
from fovgym.planners import StraightLinePlanner
from fovgym.rl.seeds import parse_seeds
from fovgym.shield import RNAShield, ShieldSettings, grid_sdf

SHIPPED = ("paper_sim", "paper_experiment", "tilted_acute", "tilted_obtuse", "three_markers")


class RandomPolicy:
    """Uniform random (v, omega) in [-1, 1]^2, each held for ``hold`` steps (so the robot
    covers ground instead of jittering in place), seeded per episode."""

    def __init__(self, hold: int = 10) -> None:
        self.rng = np.random.default_rng(0)
        self.hold = hold
        self._left = 0
        self._a = np.zeros(2, np.float32)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self._left = 0

    def act(self, obs) -> np.ndarray:
        if self._left == 0:
            self._a = self.rng.uniform(-1.0, 1.0, 2).astype(np.float32)
            self._a[0] = abs(self._a[0])          # mostly forward: it reaches RNA more often
            self._left = self.hold
        self._left -= 1
        return self._a.copy()


def run(env_id: str, scenario: str, seeds, policy_name: str, shielded: bool, settings: ShieldSettings,
        max_steps: int) -> dict:
    base = gym.make(env_id, scenario=scenario, max_episode_steps=max_steps)
    env = RNAShield(base, settings) if shielded else base
    u = env.unwrapped
    stats = {"episodes": 0, "starts_inside_inflated": 0, "steps": 0, "out_of_view_steps": 0,
             "out_of_view_steps_start_outside": 0, "inside_inflated_steps": 0, "interventions": 0,
             "success": 0, "min_margin_px": float("inf"), "cases": []}
    planner = StraightLinePlanner(u) if policy_name == "straight" else None
    rand = RandomPolicy()
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        sdf = grid_sdf(u.region.grid)
        h_start = float(sdf(None, np.array([info["pose"][0]]), np.array([info["pose"][1]]))[0]) - settings.margin
        inside_start = h_start < 0
        stats["episodes"] += 1
        stats["starts_inside_inflated"] += int(inside_start)
        if planner is not None:
            planner.reset()
        rand.reset(seed)
        while True:
            a = planner.act(obs) if planner is not None else rand.act(obs)
            obs, _, term, trunc, info = env.step(a)
            stats["steps"] += 1
            x, y = info["pose"][:2]
            h = float(sdf(None, np.array([x]), np.array([y]))[0]) - settings.margin
            stats["inside_inflated_steps"] += int(h < 0)
            stats["interventions"] += int(info.get("shield", 0.0))
            m = float(info["margins"].min())
            if not inside_start:
                stats["min_margin_px"] = min(stats["min_margin_px"], m)
            if info["cost"] > 0:
                stats["out_of_view_steps"] += 1
                if not inside_start:
                    stats["out_of_view_steps_start_outside"] += 1
                    if len(stats["cases"]) < 10:
                        stats["cases"].append({"seed": seed, "pose": info["pose"].tolist(), "h_m": round(h, 4),
                                               "margin_px": round(m, 1)})
            if term or trunc:
                stats["success"] += int(info["is_success"])
                break
    env.close()
    return stats


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--seeds", default="10000-10099", help="random-layout seeds")
    p.add_argument("--shipped-seeds", default="0-2")
    p.add_argument("--max-steps", type=int, default=300)
    p.add_argument("--margin", type=float, default=None)
    args = p.parse_args()
    settings = ShieldSettings.read({} if args.margin is None else {"margin": args.margin})
    t0 = time.perf_counter()
    rows = []
    for policy in ("straight", "random"):
        for shielded in (False, True):
            for env_id, scenarios, seeds in (("fovgym/FovNav-v0", SHIPPED, parse_seeds(args.shipped_seeds)),
                                             ("fovgym/FovNavRandom-v0", ("random",), parse_seeds(args.seeds))):
                for sc in scenarios:
                    st = run(env_id, sc, seeds, policy, shielded, settings, args.max_steps)
                    st.update(policy=policy, shielded=shielded, env=env_id, scenario=sc)
                    rows.append(st)
                    print(f"{policy:8s} shielded={shielded!s:5s} {sc:16s} eps {st['episodes']:3d} steps {st['steps']:6d} "
                          f"out-of-view {st['out_of_view_steps']:5d} (start outside: "
                          f"{st['out_of_view_steps_start_outside']}) inside-inflated {st['inside_inflated_steps']} "
                          f"interventions {st['interventions']} success {st['success']} "
                          f"min margin {st['min_margin_px']:.1f}", flush=True)
    write_json_atomic(args.out, {"settings": settings.__dict__, "max_steps": args.max_steps, "rows": rows,
                                 "wall_time_s": round(time.perf_counter() - t0, 1)})


if __name__ == "__main__":
    main()
