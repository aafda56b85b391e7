"""The run directory of ``fovgym train``, for both engines (SB3 and RLlib)::

    config.yaml                 the full config used (after command-line overrides), written first
    checkpoints/step_<N>.json   a checkpoint's manifest at N env steps, written last (atomically);
                                the engine's own files beside it (:mod:`fovgym.rl.checkpoints`,
                                :mod:`fovgym.rl.rllib.checkpoints`)
    summary.json                steps, wall time, steps/s and every command line so far

This module names those files, opens a run directory for training, reads and writes the
manifests and the summary, and holds :class:`TrainResult`, what a training run did. It
imports nothing else of :mod:`fovgym.rl`: the trainers, the study, evaluation, pick and
ship all build on it.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, TypeVar

import yaml

from fovgym.core.atomic_files import write_json_atomic, write_text_atomic

if TYPE_CHECKING:
    from fovgym.rl.recipe import RecipeConfig

CONFIG_FILE = "config.yaml"
SUMMARY_FILE = "summary.json"
CHECKPOINTS = "checkpoints"
DEFAULT_RUNS = Path("runs") / "ppo"
"""Run directories default to ``runs/ppo/<name>`` under the current directory."""

CheckpointT = TypeVar("CheckpointT")


# ---------------------------------------------------------------------------- checkpoints
def checkpoint_stem(num_timesteps: int) -> str:
    """The file stem of the checkpoint at ``num_timesteps`` env steps: ``step_0000012345``
    (zero-padded, so names sort by steps)."""
    return f"step_{int(num_timesteps):010d}"


def checkpoint_folder(run_dir: "str | Path") -> Path:
    """``run_dir/checkpoints``."""
    return Path(run_dir) / CHECKPOINTS


def manifest_path(run_dir: "str | Path", num_timesteps: int) -> Path:
    """The manifest of the checkpoint at ``num_timesteps`` env steps."""
    return checkpoint_folder(run_dir) / f"{checkpoint_stem(num_timesteps)}.json"


def write_manifest(run_dir: "str | Path", num_timesteps: int, fields: dict[str, Any]) -> Path:
    """Write the manifest of the checkpoint at ``num_timesteps`` (atomically; call it after
    the checkpoint's files are complete): ``num_timesteps``, ``fields`` (the engine's) and
    the write time (``time``, s since the epoch)."""
    return write_json_atomic(manifest_path(run_dir, num_timesteps),
                             {"num_timesteps": int(num_timesteps), **fields, "time": time.time()})


def read_manifest(path: Path) -> dict | None:
    """The manifest at ``path``, or None when it is missing, torn or not a JSON object."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def read_manifests(run_dir: "str | Path") -> list[tuple[Path, dict]]:
    """(path, contents) of every readable manifest in ``run_dir/checkpoints``, oldest first
    (unreadable or torn ones are left out). Each engine checks its own files against them."""
    found = ((path, read_manifest(path)) for path in sorted(checkpoint_folder(run_dir).glob("step_*.json")))
    return [(path, data) for path, data in found if data is not None]


# ---------------------------------------------------------------------------- the run
def open_run_dir(cfg: "RecipeConfig", run_dir: "str | Path | None", resume: bool,
                 find_checkpoint: Callable[[Path], CheckpointT | None],
                 kind: str = "") -> tuple[Path, CheckpointT | None]:
    """The run directory (default ``runs/ppo/<name>``) ready for training, with the
    checkpoint to resume from (``find_checkpoint(run_dir)``, None for a fresh run); writes
    the full config first. ``kind`` names the engine's checkpoints in the error (``"RLlib "``).

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint in ``run_dir``.
    """
    run_dir = Path(run_dir) if run_dir is not None else DEFAULT_RUNS / cfg.name
    checkpoint = None
    if resume:
        checkpoint = find_checkpoint(run_dir)
        if checkpoint is None:
            raise FileNotFoundError(f"--resume {run_dir}: no complete {kind}checkpoint in {checkpoint_folder(run_dir)}")
    elif (run_dir / CONFIG_FILE).exists():
        raise FileExistsError(f"{run_dir} already holds a run; pass --resume {run_dir} or another --run-dir")
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(run_dir / CONFIG_FILE, yaml.safe_dump(cfg.to_dict(), sort_keys=False))
    return run_dir, checkpoint


@dataclass
class TrainResult:
    """What a training run did (either engine): steps are env steps, times s.

    Attributes:
        run_dir: the run directory.
        num_timesteps: env steps of the run so far (all resumes).
        steps_this_run: env steps trained by this call.
        wall_time_s: wall time of the training loop of this call.
        resumed_from: the step count resumed from, None for a fresh run.
        iterations: RLlib: one record per training iteration (SB3: none).
        env_runner_restarts: RLlib: env runners restarted over the run (SB3: 0).
    """

    run_dir: Path
    num_timesteps: int
    steps_this_run: int
    wall_time_s: float
    resumed_from: int | None
    iterations: list[dict] = field(default_factory=list)
    env_runner_restarts: int = 0
    quality: dict | None = None
    """The quality check that ended the run (:func:`fovgym.rl.validation.quality_check`), or None."""

    @property
    def steps_per_s(self) -> float:
        return self.steps_this_run / self.wall_time_s if self.wall_time_s > 0 else float("nan")

    def summary(self) -> dict[str, Any]:
        """The entries of ``summary.json`` both engines write (rounded for reading)."""
        return {"num_timesteps": self.num_timesteps, "steps_this_run": self.steps_this_run,
                "wall_time_s": round(self.wall_time_s, 2), "steps_per_s": round(self.steps_per_s, 1),
                "resumed_from": self.resumed_from, **({"quality": self.quality} if self.quality else {})}


def write_summary(run_dir: Path, summary: dict, wall_s: float, command: str | None) -> None:
    """Write ``summary.json`` of a run (atomically): ``summary`` plus the wall time over all
    runs and resumes (s) and every command line so far (the run's provenance)."""
    path = Path(run_dir) / SUMMARY_FILE
    total, commands = wall_s, []
    if path.is_file():
        try:
            old = json.loads(path.read_text())
            total += float(old.get("wall_time_total_s", old.get("wall_time_s", 0.0)))
            commands = list(old.get("commands", []))
        except ValueError:
            pass
    write_json_atomic(path, {**summary, "wall_time_total_s": round(total, 2),
                             "commands": commands + ([command] if command else [])})
