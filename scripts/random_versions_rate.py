"""FovNavRandom-v1 and -v2 batched, side by side: python scripts/random_versions_rate.py [STEPS].

256 sub-envs, the training config of ``fovgym bench vector`` (a 32-layout pool, ``rna:
sdf``), same-step autoreset, random actions; each env the median of 3 timed repeats of STEPS
steps (default 600) after one warm-up repeat. Run it with PYTHONPATH pointing at two
checkouts, one after the other, to compare them under the same load.
"""

import sys
import warnings

import fovgym
from fovgym.bench.measure import native_steps_per_second
from fovgym.bench.vector import TRAIN_CONFIG


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 600
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    v1, v2 = (native_steps_per_second(f"fovgym/FovNavRandom-v{k}", 256, steps, repeats=3, config=TRAIN_CONFIG,
                                      autoreset="SameStep") for k in (1, 2))
    print(f"{fovgym.__file__}: FovNavRandom-v1 {v1:,.0f} steps/s, FovNavRandom-v2 {v2:,.0f} steps/s, "
          f"v2 / v1 {v2 / v1:.2f}")


if __name__ == "__main__":
    main()
