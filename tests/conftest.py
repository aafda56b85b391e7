"""Shared test settings: a private region cache per test session."""

import os
import tempfile

import pytest

_CACHE = tempfile.mkdtemp(prefix="fovgym-test-cache-")
os.environ["FOVGYM_CACHE"] = _CACHE


@pytest.fixture(scope="session")
def cache_folder() -> str:
    return _CACHE
