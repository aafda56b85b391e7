"""Where the RNA planner's contact guard steps in: python scripts/contact_guard_scan.py
[--seeds 10000-10009] [--study-sets].

The planner (fovgym.planners.RNAPlanner, in PyBullet) on every shipped scene of FovNav-v0, -v1
and -v2, one episode per seed; with ``--study-sets`` also on the v2 study's random sets
(validation: seeds 20000-20099 on pool_seed 2; test: 10000-10049 on the 1,024 training
layouts; unseen: 10000-10099 on pool_seed 1). Prints, per env and set, the episodes that
reached the goal, the commands the guard replaced and the seeds where it did.
"""

import argparse
import warnings

import gymnasium as gym

import fovgym
from fovgym.planners import RNAPlanner
from fovgym.rl.seeds import parse_seeds

STUDY_SETS = {"validation": ({"layout": {"pool_seed": 2}}, range(20000, 20100)),
              "test": ({"layout": {"pool_size": 1024}}, range(10000, 10050)),
              "unseen": ({"layout": {"pool_seed": 1}}, range(10000, 10100))}


def _episodes(env: gym.Env, seeds) -> tuple[int, int, list[int]]:
    """(successes, replaced commands, seeds with a replaced command) of the planner."""
    successes, replaced, where = 0, 0, []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        planner = RNAPlanner(env.unwrapped)
        planner.reset()
        done, info = False, {}
        while not done:
            obs, _, terminated, truncated, info = env.step(planner.act(obs))
            done = terminated or truncated
        successes += bool(info["is_success"])
        replaced += planner.guard.interventions
        if planner.guard.interventions:
            where.append(seed)
    return successes, replaced, where


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="10000-10009", help="seeds per shipped scene")
    parser.add_argument("--study-sets", action="store_true", help="also the v2 study's random sets")
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    seeds = parse_seeds(args.seeds)
    for version in ("v0", "v1", "v2"):
        for scene in fovgym.shipped_scenarios():
            env = gym.make(f"fovgym/FovNav-{version}", scenario=scene)
            ok, replaced, where = _episodes(env, seeds)
            env.close()
            print(f"FovNav-{version} {scene}: {ok}/{len(seeds)} reached the goal, {replaced} commands replaced {where}")
    if args.study_sets:
        for name, (config, set_seeds) in STUDY_SETS.items():
            env = gym.make("fovgym/FovNavRandom-v2", config=config)
            ok, replaced, where = _episodes(env, set_seeds)
            env.close()
            print(f"FovNavRandom-v2 {name}: {ok}/{len(set_seeds)} reached the goal, "
                  f"{replaced} commands replaced {where}")


if __name__ == "__main__":
    main()
