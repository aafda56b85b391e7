"""Progress lines (fovgym.core.progress): shown on stderr for slow work only, from the env paths
a user takes (make_vec + reset, make + reset, check_env, pool builds), silenced by
FOVGYM_PROGRESS=0, and nested work shows no line of its own."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

import fovgym  # noqa: F401
from fovgym.core import progress
from fovgym.envs import FOVNAV_RANDOM_ID


@pytest.fixture
def no_delay(monkeypatch):
    """Show every task at once (its work here is shorter than the real delay)."""
    monkeypatch.setattr(progress, "DELAY_S", 0.0)
    monkeypatch.delenv(progress.SWITCH, raising=False)


def _wait_shown(t: progress.Task) -> None:
    deadline = time.monotonic() + 5.0
    while not t._shown and time.monotonic() < deadline:
        time.sleep(0.01)


def test_a_slow_task_writes_a_start_and_an_end_line_to_stderr(no_delay, capfd):
    with progress.task("building things", total=3, unit="things") as t:
        _wait_shown(t)
        for _ in range(3):
            t.advance()
    out, err = capfd.readouterr()
    assert out == ""
    lines = err.splitlines()
    assert lines[0] == "fovgym: building things ..."
    assert lines[1].startswith("fovgym: building things: done, 3/3 things in ") and lines[1].endswith(" s")


def test_quick_work_writes_nothing(monkeypatch, capfd):
    monkeypatch.delenv(progress.SWITCH, raising=False)
    monkeypatch.setattr(progress, "DELAY_S", 5.0)
    with progress.task("quick", total=1) as t:
        t.advance()
    time.sleep(0.05)
    assert capfd.readouterr().err == ""


@pytest.mark.parametrize("value", ["0", "off", "False", "no"])
def test_the_switch_turns_progress_off(no_delay, monkeypatch, capfd, value):
    monkeypatch.setenv(progress.SWITCH, value)
    assert not progress.enabled()
    with progress.task("silenced"):
        time.sleep(0.1)
    assert capfd.readouterr().err == ""


def test_a_nested_task_shows_nothing_of_its_own(no_delay, capfd):
    with progress.task("outer", total=1) as outer:
        with progress.task("inner"):
            time.sleep(0.1)
        _wait_shown(outer)
        outer.advance()
    err = capfd.readouterr().err
    assert "outer" in err and "inner" not in err


def test_on_a_terminal_the_line_is_a_live_bar(no_delay, monkeypatch, capfd):
    monkeypatch.setenv("FORCE_COLOR", "1")          # rich: treat stderr as a terminal
    monkeypatch.setenv("COLUMNS", "120")
    with progress.task("pool", total=2, unit="layouts") as t:
        _wait_shown(t)
        t.advance(2)
    err = capfd.readouterr().err
    assert "fovgym: pool" in err and "2/2" in err and "━" in err
    assert "done," not in err                        # the bar, not the log lines


def _unique_layout(pool_seed: int) -> dict:
    # a pool no other test builds: its layouts are not in any cache yet
    return {"layout": {"pool_size": 2, "pool_seed": pool_seed}, "rna": {"method": "exact", "resolution": 0.1}}


def test_make_vec_reset_on_cold_layouts_shows_its_progress(no_delay, capfd):
    venv = gym.make_vec(FOVNAV_RANDOM_ID, num_envs=3, vectorization_mode="vector_entry_point",
                        config=_unique_layout(7101))
    venv.reset(seed=0)
    venv.close()
    err = capfd.readouterr().err
    assert "fovgym: layouts of 3 sub-envs" in err and "done, 3/3 sub-envs in" in err


def test_check_env_on_cold_layouts_shows_its_progress(no_delay, capfd):
    env = gym.make(FOVNAV_RANDOM_ID, config=_unique_layout(7102))
    check_env(env.unwrapped, skip_render_check=True)
    env.close()
    assert "fovgym: RNA region and view field of a new random layout" in capfd.readouterr().err


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_the_readme_make_vec_example_shows_progress_on_a_cold_cache(tmp_path):
    # the batched-env example of docs/environments/index.md with fewer sub-envs and layouts: 8 cold layouts take
    # well over DELAY_S
    code = textwrap.dedent("""
        import gymnasium as gym
        import fovgym
        venv = gym.make_vec("fovgym/FovNavRandom-v1", num_envs=32, vectorization_mode="vector_entry_point",
                            config={"layout": {"pool_size": 8}})
        obs, info = venv.reset(seed=0)
    """)
    env = {**os.environ, "FOVGYM_CACHE": str(tmp_path / "cold")}
    env.pop(progress.SWITCH, None)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    assert lines[0] == "fovgym: layouts of 32 sub-envs (RNA region and view field of each new layout) ...", lines
    assert lines[1].startswith("fovgym: layouts of 32 sub-envs") and "done, 32/32 sub-envs in" in lines[1]
    assert len(lines) == 2, lines
    quiet = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**env, "FOVGYM_CACHE": str(tmp_path / "cold2"), progress.SWITCH: "0"}, timeout=300)
    assert quiet.returncode == 0 and quiet.stderr == ""


@pytest.mark.parametrize("width", [60, 80])
def test_the_live_line_keeps_bar_count_and_time_on_a_narrow_terminal(width):
    import io

    from rich.console import Console

    from fovgym.core.progress import _live_progress

    buf = io.StringIO()
    console = Console(file=buf, width=width, force_terminal=True, color_system=None)
    live = _live_progress(console, bar=True)
    live.add_task("fovgym: layout pool of 256 layouts (RNA regions and view fields into the disk cache)",
                  total=256, completed=37)
    console.print(live.get_renderable())
    line = buf.getvalue().splitlines()[0]
    assert len(line) <= width
    assert "━" in line and "37/256" in line and line.rstrip().endswith("0:00:00"), line
    assert "fovgym: layout pool" in line and "…" in line                # the description is what shrinks
