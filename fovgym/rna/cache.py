"""On-disk cache of computed regions, keyed by a content hash, written atomically.

Each entry is one ``.npz`` file holding named arrays plus a SHA-256 checksum of them.
Writes go to a temporary file in the same folder and are moved into place with
``os.replace``, so a reader sees either the old or the whole new file, and two
processes racing on one key both end with a valid entry. A file that fails to load
or whose checksum does not match is treated as absent (and overwritten).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np


def cache_dir() -> Path:
    """``$FOVGYM_CACHE`` or ``$XDG_CACHE_HOME/fovgym`` (default ``~/.cache/fovgym``)."""
    env = os.environ.get("FOVGYM_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "fovgym"


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        arr = np.ascontiguousarray(arrays[name])
        digest.update(name.encode())
        digest.update(str(arr.dtype).encode())
        digest.update(str(arr.shape).encode())
        digest.update(arr.tobytes())
    return digest.hexdigest()


def load(kind: str, key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored under ``kind/key``, or None when missing or corrupt."""
    path = cache_dir() / kind / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError):
        return None
    stored = arrays.pop("__checksum__", None)
    if stored is None or str(stored) != _checksum(arrays):
        return None
    return arrays


def store(kind: str, key: str, arrays: dict[str, np.ndarray]) -> Path | None:
    """Write ``arrays`` under ``kind/key`` atomically; returns the path (None if the
    cache folder is not writable, in which case nothing is cached)."""
    folder = cache_dir() / kind
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{key}.", suffix=".tmp", dir=folder)
    except OSError:
        return None
    path = folder / f"{key}.npz"
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, __checksum__=np.array(_checksum(arrays)), **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)
        return None
    return path
