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
