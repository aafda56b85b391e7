"""The one import of PyBullet, without the ``pybullet build time: ...`` line its C module
prints (with printf, to stderr) when it loads, and :func:`quietly`, which runs a PyBullet
call with the process's stdout silenced (``connect`` in GUI mode prints OpenGL details).

The import runs with file descriptors 1 and 2 sent to temporary files; afterwards
everything captured is written back to where it was going, less the banner line, so a
real error or warning printed while PyBullet loads still reaches the user.
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
from typing import Any, Callable

BANNER = b"pybullet build time:"
"""Start of the line PyBullet prints when it loads."""


def _flush_c_stdout() -> None:
    """Flush the C library's stdio buffers."""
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


def without_banner(text: bytes) -> bytes:
    """``text`` less its PyBullet banner lines."""
    return b"".join(line for line in text.splitlines(keepends=True) if not line.startswith(BANNER))


def _import_without_banner() -> Any:
    """``import pybullet`` with fds 1 and 2 captured, then replayed less the banner."""
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        saved = {fd: os.dup(fd) for fd in (1, 2)}
    except (OSError, ValueError):           # no real stdout/stderr: import as is
        import pybullet
        return pybullet
    captured = {fd: tempfile.TemporaryFile() for fd in saved}
    try:
        for fd, file in captured.items():
            os.dup2(file.fileno(), fd)
        try:
            import pybullet
        finally:
            for stream in (sys.stdout, sys.stderr):
                if stream is not None:
                    stream.flush()
            _flush_c_stdout()
            for fd, original in saved.items():
                os.dup2(original, fd)
                os.close(original)
            for fd, file in captured.items():
                file.seek(0)
                rest = memoryview(without_banner(file.read()))
                while rest:
                    rest = rest[os.write(fd, rest):]
    finally:
        for file in captured.values():
            file.close()
    return pybullet


p = _import_without_banner()
