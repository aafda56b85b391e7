"""The one atomic writer: every file fovgym writes (results, checkpoints, caches, figures,
GIFs, shipped policies) goes through :func:`atomic_write`.

A file is written to a unique temporary name in its own folder (``tempfile.mkstemp``),
flushed and fsynced, then moved over the target with ``os.replace``: a reader sees the old
file or the whole new one, never half of it, and two processes writing one path both end
with a valid file. On any failure the temporary file is removed and the error propagates.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import IO, Any, Callable

import numpy as np


def atomic_write(path: "str | Path", write: Callable[[IO[bytes]], Any]) -> Path:
    """Create or replace ``path`` with what ``write(fh)`` writes into a binary file handle."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_umask())           # mkstemp makes 0600; give the usual file mode
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_bytes_atomic(path: "str | Path", data: bytes) -> Path:
    """Atomically write ``data`` to ``path``."""
    return atomic_write(path, lambda fh: fh.write(data))


def write_text_atomic(path: "str | Path", text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def json_safe(value: Any, digits: int | None = None) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists, tuples as lists
    and non-finite floats as None (strict JSON); with ``digits``, every float rounded to that
    many decimals (a smaller file)."""
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist(), digits)
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return json_safe(value.item(), digits)
    if isinstance(value, float):
        if not math.isfinite(value):
            return None
        return value if digits is None else round(value, digits)
    if isinstance(value, dict):
        return {str(k): json_safe(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v, digits) for v in value]
    return value


def write_json_atomic(path: "str | Path", payload: Any) -> Path:
    """Atomically write ``payload`` as indented strict JSON (see :func:`json_safe`)."""
    return write_text_atomic(path, json.dumps(json_safe(payload), indent=2) + "\n")
