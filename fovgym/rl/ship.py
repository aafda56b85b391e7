"""Ship a trained PPO policy inside the package (``fovgym/policies/``):
``python agents/ship_policy.py RUN_DIR --name NAME --which step:N``.

Writes ``<NAME>.zip`` (the model without its optimizer state, which only training needs),
``<NAME>.vecnormalize.pkl`` (the observation normalisation stats) and ``<NAME>.yaml``: the
env settings it was trained with (read by :mod:`fovgym.rl.policy`) and where it came from
(run directory, which model, step count, seed, wall time, the training command lines), each
file atomically.

``which`` picks the model: ``final`` (final_model.zip), ``best`` (eval/best_model.zip: the
best held-out evaluation), ``latest`` (the newest complete checkpoint) or ``step:N`` (the
complete checkpoint at N steps, e.g. one picked on validation seeds by :mod:`fovgym.rl.pick`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3 import PPO

from fovgym.core.atomic_files import write_bytes_atomic, write_text_atomic
from fovgym.rl.checkpoints import (
    BEST_MODEL,
    BEST_STATS,
    MODEL_FILE,
    STATS_FILE,
    STATS_SUFFIX,
    checkpoint_at,
    latest_checkpoint,
    model_bytes,
)
from fovgym.rl.policy import SHIPPED
from fovgym.rl.runs import CONFIG_FILE, SUMMARY_FILE


def _pick(run_dir: Path, which: str) -> tuple[Path, Path]:
    """(model, stats) of ``which``: final, best, latest or ``step:N`` (the checkpoint at N steps)."""
    if which == "final":
        return run_dir / MODEL_FILE, run_dir / STATS_FILE
    if which == "best":
        return run_dir / BEST_MODEL, run_dir / BEST_STATS
    if which == "latest":
        found = latest_checkpoint(run_dir)
        if found is None:
            raise FileNotFoundError(f"{run_dir}: no complete checkpoint")
        return found.model, found.stats
    kind, _, steps = which.partition(":")
    if kind != "step" or not steps.isdigit():
        raise ValueError(f"--which: expected final, best, latest or step:N, got {which!r}")
    found = checkpoint_at(run_dir, int(steps))
    if found is None:
        raise FileNotFoundError(f"{run_dir}: no complete checkpoint at {int(steps)} steps")
    return found.model, found.stats


def ship(run_dir: Path, name: str, which: str = "best", out: Path = SHIPPED, notes: str = "",
         display_name: str | None = None) -> dict[str, Any]:
    """Copy the chosen model of ``run_dir`` into ``out`` as ``name``; returns the provenance.
    ``display_name`` (e.g. ``PPO, RNA channel``) names it in tables and figures."""
    model_path, stats_path = _pick(run_dir, which)
    for path in (model_path, stats_path):
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (pick another --which)")
    model = PPO.load(str(model_path), device="cpu")
    optimizer = model.policy.optimizer
    model.policy.optimizer = type(optimizer)(model.policy.parameters(), **optimizer.defaults)   # empty state
    config = yaml.safe_load((run_dir / CONFIG_FILE).read_text())
    summary_path = run_dir / SUMMARY_FILE
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    provenance = {
        **({"display_name": display_name} if display_name else {}),
        "env": config["env"],
        "trained": {"run_dir": str(run_dir), "model": which, "num_timesteps": int(model.num_timesteps),
                    "seed": config.get("seed"), "n_envs": config.get("n_envs"),
                    "commands": summary.get("commands") or [f"(not recorded) fovgym train "
                                                            f"--run-dir {run_dir} --config <the run's config.yaml>"],
                    **({k: summary[k] for k in ("wall_time_total_s", "steps_per_s") if k in summary}),
                    "notes": notes},
        "ppo": config.get("ppo", {}),
    }
    out.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(out / f"{name}.zip", model_bytes(model))
    write_bytes_atomic(out / f"{name}{STATS_SUFFIX}", Path(stats_path).read_bytes())
    write_text_atomic(out / f"{name}.yaml", yaml.safe_dump(provenance, sort_keys=False))
    return provenance

