"""The README's quick start runs as written, and its set-up lines are the ones CI runs."""

from __future__ import annotations

import re

from support import REPO

README = REPO / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_quick_start_runs():
    blocks = python_blocks()
    assert blocks, "the README must hold a python quick start"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["reg"].contains([[1.0, 1.0]])[0]
    assert min(namespace["left"], namespace["right"], namespace["top"], namespace["bottom"]) >= 0


SET_UP = ('python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[train]" && fovgym demo',
          'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[dev]" && python -m pytest -q -n auto')
"""The README's two set-up lines: install and run the main job; install and run the tests."""


def test_readme_commands_match_ci():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text().splitlines()
    for line in SET_UP:
        assert f"```bash\n{line}\n```" in text, line
    assert 'pip install -e ".[dev]"' in ci and "python -m pytest -q -n auto" in ci    # the second line, as CI runs it


def test_readme_quick_start_shows_the_v2_ids():
    env_blocks = [b for b in python_blocks() if "gym.make(" in b]
    assert env_blocks and '"fovgym/FovNav-v2"' in env_blocks[0]
    assert 'info["visible"]' in env_blocks[0] and 'obs["scan"]' in env_blocks[0]
