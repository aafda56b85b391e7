"""The analytic baselines: the RNA planner and the straight line, scored with fovgym's evaluation.

    python agents/planners.py --scenario occluded_corridor --seeds 10000-10019

The RNA planner (:class:`fovgym.planners.RNAPlanner`) plans, on reset, the shortest path
around the region where no pan/tilt keeps every point in view and around every box, then
follows it while the tracker drives the head; the straight line turns to the goal and
drives. Both run in the PyBullet env on the same seeds; the table is the one learned agents
are measured against (``fovgym eval`` prints the same one). The loop at the end is what the
evaluation does for one episode, written out: a planner is a policy with ``act(obs)``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import fovgym  # noqa: F401  (registers the fovgym/* ids)
from fovgym.planners import RNAPlanner
from fovgym.rl.evaluate import evaluate
from fovgym.rl.seeds import parse_seeds
from fovgym.rl.summary import markdown_table


def one_episode(env_id: str, scenario: str, seed: int) -> tuple[bool, int, int]:
    """(reached the goal, steps, steps with a point out of view) of the RNA planner."""
    env = gym.make(env_id, scenario=scenario)
    obs, info = env.reset(seed=seed)
    planner = RNAPlanner(env.unwrapped)           # plans on reset, from the env's current layout
    planner.reset()
    steps = lost = 0
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(planner.act(obs))
        steps, lost = steps + 1, lost + int(info["cost"] > 0)
        done = terminated or truncated
    env.close()
    return bool(info["is_success"]), steps, lost


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="fovgym/FovNav-v1", help="env id")
    p.add_argument("--scenario", default="paper_sim", help="shipped scenario, YAML path or 'random'")
    p.add_argument("--seeds", default="10000-10009", help="episode seeds, e.g. 10000-10019")
    p.add_argument("--out", default="runs/agents/planners")
    args = p.parse_args()
    seeds = parse_seeds(args.seeds)
    result = evaluate(["rna_planner", "straight"], scenarios=[args.scenario], seeds=seeds, out=args.out,
                      env_id=args.env, figures=True, verbose=False)
    print(markdown_table(result.rows), end="")
    reached, steps, lost = one_episode(args.env, args.scenario, seeds[0])
    print(f"one RNA-planner episode by hand, seed {seeds[0]}: goal {'reached' if reached else 'not reached'} "
          f"in {steps} steps, {lost} steps with a point out of view")


if __name__ == "__main__":
    main()
