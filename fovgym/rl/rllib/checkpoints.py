"""Checkpoints of an RLlib run (``fovgym train --engine rllib``), read without Ray.

The checkpoint at N env steps is the folder ``checkpoints/step_<N>/`` (``Algorithm.save_to_path``)
with the manifest ``checkpoints/step_<N>.json`` (:mod:`fovgym.rl.runs`, ``engine: rllib``).
RLlib writes a checkpoint as many files: it is saved into a temporary folder that is then
renamed (atomic on one filesystem), and only a folder with its manifest counts, so a kill
never leaves a half checkpoint that ``--resume`` or ``fovgym eval`` would load.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fovgym.rl.recipe import EngineKind
from fovgym.rl.runs import CONFIG_FILE, checkpoint_folder, checkpoint_stem, read_manifests, write_manifest

MODULE_PATH = Path("learner_group") / "learner" / "rl_module" / "default_policy"
ENV_TO_MODULE_PATH = Path("env_runner") / "env_to_module_connector"
MODULE_TO_ENV_PATH = Path("env_runner") / "module_to_env_connector"
"""Where the RLModule and the connector pipelines sit inside a checkpoint folder."""


@dataclass(frozen=True)
class RLlibCheckpoint:
    """A complete RLlib checkpoint: its folder and env steps."""

    path: Path
    num_timesteps: int


def complete_rllib_checkpoints(run_dir: "str | Path") -> list[RLlibCheckpoint]:
    """Checkpoints of ``run_dir`` with a manifest and their folder, oldest first."""
    found = []
    for manifest, data in read_manifests(run_dir):
        try:
            folder = manifest.with_suffix("")
            if data.get("engine") == EngineKind.RLLIB.value and (folder / MODULE_PATH).is_dir():
                found.append(RLlibCheckpoint(folder, int(data["num_timesteps"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return found


def latest_rllib_checkpoint(run_dir: "str | Path") -> RLlibCheckpoint | None:
    """The newest complete RLlib checkpoint of ``run_dir``, or None."""
    complete = complete_rllib_checkpoints(run_dir)
    return complete[-1] if complete else None


def save_rllib_checkpoint(algo: Any, run_dir: Path, num_timesteps: int, iteration: int) -> Path:
    """Save ``algo`` (an RLlib Algorithm) into a temporary folder, rename it to
    ``checkpoints/step_<N>``, then write the manifest (atomically); returns the folder."""
    folder = checkpoint_folder(run_dir)
    folder.mkdir(parents=True, exist_ok=True)
    stem = checkpoint_stem(num_timesteps)
    final = folder / stem
    tmp = folder / f".{stem}.{os.getpid()}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    algo.save_to_path(str(tmp.resolve()))
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    write_manifest(run_dir, num_timesteps, {"engine": EngineKind.RLLIB.value, "iteration": iteration})
    return final


def is_rllib_run(path: "str | Path") -> bool:
    """Whether ``path`` is a run directory of ``fovgym train --engine rllib`` (its
    ``config.yaml`` says ``engine: rllib``); such a run is loaded by
    :class:`fovgym.rl.rllib.policy.RLlibPolicy` (the ``[ray]`` extra)."""
    config = Path(path) / CONFIG_FILE
    if not Path(path).is_dir() or not config.is_file():
        return False
    try:
        return (yaml.safe_load(config.read_text()) or {}).get("engine") == EngineKind.RLLIB.value
    except yaml.YAMLError:
        return False
