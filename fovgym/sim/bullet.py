"""The one import of PyBullet, and :func:`quietly`, which runs a PyBullet call without the
``pybullet build time: ...`` lines its C module prints (with printf) on import and on
``connect``: they would end up in every command's output and in piped results."""

from __future__ import annotations

import ctypes
import os
import sys
from typing import Any, Callable


def _flush_c_stdout() -> None:
    """Flush the C library's stdout buffer."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def quietly(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``fn(*args, **kwargs)`` with the process's standard output (fd 1) sent to /dev/null."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):           # no real stdout (embedded, closed): call as is
        return fn(*args, **kwargs)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            try:
                return fn(*args, **kwargs)
            finally:
                _flush_c_stdout()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _import() -> Any:
    import pybullet
    return pybullet


p = quietly(_import)
