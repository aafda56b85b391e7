"""Shared test settings: a private region cache per test session, one for all the workers
of a pytest-xdist run (cache entries are written atomically: tests/geometry/test_rna_exact.py
races two processes on one key), so that no worker recomputes what another has stored. The
process that made the folder (pytest itself, or xdist's controller, whose environment the
workers inherit) removes it when the session ends."""

import os
import shutil
import tempfile

import pytest

_SHARED = "FOVGYM_TEST_CACHE"


def _session_cache() -> tuple[str, bool]:
    """The session's cache folder, and whether this process made it (and so removes it)."""
    inherited = os.environ.get(_SHARED)
    if inherited and os.path.isdir(inherited):
        return inherited, False
    folder = tempfile.mkdtemp(prefix="fovgym-test-cache-")
    os.environ[_SHARED] = folder
    return folder, True


_CACHE, _OWNER = _session_cache()
os.environ["FOVGYM_CACHE"] = _CACHE


def pytest_unconfigure(config: pytest.Config) -> None:
    if _OWNER:
        shutil.rmtree(_CACHE, ignore_errors=True)


@pytest.fixture(scope="session")
def cache_folder() -> str:
    return _CACHE


@pytest.fixture
def display() -> str:
    """A display for a GUI test: the session's own, else a virtual one (Xvfb, which .ci/run
    installs) started for this test only. Where neither exists the test skips with the
    reason, unless ``FOVGYM_REQUIRE_GUI=1`` (CI sets it), where it fails: CI must run it."""
    import shutil
    import subprocess
    import time

    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        reason = "no DISPLAY and no Xvfb: install xvfb (apt-get install xvfb) to test the GUI"
        if os.environ.get("FOVGYM_REQUIRE_GUI") == "1":
            pytest.fail(reason + " (FOVGYM_REQUIRE_GUI=1)")
        pytest.skip(reason)
    for number in range(90, 110):
        if not os.path.exists(f"/tmp/.X11-unix/X{number}") and not os.path.exists(f"/tmp/.X{number}-lock"):
            break
    name = f":{number}"
    proc = subprocess.Popen([xvfb, name, "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 10.0
    while not os.path.exists(f"/tmp/.X11-unix/X{number}"):
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"Xvfb {name} did not start")
        time.sleep(0.05)
    os.environ["DISPLAY"] = name
    try:
        yield name
    finally:
        del os.environ["DISPLAY"]
        proc.terminate()
        proc.wait(timeout=10)
