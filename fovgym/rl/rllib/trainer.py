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

Checkpoints are written so that a kill never leaves a half one (:mod:`fovgym.rl.rllib.checkpoints`).
``--resume RUN_DIR`` restores the newest complete checkpoint and trains on to ``total_timesteps``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable

from fovgym.core import progress
from fovgym.rl.ray_session import ray_session, require_ray
from fovgym.rl.recipe import EngineKind, RecipeConfig
from fovgym.rl.rllib.checkpoints import latest_rllib_checkpoint, save_rllib_checkpoint
from fovgym.rl.runs import TrainResult, open_run_dir, write_summary
from fovgym.rl.validation import PyBulletValidation, quality_check, validation_config

RAY_COMMAND = "fovgym train --engine rllib"


# ---------------------------------------------------------------------------- config
# Ray is imported inside the functions that use it: the [ray] extra is optional, and
# require_ray says how to install it before anything else happens.
def _env_to_module(normalize: bool) -> Callable:
    def build(env, spaces, device):
        from ray.rllib.connectors.env_to_module import FlattenObservations, MeanStdFilter
        return [FlattenObservations(), MeanStdFilter()] if normalize else [FlattenObservations()]
    return build


def algorithm_config(cfg: RecipeConfig):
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
                      train_batch_size_per_learner=cfg.rllib_batch)
            .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(p.net_arch)))
            .fault_tolerance(restart_failed_env_runners=r.restart_failed_env_runners,
                             max_num_env_runner_restarts=r.max_num_env_runner_restarts)
            .debugging(seed=cfg.seed))


# ---------------------------------------------------------------------------- training
IterationCallback = Callable[[Any, int, dict], None]
"""Called after each iteration with (algorithm, iteration, its result dict)."""


def _sampled(result: dict) -> int:
    from ray.rllib.utils.metrics import ENV_RUNNER_RESULTS, NUM_ENV_STEPS_SAMPLED
    return int(result.get(ENV_RUNNER_RESULTS, {}).get(NUM_ENV_STEPS_SAMPLED, 0))


def _restarts(algo) -> int:
    return int(algo.env_runner_group.num_remote_worker_restarts())


def rllib_quality_check(cfg: RecipeConfig, run_dir: Path, episodes: int) -> dict:
    """:func:`fovgym.rl.validation.quality_check` of the run's newest checkpoint, episode by
    episode in PyBullet. RLlib's connectors cost ~2 ms per observation and episode, so the
    batched env saves nothing here (measured on 6 validation episodes: 13 s batched, 3.2 s
    one after another in PyBullet)."""
    from fovgym.rl.rllib.policy import RLlibPolicy

    policy = RLlibPolicy(run_dir)
    screen = PyBulletValidation(cfg.env.id, validation_config(cfg), episodes)
    policy.check_env(screen)
    return quality_check(screen, policy)


def train_rllib(cfg: RecipeConfig, run_dir: "str | Path | None" = None, resume: bool = False,
                command: str | None = None, address: str | None = None,
                on_iteration: IterationCallback | None = None, quality_episodes: int = 0) -> TrainResult:
    """Train (or, with ``resume``, continue) an RLlib PPO run in ``run_dir``; see the module
    doc. Starts a local Ray instance unless one is running or ``address`` names a cluster
    (and shuts down only what it started, :func:`fovgym.rl.ray_session.ray_session`). With
    ``quality_episodes`` > 0 (``fovgym train``: 20) on a random-layout recipe the run ends
    with :func:`rllib_quality_check` (``summary.json``'s ``quality``).

    Raises:
        ConfigError: Ray is not installed.
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint.
    """
    require_ray(RAY_COMMAND)                     # before the run directory is made
    run_dir, checkpoint = open_run_dir(cfg, run_dir, resume, latest_rllib_checkpoint, kind="RLlib ")
    with ray_session(RAY_COMMAND, address) as session:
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
                    save_rllib_checkpoint(algo, run_dir, steps, len(iterations))
                if sampled == 0:
                    raise RuntimeError("an RLlib iteration sampled no env steps (no healthy env runner?)")
            wall = time.perf_counter() - t0
            if steps > start or checkpoint is None:
                save_rllib_checkpoint(algo, run_dir, steps, len(iterations))
            restarts = _restarts(algo)
            healthy = int(algo.env_runner_group.num_healthy_remote_workers())
        finally:
            if algo is not None:
                algo.stop()
    quality = None
    if quality_episodes > 0 and cfg.env.scenario == "random":
        with progress.task(f"quality check: {quality_episodes} validation episodes"):
            quality = rllib_quality_check(cfg, run_dir, quality_episodes)
    trained = TrainResult(run_dir, steps, steps - start, wall, start if checkpoint is not None else None,
                          iterations, restarts, quality=quality)
    summary = {"engine": EngineKind.RLLIB.value, **trained.summary(),
               "ray_init_s": round(session.init_s, 2), "build_s": round(build_s, 2),
               "num_env_runners": cfg.rllib.num_env_runners,
               "num_envs_per_env_runner": cfg.rllib.num_envs_per_env_runner, "seed": cfg.seed,
               "iterations": iterations, "env_runner_restarts": trained.env_runner_restarts,
               "healthy_env_runners": healthy}
    write_summary(run_dir, summary, wall, command)
    return trained
