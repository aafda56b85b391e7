"""The import paths of fovgym 0.1 that moved into the layer packages in 0.2.

``import fovgym.camera``, ``from fovgym.rna import exact_rna`` and the other old paths
keep working for one release: each old name is a thin module that re-exports the new
module's names and warns once, with a :class:`DeprecationWarning` that names the new path
(attributed to the importing line). One finder on ``sys.meta_path`` serves every old path
and its submodules (``fovgym.rna.exact``), so no file is left at the old place. The
package's own code imports only the new paths.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

REMOVAL = "0.3"
"""The release that drops the old paths."""

MOVED: dict[str, str] = {
    "fovgym.errors": "fovgym.core.errors",
    "fovgym.angles": "fovgym.core.angles",
    "fovgym.atomic_files": "fovgym.core.atomic_files",
    "fovgym.cache": "fovgym.core.cache",
    "fovgym.progress": "fovgym.core.progress",
    "fovgym.timing": "fovgym.core.timing",
    "fovgym.resources": "fovgym.core.resources",
    "fovgym.schema": "fovgym.core.schema",
    "fovgym.camera": "fovgym.geometry.camera",
    "fovgym.visibility": "fovgym.geometry.visibility",
    "fovgym.detection": "fovgym.geometry.detection",
    "fovgym.scenario": "fovgym.geometry.scenario",
    "fovgym.rna": "fovgym.geometry.rna",
    "fovgym.motion": "fovgym.sim.motion",
    "fovgym.paths": "fovgym.control.paths",
    "fovgym.tracking": "fovgym.control.tracking",
    "fovgym.planners.follower": "fovgym.control.follower",
    "fovgym.drift": "fovgym.testing.drift",
    "fovgym.shield.check": "fovgym.testing.shield_check",
    "fovgym.shield.streams": "fovgym.testing.action_streams",
    "fovgym.region_maps": "fovgym.figures.region_maps",
    "fovgym.video": "fovgym.figures.video",
    "fovgym.bench_train": "fovgym.bench.train",
    "fovgym.rl.commands": "fovgym.cli.commands",
}
"""Old dotted path -> new dotted path (a package's submodules follow it)."""


def new_path(old: str) -> str | None:
    """The new dotted path of an old module path (or of a submodule of an old package), or None."""
    head = old
    while head:
        if head in MOVED:
            return MOVED[head] + old[len(head):]
        head = head.rpartition(".")[0]
    return None


class _MovedModule(types.ModuleType):
    """An old path: every attribute is read from the new module."""

    def __getattr__(self, name: str):
        if name.startswith("__") or "_fovgym_target" not in self.__dict__:
            raise AttributeError(name)
        return getattr(importlib.import_module(self.__dict__["_fovgym_target"]), name)

    def __dir__(self) -> list[str]:
        return dir(importlib.import_module(self.__dict__["_fovgym_target"]))


class _MovedLoader(importlib.abc.Loader):
    def __init__(self, target: str) -> None:
        self.target = target

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = _MovedModule(spec.name)
        module.__dict__["_fovgym_target"] = self.target
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        target = importlib.import_module(self.target)
        module.__doc__ = f"Moved to :mod:`{self.target}` (this path goes in fovgym {REMOVAL})."
        if hasattr(target, "__path__"):
            module.__path__ = []          # submodules come through the finder as well
        warnings.warn(f"{module.__name__} moved to {self.target} in fovgym 0.2; the old path goes in "
                      f"fovgym {REMOVAL}: import {self.target} instead", DeprecationWarning, stacklevel=2)


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of :data:`MOVED` (and only those)."""

    def find_spec(self, fullname: str, path, target=None) -> importlib.machinery.ModuleSpec | None:
        new = new_path(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _MovedLoader(new))


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())


def old_attribute(name: str):
    """``fovgym.<name>`` for an old top-level module name (``fovgym.camera``), imported through
    the old path so that it warns; raises AttributeError for any other name."""
    old = f"fovgym.{name}"
    if old in MOVED:
        if old in sys.modules:
            return sys.modules[old]
        with warnings.catch_warnings(record=True) as caught:     # re-issued at the caller's line
            warnings.simplefilter("always")
            module = importlib.import_module(old)
        for w in caught:
            warnings.warn(w.message, w.category, stacklevel=3)
        return module
    raise AttributeError(f"module 'fovgym' has no attribute {name!r}")
