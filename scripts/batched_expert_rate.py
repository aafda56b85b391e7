"""The RNA planner as the batched env's expert: python scripts/batched_expert_rate.py [--envs N]
[--pool K] [--steps S].

FovNavRandom-v2 with a K-layout pool (default 32), N sub-envs (default 256), same-step
autoreset; 30 warm-up steps, then S steps (default 300) of ``BatchedRNAExpert.act`` and the
env's step, each timed. Prints the time per step of each, the plans made, the episodes that
ended and their success rate.
"""

import argparse
import time
import warnings

import gymnasium as gym

import fovgym  # noqa: F401
from fovgym.planners.batched_expert import BatchedRNAExpert


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--pool", type=int, default=32)
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    venv = gym.make_vec("fovgym/FovNavRandom-v2", num_envs=args.envs, vectorization_mode="vector_entry_point",
                        autoreset_mode="SameStep", config={"layout": {"pool_size": args.pool}})
    expert = BatchedRNAExpert(venv)
    venv.reset(seed=0)
    for _ in range(30):
        venv.step(expert.act())
    act_s = step_s = 0.0
    ended = successes = 0
    for _ in range(args.steps):
        start = time.perf_counter()
        actions = expert.act()
        act_s += time.perf_counter() - start
        start = time.perf_counter()
        _, _, terminated, truncated, info = venv.step(actions)
        step_s += time.perf_counter() - start
        done = terminated | truncated
        if done.any():
            ended += int(done.sum())
            successes += int(info["final_info"]["is_success"][done].sum())
    print(f"act {act_s / args.steps * 1e3:.1f} ms/step, env step {step_s / args.steps * 1e3:.1f} ms/step, "
          f"plans {expert.plans}, episodes ended {ended}, success {successes / max(ended, 1):.1%}")


if __name__ == "__main__":
    main()
