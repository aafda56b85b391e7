"""PPO training with Stable-Baselines3: ``fovgym train --config ppo`` (or
``python agents/train_ppo.py --config ppo``).

Stable-Baselines3 PPO with ``MultiInputPolicy`` on the env's Dict observation, inside
``VecNormalize`` (observations and rewards), with ``n_envs`` envs (:mod:`fovgym.rl.training_envs`).

Run directory (``--run-dir``, default ``runs/ppo/<name>``)::

    config.yaml            the full config used (after command-line overrides)
    checkpoints/           step_<N>.zip, step_<N>.vecnormalize.pkl, step_<N>.json (manifest)
    eval/evaluations.npz   EvalCallback log: timesteps, returns, lengths, successes
    eval/best_model.zip    best evaluation so far, with eval/best_vecnormalize.pkl
    tb/                    TensorBoard logs (``tensorboard --logdir <run>/tb``)
    final_model.zip        the final model, with vecnormalize.pkl (the normalisation stats)
    summary.json           steps, wall time, steps/s, last evaluation, command lines

Every file is written atomically (:mod:`fovgym.rl.checkpoints`). On ``--resume RUN_DIR``
the newest complete checkpoint is loaded (model, stats, step count) and training continues
for the remaining steps of the run's ``total_timesteps``.

Evaluation uses held-out seeds: ``eval.seed``, ``eval.seed + 1``, ... (training episodes
draw their start noise from seeds ``seed + i`` of the training envs), the same seeds at
every evaluation.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

import fovgym  # noqa: F401  (registers the envs)
from fovgym.atomic_files import write_json_atomic, write_text_atomic
from fovgym.rl.checkpoints import (CHECKPOINTS, CONFIG_FILE, MODEL_FILE, STATS_FILE, latest_checkpoint,
                                   read_eval_log, save_checkpoint, save_model_and_stats)
from fovgym.rl.recipe import TrainConfig
from fovgym.rl.training_envs import make_eval_env, make_vec_env

DEFAULT_RUNS = Path("runs") / "ppo"
"""Run directories default to ``runs/ppo/<name>`` under the current directory."""


def _passed(num_timesteps: int, n_envs: int, freq: int) -> bool:
    """Whether the last vec step (``n_envs`` env steps ending at ``num_timesteps``) passed a
    multiple of ``freq`` env steps."""
    return freq > 0 and num_timesteps // freq > (num_timesteps - n_envs) // freq


def _callbacks(cfg: TrainConfig, run_dir: Path, eval_env):
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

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
            save_model_and_stats(self.model, self.model.get_vec_normalize_env(), run_dir / "eval" / "best_model.zip",
                                 run_dir / "eval" / "best_vecnormalize.pkl")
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
            log_path=str(run_dir / "eval"), best_model_save_path=None, deterministic=True,
            callback_on_new_best=SaveBestCallback(), verbose=0))
    return callbacks


@dataclass
class TrainResult:
    """What :func:`train` did: run directory, steps, wall time and throughput."""

    run_dir: Path
    num_timesteps: int
    steps_this_run: int
    wall_time_s: float
    resumed_from: int | None

    @property
    def steps_per_s(self) -> float:
        return self.steps_this_run / self.wall_time_s if self.wall_time_s > 0 else float("nan")


def _build_model(cfg: TrainConfig, venv, run_dir: Path):
    from fovgym.rl.agents import algorithm_class, policy_and_kwargs
    p = cfg.ppo
    policy, extra_policy_kwargs, extra_kwargs = policy_and_kwargs(cfg)
    return algorithm_class(cfg)(
        policy, venv, learning_rate=p.learning_rate, n_steps=p.n_steps,
        batch_size=p.batch_size, n_epochs=p.n_epochs, gamma=p.gamma, gae_lambda=p.gae_lambda,
        clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef, max_grad_norm=p.max_grad_norm,
        policy_kwargs={"net_arch": list(p.net_arch), "log_std_init": p.log_std_init, **extra_policy_kwargs},
        tensorboard_log=str(run_dir / "tb"), seed=cfg.seed, device=cfg.device, verbose=0, **extra_kwargs)


def open_run_dir(cfg: TrainConfig, run_dir: "str | Path | None", resume: bool,
                 find_checkpoint: Callable[[Path], Any], kind: str = "") -> tuple[Path, Any]:
    """The run directory (default ``runs/ppo/<name>``) ready for training, with the
    checkpoint to resume from (``find_checkpoint(run_dir)``, None for a fresh run); writes
    the full config first. Shared by the SB3 and the RLlib trainer.

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint in ``run_dir``.
    """
    run_dir = Path(run_dir) if run_dir is not None else DEFAULT_RUNS / cfg.name
    checkpoint = None
    if resume:
        checkpoint = find_checkpoint(run_dir)
        if checkpoint is None:
            raise FileNotFoundError(f"--resume {run_dir}: no complete {kind}checkpoint in {run_dir / CHECKPOINTS}")
    elif (run_dir / CONFIG_FILE).exists():
        raise FileExistsError(f"{run_dir} already holds a run; pass --resume {run_dir} or another --run-dir")
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(run_dir / CONFIG_FILE, yaml.safe_dump(cfg.to_dict(), sort_keys=False))
    return run_dir, checkpoint


def write_summary(run_dir: Path, summary: dict, wall_s: float, command: str | None) -> None:
    """Write ``summary.json`` of a run (atomically): ``summary`` plus the wall time over all
    runs and resumes (s) and every command line so far (the run's provenance). Shared by the
    SB3 and the RLlib trainer."""
    path = run_dir / "summary.json"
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


def prepare_layouts(cfg: TrainConfig, progress: bool | None = None) -> int:
    """Build the recipe's random-layout pool before training (regions and tracker fields into
    the disk cache, with a progress bar), so that rollouts never stall on a new layout.
    Two worker processes for pools of 64 layouts or more (measured here: 16 layouts take
    5.1 s in one process and 5.9 s with two, spawn costs ~2 s; 256 layouts ~80 s in one).
    Returns the pool size (0 without a pool)."""
    from fovgym.envs.config import config_for
    from fovgym.envs.layout_source import prepare_pool

    env_cfg = config_for(cfg.env.id, cfg.env.scenario, cfg.env.config)
    pool = env_cfg.layout.pool_size if env_cfg.layout is not None else None
    workers = 2 if pool is not None and pool >= 64 else 1
    return prepare_pool(env_cfg, workers=workers, progress=cfg.progress_bar if progress is None else progress)


def train(cfg: TrainConfig, run_dir: str | Path | None = None, resume: bool = False,
          command: str | None = None) -> TrainResult:
    """Train (or, with ``resume``, continue) the run in ``run_dir``; see the module doc.
    ``command`` (the command line, if any) goes into ``summary.json`` (``commands``: one
    entry per run or resume) as the run's provenance.

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint in ``run_dir``.
    """
    from stable_baselines3.common.vec_env import VecNormalize

    run_dir, checkpoint = open_run_dir(cfg, run_dir, resume, latest_checkpoint)

    if cfg.torch_threads > 0:
        import torch
        torch.set_num_threads(cfg.torch_threads)
    prepare_layouts(cfg)
    from fovgym.rl.agents import algorithm_class, norm_obs_keys, wrap_envs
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
            n = cfg.normalize
            venv = VecNormalize(venv, norm_obs=n.norm_obs, norm_reward=n.norm_reward, clip_obs=n.clip_obs,
                                clip_reward=n.clip_reward, gamma=cfg.ppo.gamma, norm_obs_keys=norm_obs_keys(cfg, venv))
            model = _build_model(cfg, venv, run_dir)
        start_steps = int(model.num_timesteps)
        remaining = cfg.total_timesteps - start_steps
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(remaining, callback=_callbacks(cfg, run_dir, eval_env), progress_bar=cfg.progress_bar,
                        reset_num_timesteps=checkpoint is None, tb_log_name="PPO")
        wall = time.perf_counter() - t0
        save_checkpoint(run_dir, model, venv)
        save_model_and_stats(model, venv, run_dir / MODEL_FILE, run_dir / STATS_FILE)
        result = TrainResult(run_dir, int(model.num_timesteps), int(model.num_timesteps) - start_steps, wall,
                             start_steps if checkpoint is not None else None)
        summary = {"num_timesteps": result.num_timesteps, "steps_this_run": result.steps_this_run,
                   "wall_time_s": round(wall, 2), "steps_per_s": round(result.steps_per_s, 1),
                   "resumed_from": result.resumed_from, "n_envs": cfg.n_envs, "seed": cfg.seed}
        ev = read_eval_log(run_dir / "eval" / "evaluations.npz")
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

