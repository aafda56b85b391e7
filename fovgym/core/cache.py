"""The one on-disk cache: computed arrays (exact regions, best-view fields) and generated
files (robot URDFs, meshes, textures), keyed by what determines their content.

The folder is ``$FOVGYM_CACHE`` if set, else ``$XDG_CACHE_HOME/fovgym`` (default
``~/.cache/fovgym``). Writes go through :func:`fovgym.core.atomic_files.atomic_write`, so parallel
processes never read a half-written entry. An array entry is one ``.npz`` holding the
arrays plus a SHA-256 checksum of them; one that fails to load or whose checksum does not
match is treated as absent (and overwritten). When the folder is not writable, arrays are
simply not cached.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from fovgym.core.atomic_files import atomic_write, write_bytes_atomic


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
    """Write ``arrays`` under ``kind/key``; returns the path (None if the cache folder is
    not writable, in which case nothing is cached)."""
    payload = {"__checksum__": np.array(_checksum(arrays)), **arrays}
    try:
        return atomic_write(cache_dir() / kind / f"{key}.npz", lambda fh: np.savez(fh, **payload))
    except OSError:
        return None


def cached_file(kind: str, stem: str, suffix: str, key: str, make: Callable[[], bytes]) -> Path:
    """Path of ``<cache>/<kind>/<stem>-<hash of key>.<suffix>``; ``make()`` gives the
    content and runs only when the file is missing. ``key`` must describe the content
    completely (parameters and a format version)."""
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    path = cache_dir() / kind / f"{stem}-{digest}.{suffix}"
    if path.exists():
        return path
    return write_bytes_atomic(path, make())
