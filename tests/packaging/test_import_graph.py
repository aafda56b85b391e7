"""The import graph of fovgym: no cycles, and imports only downwards between the layers.

Every ``import`` and ``from ... import`` counts, at module level and inside functions; only
imports under ``if TYPE_CHECKING:`` are left out (they never run). The layers, bottom first,
are the ones docs/development.md lists; a module may import its own layer and those below.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "fovgym"

LAYERS: list[tuple[str, ...]] = [
    ("fovgym.core", "fovgym._moved"),
    ("fovgym.geometry",),
    ("fovgym.sim",),
    ("fovgym.control",),
    ("fovgym.layouts", "fovgym.figures"),
    ("fovgym.envs",),
    ("fovgym.planners", "fovgym.shield"),
    ("fovgym.rl",),
    ("fovgym.bench", "fovgym.testing"),
    ("fovgym.cli", "fovgym.__main__"),
]
"""Bottom first: the packages under ``fovgym/`` are the layers (a module belongs to its
package's entry; ``fovgym._moved``, the old import paths, imports nothing of fovgym)."""
PACKAGE_INIT_LAYER = 5
"""``fovgym/__init__.py`` registers the env ids, so it sits with ``fovgym.envs``."""


def _modules() -> dict[str, Path]:
    mods = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


MODULES = _modules()


def _resolve(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return skipped


def imports_of(module: str) -> set[str]:
    """The fovgym modules ``module`` imports (its parent packages left out: Python imports
    them first whatever the module does)."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = _type_checking_nodes(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            names = [base] + [f"{base}.{alias.name}" for alias in node.names]
        for name in names:
            if name.split(".")[0] != "fovgym":
                continue
            target = _resolve(name)
            if target and target != module and not module.startswith(target + "."):
                found.add(target)
    return found


GRAPH = {module: imports_of(module) for module in MODULES}


def layer_of(module: str) -> int:
    if module == "fovgym":
        return PACKAGE_INIT_LAYER
    best, depth = None, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and prefix.count(".") > depth:
                best, depth = index, prefix.count(".")
    if best is None:
        raise AssertionError(f"{module} is in no layer of tests/packaging/test_import_graph.py: add it")
    return best


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_walker_sees_function_level_imports_and_skips_type_checking(tmp_path):
    # the walker itself must be able to fail: a cycle hidden in a function is one
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert "fovgym.geometry.camera" in GRAPH["fovgym.geometry.visibility"]
    source = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import fovgym.envs\n"
                       "def f():\n    import fovgym.rl\n")
    skipped = _type_checking_nodes(source)
    kept = [n for n in ast.walk(source) if isinstance(n, ast.Import) and id(n) not in skipped]
    assert [a.name for n in kept for a in n.names] == ["fovgym.rl"]


def test_no_import_cycles():
    assert cycles(GRAPH) == []


def test_every_module_has_a_layer():
    for module in MODULES:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_downwards(module):
    mine = layer_of(module)
    upward = sorted(t for t in GRAPH[module] if layer_of(t) > mine)
    assert not upward, (f"{module} (layer {mine}) imports {upward} from a higher layer: "
                        f"move the shared code down or the caller up")


def test_geometry_imports_neither_pybullet_nor_gymnasium():
    code = ("import sys\n"
            "import fovgym.geometry.camera, fovgym.geometry.visibility, fovgym.geometry.scenario, fovgym.geometry.rna\n"
            "bad = [m for m in ('pybullet', 'gymnasium', 'torch') if m in sys.modules]\n"
            "print(','.join(bad))\n")
    # import the geometry modules without the package's env registration
    out = subprocess.run([sys.executable, "-c", "import sys, types, importlib.util\n"
                          f"spec = importlib.util.spec_from_file_location('fovgym', {str(PACKAGE / '__init__.py')!r}, "
                          f"submodule_search_locations=[{str(PACKAGE)!r}])\n"
                          "pkg = importlib.util.module_from_spec(spec); sys.modules['fovgym'] = pkg\n" + code],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_numba_loads_on_the_first_solve_not_with_the_package():
    # numba costs ~0.3 s to import: `import fovgym` and the geometry modules leave it out,
    # and the first best_view brings it in (the compiled solve, fovgym.geometry.view_kernel)
    code = ("import sys\n"
            "import fovgym, fovgym.geometry.visibility, fovgym.geometry.rna\n"
            "before = 'numba' in sys.modules\n"
            "import numpy as np\n"
            "from fovgym.geometry.scenario import load_scenario\n"
            "sc = load_scenario('paper_sim')\n"
            "fovgym.geometry.visibility.best_view(sc.camera, sc.feature_points(), np.array([2.0, -1.0, 0.4]))\n"
            "print(before, 'numba' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
