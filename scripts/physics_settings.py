"""PyBullet physics settings against the motion model: python scripts/physics_settings.py.

For each setting (physics rate, solver iterations, friction cone or pyramid) the PyBullet
World drives open loop beside :mod:`fovgym.sim.motion` (fovgym.testing.drift), 200 random control steps,
on the shipped scenarios without boxes and two random layouts, both command modes (a new
command every step, or held 1-10 steps; 30 % beyond the robot's limits), seeds 0 and 1: the
drive set of tests/sim/test_motion.py. Prints the largest position / yaw / head error, the
median wall time of a World control step and its ratio to the envs' setting (60 Hz, 20
iterations, cone), the settings taking turns on every drive so that they share the load. A
drive that strays into a plate stops there (the model knows no plates; the errors are those
up to it): counted, since a setting whose drift takes the robot into a plate the reference
misses has failed anyway.
The identified motion is kept when position <= 2 cm and yaw <= 0.02 rad (issue #21).
"""

from __future__ import annotations

import argparse
import itertools
import time
import warnings

import numpy as np

import fovgym
from fovgym.geometry.rna import analytic_rna
from fovgym.layouts import random_scenario
from fovgym.sim import WorldConfig
from fovgym.testing.drift import drive, random_commands

STEPS = 200
REFERENCE = (60, 20, True)


def scenarios() -> list:
    out = [sc for sc in map(fovgym.load_scenario, fovgym.shipped_scenarios()) if not sc.obstacles]
    out += [random_scenario(np.random.default_rng(seed), region_fn=analytic_rna)[0] for seed in (11, 12)]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hz", type=int, nargs="+", default=[30, 40, 60, 120])
    ap.add_argument("--iterations", type=int, nargs="+", default=[10, 15, 20])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--model-hz", type=int, default=None,
                    help="derive the model from this physics rate for every setting (default: each "
                         "setting's own; 60 asks whether a setting keeps the envs' batched motion)")
    args = ap.parse_args()
    settings = sorted(set(itertools.product(args.hz, args.iterations, (True, False))) | {REFERENCE},
                      key=lambda s: (s != REFERENCE, s))
    results = {s: [] for s in settings}
    for sc in scenarios():
        for held, seed in itertools.product((False, True), args.seeds):
            commands = random_commands(np.random.default_rng(seed), STEPS, held)
            for hz, iterations, cone in settings:
                cfg = WorldConfig(physics_hz=hz, solver_iterations=iterations, cone_friction=cone)
                model = None if args.model_hz is None else WorldConfig(physics_hz=args.model_hz)
                results[(hz, iterations, cone)].append(drive(sc, cfg, commands, model))
    ref_time = np.median([d.step_s for d in results[REFERENCE]])
    env_step = _env_step_s()
    print("| physics Hz | solver iterations | friction | position, cm | yaw, rad | head, rad "
          "| World step, us | vs 60 Hz/20/cone | drives stopped at a plate | keeps the motion |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (hz, iterations, cone), drives in results.items():
        pos = max(d.position for d in drives)
        yaw = max(d.yaw for d in drives)
        head = max(d.head for d in drives)
        t = float(np.median([d.step_s for d in drives]))
        hits = sum(d.collision_step is not None for d in drives)
        ok = "yes" if pos <= 0.02 and yaw <= 0.02 else "no"
        print(f"| {hz} | {iterations} | {'cone' if cone else 'pyramid'} | {pos * 100:.2f} | {yaw:.4f} | {head:.4f} "
              f"| {t * 1e6:.0f} | {t / ref_time:.2f} | {hits} of {len(drives)} | {ok} |")

    print(f"\nFovNav-v0 (paper_sim, random actions) env step, same run: {env_step * 1e6:.0f} us; the World "
          f"step at 60 Hz/20/cone is {ref_time / env_step:.0%} of it")


def _env_step_s(steps: int = 2000) -> float:
    """Median wall time of one FovNav-v0 step (paper_sim, random actions, resets included), s."""
    import gymnasium as gym
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)      # "FovNav-v0 is out of date"
        env = gym.make("fovgym/FovNav-v0", scenario="paper_sim")
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 2)).astype(np.float32)
    times = []
    for a in actions:
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(a)
        times.append(time.perf_counter() - t0)
        if terminated or truncated:
            env.reset()
    env.close()
    return float(np.median(times))


if __name__ == "__main__":
    main()
