"""The README's quick start runs as written."""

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


def test_readme_commands_match_ci():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text()
    assert "fovgym demo" in text
    test_command = "python -m pytest -q"
    assert test_command in text and test_command in ci
