"""Imitation of the RNA planner: behaviour cloning from a Minari dataset (``fovgym imitate``)
and DAgger (``fovgym imitate --dagger N``), in which the planner labels the states the
learner visits.

The learner is the recipe's own SB3 model (:func:`fovgym.rl.sb3_model.build_model`: the same
policy network, the same Dict observation), fitted by maximum likelihood of the expert's
actions (:func:`fovgym.rl.cloning.fit`). The observation statistics are the dataset's
(VecNormalize's running mean and variance, set once from every stored observation and kept
fixed). The run directory is the one of
``fovgym train`` (:mod:`fovgym.rl.runs`): ``config.yaml``, ``final_model.zip`` with
``vecnormalize.pkl``, ``summary.json``; so ``fovgym eval RUN_DIR``, ``fovgym ship`` and a PPO
run that starts from it take it as they take a PPO run.

DAgger (Ross et al., 2011) rolls the current learner out in the recipe's PyBullet env on
training seeds (``dagger_first_seed`` onwards, apart from the dataset's), with the expert's
action taken instead of the learner's with probability ``beta ** k`` in iteration k; every
visited state is labelled with the RNA planner's action (:class:`fovgym.planners.RNAPlanner`:
the shortest path around the RNA from the episode's start, followed by pure pursuit from
wherever the robot is), added to the data, and the learner is fitted again on all of it.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from fovgym.core import progress
from fovgym.core.errors import ConfigError
from fovgym.rl.checkpoints import MODEL_FILE, STATS_FILE, latest_checkpoint, save_checkpoint, save_model_and_stats
from fovgym.rl.cloning import fit, set_obs_stats
from fovgym.rl.dataset import check_training_seeds, load_dataset
from fovgym.rl.recipe import RecipeConfig
from fovgym.rl.runs import TrainResult, open_run_dir, write_summary
from fovgym.rl.sb3_model import build_model, normalize_envs
from fovgym.rl.train import prepare_layouts
from fovgym.rl.training_envs import make_env_fn, make_vec_env
from fovgym.rl.validation import QUALITY_EPISODES, SB3Actor, final_quality


@dataclass(frozen=True)
class ImitationConfig:
    """Behaviour cloning and DAgger settings.

    Attributes:
        epochs: passes over the data per fit (BC: one fit; DAgger: one per iteration).
        batch_size: transitions per gradient step.
        learning_rate: Adam's step size.
        dagger_iterations: DAgger rounds after the first fit (0: behaviour cloning only).
        dagger_episodes: learner episodes per DAgger round.
        dagger_first_seed: the first training seed of the DAgger episodes.
        beta: the expert acts instead of the learner with probability ``beta ** k`` in round k.
    """

    epochs: int = 30
    batch_size: int = 512
    learning_rate: float = 1e-3
    dagger_iterations: int = 0
    dagger_episodes: int = 20
    dagger_first_seed: int = 5000
    beta: float = 0.5

    def __post_init__(self) -> None:
        for name in ("epochs", "batch_size", "dagger_episodes"):
            if int(getattr(self, name)) < 1:
                raise ConfigError("imitation", name, f"expected an integer >= 1, got {getattr(self, name)!r}")
        if int(self.dagger_iterations) < 0 or int(self.dagger_first_seed) < 0:
            raise ConfigError("imitation", "dagger_iterations", "expected integers >= 0")
        if not (self.learning_rate > 0 and math.isfinite(self.learning_rate)):
            raise ConfigError("imitation", "learning_rate", f"expected a finite number > 0, got {self.learning_rate!r}")
        if not 0.0 <= self.beta <= 1.0:
            raise ConfigError("imitation", "beta", f"expected a number in [0, 1], got {self.beta!r}")


def dataset_transitions(dataset: Any) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """(observations by key, actions) of every step of a Minari dataset: the observation
    each action was taken in (an episode's last observation has no action)."""
    obs: dict[str, list[np.ndarray]] = {}
    actions = []
    for ep in dataset.iterate_episodes():
        for key, value in ep.observations.items():
            obs.setdefault(key, []).append(np.asarray(value[:-1], dtype=np.float32))
        actions.append(np.asarray(ep.actions, dtype=np.float32))
    if not actions:
        raise ValueError("the dataset holds no episodes")
    return {k: np.concatenate(v) for k, v in obs.items()}, np.concatenate(actions)


def dagger_round(cfg: RecipeConfig, actor: SB3Actor, seeds: list[int], beta: float,
                 rng: np.random.Generator) -> tuple[dict[str, np.ndarray], np.ndarray, dict[str, float]]:
    """One DAgger round: the learner (the expert with probability ``beta`` per step) in the
    recipe's PyBullet env for one episode per seed; every visited state with the planner's
    action. Returns (observations, expert actions, the round's success rate and steps)."""
    from fovgym.planners import RNAPlanner

    env = make_env_fn(cfg.env, monitor=False)()
    obs_rows: dict[str, list[np.ndarray]] = {}
    labels, successes, steps = [], 0, 0
    try:
        expert = RNAPlanner(env)
        for seed in seeds:
            obs, _ = env.reset(seed=seed)
            expert.reset()
            done, info = False, {}
            while not done:
                label = expert.act(obs)
                for key, value in obs.items():
                    obs_rows.setdefault(key, []).append(np.asarray(value, dtype=np.float32))
                labels.append(label)
                action = label if rng.random() < beta else actor.act(obs)
                obs, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
                steps += 1
            successes += bool(info.get("is_success", False))
    finally:
        env.close()
    return ({k: np.stack(v) for k, v in obs_rows.items()}, np.stack(labels).astype(np.float32),
            {"learner_success_rate": successes / len(seeds), "steps": steps, "beta": beta})


def imitate(cfg: RecipeConfig, dataset_id: str, datasets: str | Path | None = None,
            run_dir: str | Path | None = None, settings: ImitationConfig = ImitationConfig(),
            command: str | None = None, quality_episodes: int = QUALITY_EPISODES,
            show_progress: bool = True) -> TrainResult:
    """Behaviour cloning from the Minari dataset ``dataset_id`` (in ``datasets``, default
    Minari's folder), then ``settings.dagger_iterations`` DAgger rounds; writes a run
    directory (see the module doc). ``TrainResult.num_timesteps`` counts the env steps the
    learner was trained on (the dataset's and DAgger's); ``iterations`` has one record per fit.

    Raises:
        FileExistsError: ``run_dir`` already holds a run.
        FileNotFoundError: no such dataset.
        ConfigError: DAgger seeds that are held out.
    """
    dataset = load_dataset(dataset_id, out=datasets)
    name = cfg.name if cfg.name.startswith("bc") else f"bc_{cfg.name}"
    cfg = dataclasses.replace(cfg, name=name)
    run_dir, _ = open_run_dir(cfg, run_dir, False, latest_checkpoint)
    dagger_seeds = [list(range(settings.dagger_first_seed + k * settings.dagger_episodes,
                               settings.dagger_first_seed + (k + 1) * settings.dagger_episodes))
                    for k in range(settings.dagger_iterations)]
    check_training_seeds([s for seeds in dagger_seeds for s in seeds])
    if cfg.torch_threads > 0:
        torch.set_num_threads(cfg.torch_threads)
    rng = np.random.default_rng(cfg.seed)
    t0 = time.perf_counter()
    prepare_layouts(cfg, progress=show_progress)
    venv = make_vec_env(cfg, n_envs=1)
    try:
        stats = normalize_envs(cfg, venv)
        stats.training = False
        with warnings.catch_warnings():       # one env: SB3 warns about PPO's minibatches, unused here
            warnings.filterwarnings("ignore", message=".*mini-batch size", category=UserWarning)
            model = build_model(cfg, stats, run_dir / "tb")
        obs, actions = dataset_transitions(dataset)
        if cfg.normalize.norm_obs:
            set_obs_stats(stats, obs)
        records = []
        with progress.task(f"behaviour cloning on {len(actions)} planner steps ({settings.epochs} epochs)",
                           show=show_progress):
            loss = fit(model, stats, obs, actions, settings, rng)
        records.append({"round": 0, "transitions": int(len(actions)), "nll": round(loss, 4),
                        "wall_time_s": round(time.perf_counter() - t0, 2)})
        actor = SB3Actor(model, stats)
        for k, seeds in enumerate(dagger_seeds, start=1):
            with progress.task(f"DAgger round {k}/{len(dagger_seeds)}: {len(seeds)} learner episodes",
                               show=show_progress):
                new_obs, new_actions, rollout = dagger_round(cfg, actor, seeds, settings.beta ** k, rng)
            obs = {key: np.concatenate([obs[key], new_obs[key]]) for key in obs}
            actions = np.concatenate([actions, new_actions])
            loss = fit(model, stats, obs, actions, settings, rng)
            records.append({"round": k, "transitions": int(len(actions)), "nll": round(loss, 4), **rollout,
                            "wall_time_s": round(time.perf_counter() - t0, 2)})
        model.num_timesteps = int(len(actions))
        wall = time.perf_counter() - t0
        save_checkpoint(run_dir, model, stats)
        save_model_and_stats(model, stats, run_dir / MODEL_FILE, run_dir / STATS_FILE)
        quality = final_quality(cfg, actor, quality_episodes)
        result = TrainResult(run_dir, int(len(actions)), int(len(actions)), wall, None, iterations=records,
                             quality=quality)
        write_summary(run_dir, {**result.summary(), "dataset": dataset_id, "imitation": dataclasses.asdict(settings),
                                "rounds": records, "seed": cfg.seed}, wall, command)
        return result
    finally:
        venv.close()
