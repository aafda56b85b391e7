"""PPO with RLlib (new API stack): ``fovgym train --engine rllib`` (the ``[ray]`` extra).

The env runners (Ray actors; ``rllib.num_env_runners``, each stepping
``rllib.num_envs_per_env_runner`` envs) make the registered env id with ``gym.make_vec``
(the id is given as ``fovgym:<id>``, so each runner imports fovgym and registers the ids;
each env creates its PyBullet client inside the runner). The Dict observation is
flattened by RLlib's ``FlattenObservations`` env-to-module connector, followed (with
``rllib.normalize_obs``) by its ``MeanStdFilter``. The PPO hyperparameters are the
recipe's ``ppo`` section under RLlib's names (``lr``, ``gamma``, ``lambda_``,
``clip_param``, ``entropy_coeff``, ``vf_loss_coeff``, ``grad_clip``, ``num_epochs``,
``minibatch_size`` = ``ppo.batch_size``, ``fcnet_hiddens`` = ``ppo.net_arch``); one
iteration samples ``rllib.train_batch_size`` env steps. Not mapped: ``log_std_init``,
reward normalisation (``normalize``) and the in-training evaluation (``eval``): evaluate
with ``fovgym eval RUN_DIR``.

A crashed env runner is restarted (``rllib.restart_failed_env_runners``, up to
``rllib.max_num_env_runner_restarts``) and sampling goes on with the healthy ones.

Run directory (``--run-dir``, default ``runs/ppo/<name>``)::

    config.yaml                 the full config (engine: rllib)
    checkpoints/step_<N>/       RLlib checkpoint (Algorithm.save_to_path) at N env steps
    checkpoints/step_<N>.json   its manifest, written last (atomically)
    summary.json                steps, wall time, steps/s, iterations, env runner restarts

RLlib writes a checkpoint as many files: it is saved into a temporary folder that is then
renamed (atomic on one filesystem) and only a checkpoint with its manifest counts, so a
kill never leaves a half checkpoint that ``--resume`` would load. ``--resume RUN_DIR``
restores the newest complete checkpoint and trains on to ``total_timesteps``.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np
import yaml

from fovgym.atomic_files import write_json_atomic
from fovgym.rl.checkpoints import CHECKPOINTS, CONFIG_FILE
from fovgym.rl.policy import is_rllib_run  # noqa: F401  (re-exported)
from fovgym.rl.recipe import EngineKind, TrainConfig
from fovgym.rl.train import open_run_dir, write_summary

MODULE_PATH = Path("learner_group") / "learner" / "rl_module" / "default_policy"
ENV_TO_MODULE_PATH = Path("env_runner") / "env_to_module_connector"
MODULE_TO_ENV_PATH = Path("env_runner") / "module_to_env_connector"


# ---------------------------------------------------------------------------- checkpoints
@dataclass(frozen=True)
class RLlibCheckpoint:
    """A complete RLlib checkpoint: its folder and env steps."""

    path: Path
    num_timesteps: int


def complete_rllib_checkpoints(run_dir: "str | Path") -> list[RLlibCheckpoint]:
    """Checkpoints of ``run_dir`` with a manifest and their folder, oldest first."""
    found = []
    for manifest in sorted((Path(run_dir) / CHECKPOINTS).glob("step_*.json")):
        try:
            data = json.loads(manifest.read_text())
            folder = manifest.with_suffix("")
            if data.get("engine") == EngineKind.RLLIB.value and (folder / MODULE_PATH).is_dir():
                found.append(RLlibCheckpoint(folder, int(data["num_timesteps"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return found


def latest_rllib_checkpoint(run_dir: "str | Path") -> RLlibCheckpoint | None:
    complete = complete_rllib_checkpoints(run_dir)
    return complete[-1] if complete else None


def _save_checkpoint(algo, run_dir: Path, num_timesteps: int, iteration: int) -> Path:
    """Save into a temporary folder, rename it, then write the manifest (atomically)."""
    folder = run_dir / CHECKPOINTS
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"step_{num_timesteps:010d}"
    final = folder / stem
    tmp = folder / f".{stem}.{os.getpid()}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    algo.save_to_path(str(tmp.resolve()))
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    write_json_atomic(folder / f"{stem}.json", {"engine": EngineKind.RLLIB.value, "num_timesteps": num_timesteps,
                                                "iteration": iteration, "time": time.time()})
    return final


# ---------------------------------------------------------------------------- config
def _env_to_module(normalize: bool) -> Callable:
    def build(env, spaces, device):
        from ray.rllib.connectors.env_to_module import FlattenObservations, MeanStdFilter
        return [FlattenObservations(), MeanStdFilter()] if normalize else [FlattenObservations()]
    return build


def algorithm_config(cfg: TrainConfig):
    """The RLlib ``PPOConfig`` of a recipe (see the module doc)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    r, p = cfg.rllib, cfg.ppo
    return (PPOConfig()
            .environment(f"fovgym:{cfg.env.id}", env_config=cfg.env.make_kwargs())
            .env_runners(num_env_runners=r.num_env_runners, num_envs_per_env_runner=r.num_envs_per_env_runner,
                         num_cpus_per_env_runner=r.cpus_per_env_runner, sample_timeout_s=r.sample_timeout_s,
                         env_to_module_connector=_env_to_module(r.normalize_obs))
            .training(lr=p.learning_rate, gamma=p.gamma, lambda_=p.gae_lambda, clip_param=p.clip_range,
                      entropy_coeff=p.ent_coef, vf_loss_coeff=p.vf_coef, grad_clip=p.max_grad_norm,
                      num_epochs=p.n_epochs, minibatch_size=p.batch_size,
                      train_batch_size_per_learner=r.train_batch_size)
            .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(p.net_arch)))
            .fault_tolerance(restart_failed_env_runners=r.restart_failed_env_runners,
                             max_num_env_runner_restarts=r.max_num_env_runner_restarts)
            .debugging(seed=cfg.seed))


# ---------------------------------------------------------------------------- training
@dataclass
class RLlibTrainResult:
    """What :func:`train_rllib` did (steps are env steps; times in s)."""

    run_dir: Path
    num_timesteps: int
    steps_this_run: int
    wall_time_s: float
    resumed_from: int | None
    iterations: list = field(default_factory=list)
    env_runner_restarts: int = 0

    @property
    def steps_per_s(self) -> float:
        return self.steps_this_run / self.wall_time_s if self.wall_time_s > 0 else float("nan")


IterationCallback = Callable[[Any, int, dict], None]
"""Called after each iteration with (algorithm, iteration, its result dict)."""


def _sampled(result: dict) -> int:
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED
    return int(result.get(ENV_RUNNER_RESULTS, {}).get(NUM_ENV_STEPS_SAMPLED, 0))


def _restarts(algo) -> int:
    return int(algo.env_runner_group.num_remote_worker_restarts())


def train_rllib(cfg: TrainConfig, run_dir: "str | Path | None" = None, resume: bool = False,
                command: str | None = None, address: str | None = None,
                on_iteration: IterationCallback | None = None) -> RLlibTrainResult:
    """Train (or, with ``resume``, continue) an RLlib PPO run in ``run_dir``; see the module
    doc. Starts a local Ray instance unless one is running or ``address`` names a cluster
    (and shuts down only what it started).

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint.
    """
    from fovgym.rl.study import require_ray
    ray = require_ray("fovgym train --engine rllib")

    run_dir, checkpoint = open_run_dir(cfg, run_dir, resume, latest_rllib_checkpoint, kind="RLlib ")

    started_here = not ray.is_initialized()
    t_init = time.perf_counter()
    if started_here:
        ray.init(**({"address": address} if address else {}), include_dashboard=False, log_to_driver=False)
    ray_init_s = time.perf_counter() - t_init
    algo = None
    try:
        t_build = time.perf_counter()
        algo = algorithm_config(cfg).build_algo()
        if checkpoint is not None:
            algo.restore_from_path(str(checkpoint.path.resolve()))
        build_s = time.perf_counter() - t_build
        steps = checkpoint.num_timesteps if checkpoint is not None else 0
        start = steps
        iterations = []
        t0 = time.perf_counter()
        while steps < cfg.total_timesteps:
            t_it = time.perf_counter()
            result = algo.train()
            sampled = _sampled(result)
            before, steps = steps, steps + sampled
            iterations.append({"iteration": len(iterations) + 1, "env_steps": sampled,
                               "time_s": round(time.perf_counter() - t_it, 3),
                               "env_runner_restarts": _restarts(algo)})
            if on_iteration is not None:
                on_iteration(algo, len(iterations), result)
            if steps // cfg.checkpoint_freq > before // cfg.checkpoint_freq and steps < cfg.total_timesteps:
                _save_checkpoint(algo, run_dir, steps, len(iterations))
            if sampled == 0:
                raise RuntimeError("an RLlib iteration sampled no env steps (no healthy env runner?)")
        wall = time.perf_counter() - t0
        if steps > start or checkpoint is None:
            _save_checkpoint(algo, run_dir, steps, len(iterations))
        result = RLlibTrainResult(run_dir, steps, steps - start, wall, start if checkpoint is not None else None,
                                  iterations, _restarts(algo))
        healthy = int(algo.env_runner_group.num_healthy_remote_workers())
    finally:
        if algo is not None:
            algo.stop()
        if started_here:
            ray.shutdown()
    summary = {"engine": EngineKind.RLLIB.value, "num_timesteps": result.num_timesteps,
               "steps_this_run": result.steps_this_run, "wall_time_s": round(wall, 2),
               "steps_per_s": round(result.steps_per_s, 1), "resumed_from": result.resumed_from,
               "ray_init_s": round(ray_init_s, 2), "build_s": round(build_s, 2),
               "num_env_runners": cfg.rllib.num_env_runners,
               "num_envs_per_env_runner": cfg.rllib.num_envs_per_env_runner, "seed": cfg.seed,
               "iterations": iterations, "env_runner_restarts": result.env_runner_restarts,
               "healthy_env_runners": healthy}
    write_summary(run_dir, summary, wall, command)
    return result


# ---------------------------------------------------------------------------- the policy
class RLlibPolicy:
    """A trained RLlib PPO policy for :mod:`fovgym.rl.evaluate`: the run's RLModule and its
    env-to-module connectors (flattening, and the observation filter with its training
    statistics, frozen), acting deterministically (the mean action), actions normalised and
    clipped as in training (the module-to-env connectors).

    Args:
        run_dir: an RLlib run directory (newest complete checkpoint) or a checkpoint folder.
    """

    def __init__(self, run_dir: "str | Path"):
        from ray.rllib.connectors.connector_pipeline_v2 import ConnectorPipelineV2
        from ray.rllib.connectors.env_to_module.env_to_module_pipeline import EnvToModulePipeline
        from ray.rllib.connectors.env_to_module.mean_std_filter import MeanStdFilter
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(run_dir)
        if (path / MODULE_PATH).is_dir():
            folder, config = path, path.parent.parent / CONFIG_FILE
        else:
            found = latest_rllib_checkpoint(path)
            if found is None:
                raise FileNotFoundError(f"{path}: no complete RLlib checkpoint")
            folder, config = found.path, path / CONFIG_FILE
        self.checkpoint = folder
        self.env = dict((yaml.safe_load(config.read_text()) or {}).get("env", {})) if config.is_file() else {}
        self.module = RLModule.from_checkpoint(str((folder / MODULE_PATH).resolve()))
        self.env_to_module = EnvToModulePipeline.from_checkpoint(str((folder / ENV_TO_MODULE_PATH).resolve()))
        for piece in self.env_to_module.connectors:
            if isinstance(piece, MeanStdFilter):
                piece._update_stats = False      # evaluation must not move the training statistics
        self.module_to_env = ConnectorPipelineV2.from_checkpoint(str((folder / MODULE_TO_ENV_PATH).resolve()))
        self._spaces: tuple | None = None

    def check_env(self, env: gym.Env) -> None:
        """Raise ValueError when the env's flattened observation or actions differ from training."""
        want = int(np.prod(self.module.observation_space.shape))
        have = gym.spaces.flatdim(env.observation_space)
        if want != have or self.module.action_space.shape != env.action_space.shape:
            raise ValueError(f"{self.checkpoint}: trained on a {want}-number observation and actions "
                             f"{self.module.action_space.shape}, the env has {have} and {env.action_space.shape}; "
                             "evaluate it with the observation config it was trained with")
        self._spaces = (env.observation_space, env.action_space)

    def reset(self) -> None:
        """Nothing to forget between episodes (an MLP policy)."""

    def act(self, obs: Any) -> np.ndarray:
        import torch
        from ray.rllib.env.single_agent_episode import SingleAgentEpisode

        if self._spaces is None:
            raise RuntimeError("RLlibPolicy.act before check_env(env)")
        episode = SingleAgentEpisode(observations=[obs], observation_space=self._spaces[0],
                                     action_space=self._spaces[1])
        shared: dict = {}
        batch = self.env_to_module(rl_module=self.module, episodes=[episode], explore=False, shared_data=shared,
                                   batch={})
        with torch.no_grad():
            out = self.module.forward_inference(batch)
        out = self.module_to_env(rl_module=self.module, batch=dict(out), episodes=[episode], explore=False,
                                 shared_data=shared)
        return np.asarray(out["actions_for_env"][0], dtype=np.float32)


__all__ = ["RLlibCheckpoint", "RLlibPolicy", "RLlibTrainResult", "algorithm_config", "complete_rllib_checkpoints",
           "is_rllib_run", "latest_rllib_checkpoint", "train_rllib"]
