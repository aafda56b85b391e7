"""A behaviour-cloning start for PPO: a recipe's ``agent.bc_start`` (:class:`BCStartConfig`).

Before the first PPO update, the RNA planner drives the recipe's own batched training env
(:class:`fovgym.planners.batched_expert.BatchedRNAExpert`: the planner's path around each
layout's region, followed by a vectorised pure pursuit) for ``steps`` env steps over all
sub-envs, and the new model's policy is fitted to the planner's actions
(:func:`fovgym.rl.cloning.fit`). The observation statistics are set to those of the
collected observations; PPO then keeps updating them as usual. The fit leaves the policy's
action noise as small as the deterministic planner allows (log std about -2.3 on v2), too
small for PPO to explore from, so it is then set to ``log_std``. With ``dagger_rounds`` > 0,
each round lets the fitted policy drive (the planner instead, with probability ``beta ** k``
per sub-env and step in round k), labels every visited state with the planner's action and
fits again on all the data (DAgger, Ross et al. 2011), here at the batched env's speed.

The demonstrations come from the training family only (the recipe's layout pool and its
training seeds ``seed + i``), so a BC-started run has seen nothing held out. The planner's
steps are not counted in PPO's ``num_timesteps``; ``summary.json`` records them under
``bc_start``.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from fovgym.core import progress
from fovgym.planners.batched_expert import BatchedRNAExpert
from fovgym.rl.cloning import fit, set_obs_stats

if TYPE_CHECKING:
    from stable_baselines3.common.vec_env import VecNormalize

    from fovgym.envs.vector import FovNavVectorEnv
    from fovgym.rl.recipe import BCStartConfig, RecipeConfig


def batched_env_of(venv: Any) -> "FovNavVectorEnv":
    """The native batched env under SB3's wrappers (VecNormalize, VecMonitor, the shield,
    :class:`fovgym.rl.sb3_vec.NativeVecEnv`)."""
    env = venv
    while not hasattr(env, "robot_poses"):
        inner = getattr(env, "venv", None)
        if inner is None:
            raise TypeError(f"a BC start needs the native batched training env (vec_env: native); "
                            f"found {type(env).__name__} under the wrappers")
        env = inner
    return env


def collect(env: "FovNavVectorEnv", expert: BatchedRNAExpert, obs: dict[str, np.ndarray], steps: int,
            learner: Any = None, beta: float = 1.0, rng: np.random.Generator | None = None,
            ) -> tuple[dict[str, np.ndarray], np.ndarray, dict[str, np.ndarray], dict[str, int]]:
    """Step ``env`` (same-step autoreset) for ``ceil(steps / num_envs)`` batched steps from
    its current observation ``obs``, each sub-env driven by the planner (with probability
    ``beta`` per step, else by ``learner(obs)``). Returns every visited observation with the
    planner's action for it (normalised to [-1, 1]), the last observation, and the episodes
    that ended (``episodes``, ``successes``)."""
    if learner is not None and rng is None:
        raise ValueError("collect: a learner needs rng, the generator of the planner-or-learner draws")
    rows: dict[str, list[np.ndarray]] = {k: [] for k in obs}
    labels = []
    ended = {"episodes": 0, "successes": 0}
    for _ in range(-(-steps // env.num_envs)):
        label = expert.act()
        for key, value in obs.items():
            rows[key].append(np.array(value, dtype=np.float32))
        labels.append(label)
        action = label
        if learner is not None and beta < 1.0:
            own = np.asarray(learner(obs), dtype=np.float32)
            action = np.where((rng.random(env.num_envs) < beta)[:, None], label, own)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated | truncated
        ended["episodes"] += int(done.sum())
        if done.any():                  # same-step autoreset: the ended episodes' infos are final_info
            ended["successes"] += int(info["final_info"]["is_success"][done].sum())
    return {k: np.concatenate(v) for k, v in rows.items()}, np.concatenate(labels), obs, ended


def bc_start(cfg: "RecipeConfig", model: Any, venv: "VecNormalize", show_progress: bool = True) -> dict[str, Any]:
    """Fit ``model`` (a new model of ``cfg`` on the training ``venv``) to the planner's actions
    as :class:`BCStartConfig` says; returns the record that goes into ``summary.json``
    (the labelled steps, the learner's among them after DAgger rounds; each fit's negative
    log-likelihood; the episodes that ended in each round; wall time)."""
    settings: BCStartConfig = cfg.agent.bc_start
    t0 = time.perf_counter()
    env = batched_env_of(venv)
    expert = BatchedRNAExpert(env)
    rng = np.random.default_rng(cfg.seed)
    last, _ = env.reset(seed=cfg.seed)
    with progress.task(f"BC start: the planner drives {settings.steps} env steps", show=show_progress):
        obs, actions, last, ended = collect(env, expert, last, settings.steps)
    if cfg.normalize.norm_obs:
        set_obs_stats(venv, obs)

    def fit_all() -> float:
        return round(fit(model, venv, obs, actions, settings, rng), 4)

    rounds = [{"round": 0, "transitions": int(len(actions)), "nll": fit_all(), "planner_episodes": ended}]

    def learner(o: dict[str, np.ndarray]) -> np.ndarray:
        return model.predict(venv.normalize_obs(o), deterministic=True)[0]

    for k in range(1, settings.dagger_rounds + 1):
        with progress.task(f"BC start: DAgger round {k}/{settings.dagger_rounds}", show=show_progress):
            new_obs, new_actions, last, ended = collect(env, expert, last, settings.steps, learner,
                                                        settings.beta ** k, rng)
        obs = {key: np.concatenate([obs[key], new_obs[key]]) for key in obs}
        actions = np.concatenate([actions, new_actions])
        rounds.append({"round": k, "beta": settings.beta ** k, "transitions": int(len(actions)),
                       "nll": fit_all(), "learner_episodes": ended})
    if settings.log_std is not None:            # the fit shrinks the action noise; PPO explores from this
        with torch.no_grad():
            model.policy.log_std.fill_(settings.log_std)
    return {"labelled_steps": int(len(actions)), "plans": expert.plans, "rounds": rounds,
            "wall_time_s": round(time.perf_counter() - t0, 2)}
