"""PPO training with Stable-Baselines3: ``fovgym train --config ppo`` (the default recipe,
FovNavRandom-v2; ``agents/ppo_sb3.py`` is a readable copy of the core of it).

Stable-Baselines3 PPO with ``MultiInputPolicy`` on the env's Dict observation, inside
``VecNormalize`` (observations and rewards), with ``n_envs`` envs (:mod:`fovgym.rl.training_envs`);
the model and the wrappers of the envs from the recipe (:mod:`fovgym.rl.sb3_model`).

Run directory (``--run-dir``, default ``runs/ppo/<name>``)::

    config.yaml            the full config used (after command-line overrides)
    checkpoints/           step_<N>.zip, step_<N>.vecnormalize.pkl, step_<N>.json (manifest)
    eval/evaluations.npz   EvalCallback log: timesteps, returns, lengths, successes
    eval/best_model.zip    best evaluation so far, with eval/best_vecnormalize.pkl
    tb/                    TensorBoard logs (``tensorboard --logdir <run>/tb``)
    final_model.zip        the final model, with vecnormalize.pkl (the normalisation stats)
    summary.json           steps, wall time, steps/s, last evaluation, command lines
    bc_start.json          with ``agent.bc_start``: the planner's steps and the fits
                           (:mod:`fovgym.rl.bc_start`), written before PPO's first update

Every file is written atomically (:mod:`fovgym.rl.checkpoints`; the layout shared with the
RLlib engine: :mod:`fovgym.rl.runs`). On ``--resume RUN_DIR``
the newest complete checkpoint is loaded (model, stats, step count) and training continues
for the remaining steps of the run's ``total_timesteps``.

Evaluation uses held-out seeds: ``eval.seed``, ``eval.seed + 1``, ... (training episodes
draw their start noise from seeds ``seed + i`` of the training envs), the same seeds at
every evaluation.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.vec_env import VecNormalize

import fovgym  # noqa: F401  (registers the envs)
from fovgym.core.atomic_files import write_json_atomic
from fovgym.envs.config import config_for
from fovgym.envs.layout_source import prepare_pool
from fovgym.rl.bc_start import bc_start
from fovgym.rl.checkpoints import (
    BEST_MODEL,
    BEST_STATS,
    EVAL_DIR,
    EVAL_LOG,
    MODEL_FILE,
    STATS_FILE,
    latest_checkpoint,
    read_eval_log,
    save_checkpoint,
    save_model_and_stats,
)
from fovgym.rl.recipe import RecipeConfig
from fovgym.rl.runs import CHECKPOINTS, TrainResult, open_run_dir, write_summary
from fovgym.rl.sb3_model import algorithm_class, build_model, normalize_envs, wrap_envs
from fovgym.rl.training_envs import make_eval_env, make_vec_env
from fovgym.rl.validation import QUALITY_EPISODES, SB3Actor, final_quality

BC_START_FILE = "bc_start.json"
"""The BC start's record (``agent.bc_start``: :func:`fovgym.rl.bc_start.bc_start`), kept
across resumes and copied into ``summary.json``."""


def _passed(num_timesteps: int, n_envs: int, freq: int) -> bool:
    """Whether the last vec step (``n_envs`` env steps ending at ``num_timesteps``) passed a
    multiple of ``freq`` env steps."""
    return freq > 0 and num_timesteps // freq > (num_timesteps - n_envs) // freq


def _callbacks(cfg: RecipeConfig, run_dir: Path, eval_env):
    class AtomicCheckpointCallback(CheckpointCallback):
        """CheckpointCallback that saves model + VecNormalize stats atomically with a manifest,
        each time the total step count passes a multiple of ``checkpoint_freq`` (so a resumed
        run keeps the same schedule)."""

        def _on_step(self) -> bool:
            if _passed(self.num_timesteps, self.model.n_envs, cfg.checkpoint_freq):
                path = save_checkpoint(run_dir, self.model, self.model.get_vec_normalize_env())
                if self.verbose >= 1:
                    print(f"checkpoint {path}")
            return True

    class SaveBestCallback(BaseCallback):
        """callback_on_new_best: the best model and its stats, atomically."""

        def _on_step(self) -> bool:
            save_model_and_stats(self.model, self.model.get_vec_normalize_env(), run_dir / BEST_MODEL,
                                 run_dir / BEST_STATS)
            return True

    class HeldOutEvalCallback(EvalCallback):
        """EvalCallback on the same held-out seeds each time; keeps the log across resumes."""

        def _init_callback(self) -> None:
            super()._init_callback()
            log = Path(f"{self.log_path}.npz") if self.log_path else None    # np.savez adds .npz
            old = read_eval_log(log) if log is not None else None
            if old is not None:
                # keep the evaluations up to the checkpoint we resumed from: later ones
                # happened after it and are lost with the rest of that progress
                keep = old["timesteps"] <= self.model.num_timesteps
                self.evaluations_timesteps = list(old["timesteps"][keep])
                self.evaluations_results = [list(r) for r in old["results"][keep]]
                self.evaluations_length = [list(r) for r in old["ep_lengths"][keep]]
                if "successes" in old:
                    self.evaluations_successes = [list(r) for r in old["successes"][keep]]

        def _on_step(self) -> bool:
            # evaluate when the total step count passes a multiple of eval.freq (eval_freq=1
            # below makes the parent evaluate whenever it is called)
            if not _passed(self.num_timesteps, self.model.n_envs, cfg.eval.freq):
                return True
            self.eval_env.env_method("restart")
            return super()._on_step()

    callbacks = [AtomicCheckpointCallback(cfg.checkpoint_freq, str(run_dir / CHECKPOINTS))]
    if cfg.eval.freq > 0:
        callbacks.append(HeldOutEvalCallback(
            eval_env, n_eval_episodes=cfg.eval.episodes, eval_freq=1,
            log_path=str(run_dir / EVAL_DIR), best_model_save_path=None, deterministic=True,
            callback_on_new_best=SaveBestCallback(), verbose=0))
    return callbacks


def prepare_layouts(cfg: RecipeConfig, progress: bool | None = None) -> int:
    """Build the recipe's random-layout pool before training (regions and tracker fields into
    the disk cache, with a progress bar), so that rollouts never stall on a new layout.
    Two worker processes for pools of 64 layouts or more (measured here: 16 layouts take
    5.1 s in one process and 5.9 s with two, spawn costs ~2 s; 256 layouts ~80 s in one).
    Returns the pool size (0 without a pool)."""
    env_cfg = config_for(cfg.env.id, cfg.env.scenario, cfg.env.config)
    pool = env_cfg.layout.pool_size if env_cfg.layout is not None else None
    workers = 2 if pool is not None and pool >= 64 else 1
    return prepare_pool(env_cfg, workers=workers, progress=cfg.progress_bar if progress is None else progress)


def train(cfg: RecipeConfig, run_dir: str | Path | None = None, resume: bool = False,
          command: str | None = None, quality_episodes: int = QUALITY_EPISODES) -> TrainResult:
    """Train (or, with ``resume``, continue) the run in ``run_dir``; see the module doc.
    ``command`` (the command line, if any) goes into ``summary.json`` (``commands``: one
    entry per run or resume) as the run's provenance. With ``quality_episodes`` > 0 the run
    ends with :func:`quality_check` (``summary.json``'s ``quality``; ``TrainResult.quality``).

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint in ``run_dir``.
    """
    run_dir, checkpoint = open_run_dir(cfg, run_dir, resume, latest_checkpoint)

    if cfg.torch_threads > 0:
        torch.set_num_threads(cfg.torch_threads)
    prepare_layouts(cfg)
    venv = make_vec_env(cfg)
    eval_env = make_eval_env(cfg) if cfg.eval.freq > 0 else None
    venv, eval_env = wrap_envs(cfg, venv, eval_env)
    try:
        if checkpoint is not None:
            venv = VecNormalize.load(str(checkpoint.stats), venv)
            venv.training = True
            model = algorithm_class(cfg).load(str(checkpoint.model), env=venv, device=cfg.device,
                             tensorboard_log=str(run_dir / "tb"))
        else:
            venv = normalize_envs(cfg, venv)
            model = build_model(cfg, venv, run_dir / "tb")
            if cfg.agent.bc_start.steps > 0:
                write_json_atomic(run_dir / BC_START_FILE, bc_start(cfg, model, venv, cfg.progress_bar))
                save_checkpoint(run_dir, model, venv)     # a resume starts PPO from the fitted policy
        start_steps = int(model.num_timesteps)
        remaining = cfg.total_timesteps - start_steps
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(remaining, callback=_callbacks(cfg, run_dir, eval_env), progress_bar=cfg.progress_bar,
                        reset_num_timesteps=checkpoint is None, tb_log_name="PPO")
        wall = time.perf_counter() - t0
        save_checkpoint(run_dir, model, venv)
        save_model_and_stats(model, venv, run_dir / MODEL_FILE, run_dir / STATS_FILE)
        venv.training = False
        quality = final_quality(cfg, SB3Actor(model, venv), quality_episodes)
        result = TrainResult(run_dir, int(model.num_timesteps), int(model.num_timesteps) - start_steps, wall,
                             start_steps if checkpoint is not None else None, quality=quality)
        summary = {**result.summary(), "n_envs": cfg.n_envs, "seed": cfg.seed}
        if (run_dir / BC_START_FILE).is_file():
            summary["bc_start"] = json.loads((run_dir / BC_START_FILE).read_text(encoding="utf-8"))
        ev = read_eval_log(run_dir / EVAL_LOG)
        if ev is not None and len(ev["timesteps"]):
            summary["last_eval"] = {"timesteps": int(ev["timesteps"][-1]),
                                    "mean_return": float(np.mean(ev["results"][-1])),
                                    **({"success_rate": float(np.mean(ev["successes"][-1]))}
                                       if "successes" in ev else {})}
        write_summary(run_dir, summary, wall, command)
        return result
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()

