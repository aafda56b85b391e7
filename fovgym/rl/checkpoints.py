"""Checkpoints of an SB3 training run: model zip, VecNormalize stats and the manifest
(:mod:`fovgym.rl.runs`), each written atomically (:func:`fovgym.core.atomic_files.atomic_write`);
the manifest (file names, sizes, SHA-256) comes last, so a half-written checkpoint (no
manifest, or files that do not match it) is never loaded. Also the EvalCallback log, which
SB3 writes in place.

Files of the checkpoint at N steps, in ``checkpoints/``: ``step_<N>.zip``,
``step_<N>.vecnormalize.pkl`` and ``step_<N>.json`` (the manifest).
"""

from __future__ import annotations

import hashlib
import io
import pickle
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fovgym.core.atomic_files import write_bytes_atomic
from fovgym.rl.runs import (
    checkpoint_folder,
    checkpoint_stem,
    manifest_path,
    read_manifest,
    read_manifests,
    write_manifest,
)

MODEL_FILE = "final_model.zip"
STATS_FILE = "vecnormalize.pkl"
EVAL_DIR = "eval"
"""The EvalCallback's folder: ``evaluations.npz`` and the best model so far."""
BEST_MODEL = f"{EVAL_DIR}/best_model.zip"
BEST_STATS = f"{EVAL_DIR}/best_vecnormalize.pkl"
EVAL_LOG = f"{EVAL_DIR}/evaluations.npz"
STATS_SUFFIX = ".vecnormalize.pkl"
"""A checkpoint's (or a shipped policy's) stats file: ``<stem>.vecnormalize.pkl`` beside ``<stem>.zip``."""


def read_eval_log(path: Path) -> dict[str, np.ndarray] | None:
    """The EvalCallback log at ``path``, or None when it is missing or unreadable.

    SB3's EvalCallback writes the log in place with ``np.savez``, so a kill during that
    write leaves a torn file: it is ignored (the history is lost, the run goes on)."""
    try:
        with np.load(path) as data:
            log = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None
    needed = ("timesteps", "results", "ep_lengths")
    return log if all(k in log for k in needed) else None


def model_bytes(model) -> bytes:
    buffer = io.BytesIO()
    model.save(buffer)
    return buffer.getvalue()


def stats_bytes(vec_normalize) -> bytes:
    return pickle.dumps(vec_normalize)


def save_model_and_stats(model, vec_normalize, model_path: Path, stats_path: Path) -> dict[str, dict]:
    """Save both atomically; returns {file name: {bytes, sha256}}."""
    files = {}
    for path, data in ((model_path, model_bytes(model)), (stats_path, stats_bytes(vec_normalize))):
        write_bytes_atomic(path, data)
        files[path.name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    return files


def save_checkpoint(run_dir: Path, model, vec_normalize) -> Path:
    """Checkpoint at ``model.num_timesteps``: model, stats, then the manifest (atomic each)."""
    folder, stem = checkpoint_folder(run_dir), checkpoint_stem(model.num_timesteps)
    files = save_model_and_stats(model, vec_normalize, folder / f"{stem}.zip", folder / f"{stem}{STATS_SUFFIX}")
    write_manifest(run_dir, model.num_timesteps, {"files": files})
    return folder / f"{stem}.zip"


@dataclass(frozen=True)
class Checkpoint:
    """A complete checkpoint: model zip, VecNormalize stats and its step count."""

    model: Path
    stats: Path
    num_timesteps: int


def _complete(manifest_path: Path, manifest: dict) -> Checkpoint | None:
    """The checkpoint of ``manifest`` if its files match it (sizes and SHA-256), else None."""
    try:
        files = manifest["files"]
        stem = manifest_path.stem
        model, stats = manifest_path.with_name(f"{stem}.zip"), manifest_path.with_name(f"{stem}{STATS_SUFFIX}")
        for path in (model, stats):
            data = path.read_bytes()
            entry = files[path.name]
            if len(data) != entry["bytes"] or hashlib.sha256(data).hexdigest() != entry["sha256"]:
                return None
        return Checkpoint(model, stats, int(manifest["num_timesteps"]))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def checkpoint_at(run_dir: Path, num_timesteps: int) -> Checkpoint | None:
    """The complete checkpoint of ``run_dir`` at ``num_timesteps`` steps, or None."""
    path = manifest_path(run_dir, num_timesteps)
    manifest = read_manifest(path)
    return _complete(path, manifest) if manifest is not None else None


def complete_checkpoints(run_dir: Path) -> list[Checkpoint]:
    """The complete checkpoints of ``run_dir`` (half-written ones are skipped), oldest first."""
    found = (_complete(path, manifest) for path, manifest in read_manifests(run_dir))
    return [c for c in found if c is not None]


def latest_checkpoint(run_dir: Path) -> Checkpoint | None:
    """The newest complete checkpoint of ``run_dir`` (half-written ones are skipped), or None."""
    complete = complete_checkpoints(run_dir)
    return complete[-1] if complete else None
