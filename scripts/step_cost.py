"""Wall time per call of the batched env's step: python scripts/step_cost.py [N ...].

FovNavRandom-v0, 32-layout pool, rna: sdf, same-step autoreset, random actions; 100 warm-up
steps, then the median of 4 repeats of 400 steps. Run it with PYTHONPATH pointing at two
checkouts, one after the other, to compare them under the same load.
"""

import sys
import time

import gymnasium as gym
import numpy as np

import fovgym  # noqa: F401

CONFIG = {"observation": {"rna": "sdf"}, "layout": {"pool_size": 32}}


def main() -> None:
    for n in [int(a) for a in sys.argv[1:]] or (1, 32, 256):
        venv = gym.make_vec("fovgym/FovNavRandom-v0", num_envs=n, vectorization_mode="vector_entry_point",
                            autoreset_mode="SameStep", config=CONFIG)
        venv.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (500, n, 2))
        for a in actions[:100]:
            venv.step(a)
        times = []
        for _ in range(4):
            start = time.perf_counter()
            for a in actions[100:]:
                venv.step(a)
            times.append((time.perf_counter() - start) / 400)
        per_call = sorted(times)[1]
        print(n, f"{per_call * 1e3:.3f} ms/call", f"{n / per_call:,.0f} steps/s")


if __name__ == "__main__":
    main()
