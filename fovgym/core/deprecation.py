"""Names renamed in fovgym 0.2 (one suffix, ``Config``, for the frozen config dataclasses;
``max_pan_rate`` for ``max_pan_speed``): the old names still resolve for one release, with a
:class:`DeprecationWarning` naming the new one."""

from __future__ import annotations

import importlib
import warnings
from typing import Any, Callable

REMOVAL = "0.3"


def renamed(module: str, names: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` resolving each old name of ``names`` {old: new} to the module's
    new name, with a warning attributed to the caller."""
    def __getattr__(name: str) -> Any:
        if name in names:
            warnings.warn(f"{module}.{name} is now {module}.{names[name]} (fovgym 0.2); the old name goes "
                          f"in fovgym {REMOVAL}", DeprecationWarning, stacklevel=2)
            return getattr(importlib.import_module(module), names[name])
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    return __getattr__
