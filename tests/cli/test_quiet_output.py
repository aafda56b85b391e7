"""No PyBullet banner: not from a plain script that makes and steps an env, not from the
commands; and what else is printed while PyBullet loads still gets through."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

BANNER = "pybullet build time"


def _run(args: list[str], tmp_path: Path, **env: str) -> subprocess.CompletedProcess:
    environ = {**os.environ, "FOVGYM_PROGRESS": "0", **env}
    return subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, env=environ, timeout=600)


def test_a_plain_script_prints_no_banner(tmp_path):
    script = tmp_path / "plain.py"
    script.write_text(textwrap.dedent("""
        import gymnasium as gym
        import fovgym
        env = gym.make("fovgym/FovNav-v0")
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()
        print("stepped")
    """))
    run = _run([sys.executable, str(script)], tmp_path)
    assert run.returncode == 0, run.stderr
    assert run.stdout == "stepped\n"
    assert run.stderr.count(BANNER) == 0 and run.stdout.count(BANNER) == 0, run.stderr


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_fovgym_demo_prints_no_banner(tmp_path):
    fovgym = Path(sys.executable).with_name("fovgym")
    run = _run([str(fovgym), "demo", "--seeds", "10000-10000", "--out", str(tmp_path / "demo")], tmp_path)
    assert run.returncode == 0, run.stderr
    assert (run.stdout + run.stderr).count(BANNER) == 0
    assert "| straight | 1 |" in run.stdout


def test_other_output_while_pybullet_loads_is_replayed(tmp_path):
    # a stand-in pybullet module that prints as the real one does, plus a real error
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "pybullet.py").write_text(textwrap.dedent("""
        import os
        os.write(2, b"pybullet build time: Jan 29 2025 23:17:20\\n")
        os.write(2, b"error: libGL not found\\n")
        os.write(1, b"a line on stdout\\n")
        DIRECT = 2
    """))
    code = "import fovgym.sim.bullet as b; print('loaded', b.p.DIRECT)"
    run = _run([sys.executable, "-c", code], tmp_path, PYTHONPATH=str(fake))
    assert run.returncode == 0, run.stderr
    assert run.stderr == "error: libGL not found\n"
    assert run.stdout == "a line on stdout\nloaded 2\n"
