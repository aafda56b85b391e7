"""The shape of the package's code: no function longer than 80 lines of code."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "fovgym"
MAX_LINES = 80
"""Lines of a function from its ``def`` to its last line, less its docstring and blank lines."""


def function_lengths() -> dict[str, int]:
    """``path:function`` -> its length in lines (see :data:`MAX_LINES`), for every function."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            skip: set[int] = set()
            first = node.body[0]
            docstring = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
            if docstring and isinstance(first.value.value, str):
                skip = set(range(first.lineno, first.end_lineno + 1))
            span = range(node.lineno, node.end_lineno + 1)
            found[f"{path.relative_to(PACKAGE.parent)}:{node.name}"] = sum(
                1 for i in span if i not in skip and lines[i - 1].strip())
    return found


def test_no_function_is_longer_than_80_lines():
    lengths = function_lengths()
    assert len(lengths) > 500                       # the walker sees the package
    long = {name: n for name, n in lengths.items() if n > MAX_LINES}
    assert not long, f"split these where the split names something: {long}"
