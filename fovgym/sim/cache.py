"""Cache folder for generated simulator assets (URDFs, OBJ meshes, PNG textures).

The folder is ``$FOVGYM_CACHE`` if set, else ``$XDG_CACHE_HOME/fovgym`` (default
``~/.cache/fovgym``). Files are named by a hash of a key that determines their content
(the parameters and a format version) and written atomically (temporary file +
``os.replace``), so parallel processes never read a half-written file.
"""

from __future__ import annotations

import hashlib
import os
import struct
import tempfile
import zlib
from pathlib import Path
from typing import Callable

import numpy as np


def cache_dir(sub: str) -> Path:
    """The cache sub-folder ``sub`` (created on demand)."""
    root = os.environ.get("FOVGYM_CACHE")
    if root:
        base = Path(root)
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fovgym"
    folder = base / sub
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def cached_file(sub: str, stem: str, suffix: str, key: str, make: Callable[[], bytes]) -> Path:
    """Path of ``<cache>/<sub>/<stem>-<hash of key>.<suffix>``; ``make()`` gives the
    content and runs only when the file is missing. ``key`` must describe the content
    completely (parameters and a format version)."""
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    path = cache_dir(sub) / f"{stem}-{digest}.{suffix}"
    if path.exists():
        return path
    content = make()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{stem}-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(content)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def png_bytes(rgb: np.ndarray) -> bytes:
    """Encode an (H, W, 3) uint8 image as PNG (8-bit RGB, no filtering)."""
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb: expected an (H, W, 3) uint8 array, got {rgb.dtype} {rgb.shape}")
    h, w, _ = rgb.shape
    rows = np.concatenate([np.zeros((h, 1), np.uint8), rgb.reshape(h, 3 * w)], axis=1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b""))
