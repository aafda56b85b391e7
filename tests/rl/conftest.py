"""Fixtures of the RL tests."""

import pytest


@pytest.fixture
def local_ray():
    """A local Ray instance of 2 CPUs for one test, always shut down (the Ray tests only)."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory):
    """Minari's datasets folder holding TINY_DATASET: two RNA-planner episodes (seeds 3 and 4)
    written by ``fovgym dataset``."""
    from support import TINY_DATASET, TINY_RECIPE

    from fovgym.cli import main

    out = tmp_path_factory.mktemp("minari")
    main(["dataset", "--set", TINY_RECIPE[0], "--seeds", "3,4", "--id", TINY_DATASET, "--out", str(out),
          "--no-progress"])
    return out
