"""The validation rule: how checkpoints (``fovgym pick``) and training seeds (the study's
shipped seed) are ranked on validation seeds, apart from the training seeds 0.. and the
test seeds 10000-10099 that docs/results.md reports.

The score is the rate of successes with every feature point in view at every step
(``success_in_view_rate`` of a summary row, :mod:`fovgym.rl.summary`). ``fovgym pick``
takes the checkpoint with the highest score, ties to the larger fraction of steps in view,
then to fewer steps; a study ships, per variant, the seed whose score is the median (not
the best, so the shipped policy is typical of the recipe).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

if TYPE_CHECKING:
    from fovgym.rl.policy import Policy
    from fovgym.rl.recipe import RecipeConfig

VALIDATION_FIRST_SEED = 20000
"""The first validation seed."""
VALIDATION_EPISODES = 100
"""Episodes of the validation set: seeds VALIDATION_FIRST_SEED, VALIDATION_FIRST_SEED + 1, ..."""
VALIDATION_SEEDS = f"{VALIDATION_FIRST_SEED}-{VALIDATION_FIRST_SEED + VALIDATION_EPISODES - 1}"
"""The validation seeds (of ``fovgym pick``, ``fovgym bench train`` and the studies' validation set)."""
VALIDATION_LAYOUT = {"pool_seed": 2}
"""The validation set's layouts, a ``layout`` section: a pool of the random family's default
size that no run trains on (training pools use pool_seed 0; the test sets' unseen layouts 1)."""
VALIDATION_SCORE = "success_in_view_rate"
"""The summary-row key ranked first."""
TIE_BREAK = "in_view_fraction"
"""The summary-row key that breaks ties between equal scores of checkpoints."""
CHECKPOINT_RULE = f"max {VALIDATION_SCORE}, then {TIE_BREAK}, then fewer steps"
SEED_RULE = f"median {{set_name}} {VALIDATION_SCORE} over seeds (lower middle for an even count), not the best"
"""The shipped-seed rule as stored in ``study.json`` (``set_name``: the validation set)."""


def checkpoint_key(row: Mapping[str, Any]) -> tuple[float, float, float]:
    """Sort key of a checkpoint's summary row (with ``num_timesteps``): larger is better."""
    return (row[VALIDATION_SCORE], row[TIE_BREAK], -row["num_timesteps"])


def median_seed(scores: Mapping[int, float]) -> int:
    """The seed to ship: the one whose validation score is the median of the variant's seeds.
    With an even count the lower of the two middle scores; ties between equal scores go to
    the smaller seed.

    Raises:
        ValueError: no scores.
    """
    if not scores:
        raise ValueError("median_seed: no scores")
    ordered = sorted(scores.items(), key=lambda kv: (kv[1], kv[0]))
    return ordered[(len(ordered) - 1) // 2][0]


# ---------------------------------------------------------------------------- the validation episodes
def validation_config(cfg: "RecipeConfig", layout: Mapping[str, Any] = VALIDATION_LAYOUT) -> dict[str, Any]:
    """Env config of the validation episodes: the recipe's observation, the validation layouts."""
    config: dict[str, Any] = {"layout": dict(layout)}
    if "observation" in cfg.env.config:
        config["observation"] = cfg.env.config["observation"]
    return config


# ---------------------------------------------------------------------------- acting
def act(model: Any, stats: Any, obs: Any) -> np.ndarray:
    """The deterministic action of ``model`` on raw ``obs`` normalised with ``stats``."""
    action, _ = model.predict(stats.normalize_obs(obs) if stats is not None else obs, deterministic=True)
    return np.asarray(action, dtype=np.float32)


class SB3Actor:
    """A trained SB3 model and its normalisation statistics as a :class:`fovgym.rl.policy.Policy`
    (``act`` takes one raw observation or a batch, as the model does)."""

    def __init__(self, model: Any, stats: Any) -> None:
        self.model, self.stats = model, stats

    def reset(self) -> None:
        """Nothing to forget between episodes (an MLP policy)."""

    def act(self, obs: Any) -> np.ndarray:
        return act(self.model, self.stats, obs)


# ---------------------------------------------------------------------------- validation episodes
def needs_pybullet(config: Mapping[str, Any]) -> bool:
    """Whether an env config asks for what only the PyBullet env renders (camera images)."""
    return bool(config.get("observation", {}).get("image", False))


class BatchedValidation:
    """The validation episodes all at once in the native batched env, one sub-env per episode
    (sub-env i is reset with seed ``first_seed + i``, the start of the PyBullet env's episode
    with that seed): the quality check of ``fovgym train`` and ``fovgym bench train``'s screen."""

    env_kind = "batched"

    def __init__(self, env_id: str, config: dict[str, Any], episodes: int, first_seed: int = VALIDATION_FIRST_SEED):
        import gymnasium as gym
        self.first_seed, self.episodes = first_seed, episodes
        self.venv = gym.make_vec(env_id, num_envs=episodes, vectorization_mode="vector_entry_point",
                                 autoreset_mode="Disabled", scenario="random", config=config)

    @property
    def observation_space(self) -> Any:
        """One episode's observation space (a policy's, :meth:`fovgym.rl.policy.TrainedPolicy.check_env`)."""
        return self.venv.single_observation_space

    @property
    def action_space(self) -> Any:
        return self.venv.single_action_space

    def run(self, policy: "Policy") -> tuple[float, float]:
        """(success rate, fraction of steps with every point in view) over the episodes of
        ``policy``, whose ``act`` takes the batch of raw observations (:class:`SB3Actor`)."""
        obs, _ = self.venv.reset(seed=self.first_seed)
        policy.reset()
        n = self.venv.num_envs
        active = np.ones(n, dtype=bool)
        steps = np.zeros(n, dtype=np.int64)
        out_of_view = np.zeros(n, dtype=np.int64)
        success = np.zeros(n, dtype=bool)
        while active.any():
            obs, _, terminated, truncated, info = self.venv.step(policy.act(obs))
            steps += active
            out_of_view += active & (np.asarray(info["cost"]) > 0)
            ended = active & (terminated | truncated)
            success[ended] = np.asarray(info["is_success"])[ended]
            active &= ~ended
        return float(success.mean()), 1.0 - float(out_of_view.sum()) / float(max(steps.sum(), 1))

    def close(self) -> None:
        self.venv.close()


class PyBulletValidation:
    """The validation episodes one after another in the PyBullet env (episode i with seed
    ``first_seed + i``), measured as ``fovgym eval`` measures them
    (:func:`fovgym.rl.episode.run_episode`, :func:`fovgym.rl.summary.summarise`): for configs
    the batched env cannot run (camera images), policies that act on one observation
    (RLlib) and ``fovgym bench train``'s check after the batched screen."""

    env_kind = "pybullet"

    def __init__(self, env_id: str, config: dict[str, Any], episodes: int, first_seed: int = VALIDATION_FIRST_SEED):
        import gymnasium as gym
        self.first_seed, self.episodes = first_seed, episodes
        self.env = gym.make(env_id, scenario="random", config=config)

    @property
    def observation_space(self) -> Any:
        """The env's observation space (a policy's, :meth:`fovgym.rl.policy.TrainedPolicy.check_env`)."""
        return self.env.observation_space

    @property
    def action_space(self) -> Any:
        return self.env.action_space

    def run(self, policy: "Policy") -> tuple[float, float]:
        """(success rate, fraction of steps with every point in view) over the episodes of ``policy``."""
        from fovgym.rl.episode import run_episode
        from fovgym.rl.summary import summarise

        seeds = range(self.first_seed, self.first_seed + self.episodes)
        row = summarise([run_episode(self.env, policy, seed, "policy", "random", math.nan) for seed in seeds])[0]
        return float(row["success_rate"]), float(row["in_view_fraction"])

    def close(self) -> None:
        self.env.close()


def validation_episodes(env_id: str, config: dict[str, Any], episodes: int,
                        first_seed: int = VALIDATION_FIRST_SEED) -> BatchedValidation | PyBulletValidation:
    """The validation episodes in the batched env, or in PyBullet when ``config`` observes
    camera images (the quality check at the end of ``fovgym train``)."""
    kind = PyBulletValidation if needs_pybullet(config) else BatchedValidation
    return kind(env_id, config, episodes, first_seed)


QUALITY_EPISODES = 20
"""Validation episodes of the quality check that ends a training run (``--no-eval``: none)."""


def final_quality(cfg: "RecipeConfig", policy: "Policy", episodes: int = QUALITY_EPISODES) -> dict | None:
    """The quality check that ends a training run of ``cfg`` (:func:`quality_check` on the first
    ``episodes`` validation episodes, with a progress line), or None: no episodes, or a recipe
    on a fixed scenario (its validation is the scenario itself)."""
    if episodes <= 0 or cfg.env.scenario != "random":
        return None
    from fovgym.core import progress

    with progress.task(f"quality check: {episodes} validation episodes"):
        return quality_check(validation_episodes(cfg.env.id, validation_config(cfg), episodes), policy)


def quality_check(screen: BatchedValidation | PyBulletValidation, policy: "Policy") -> dict:
    """Success and steps in view of a trained ``policy`` on ``screen``'s validation episodes
    (the first seeds 20000.., the validation layouts), closing ``screen``: the quality line
    that ends ``fovgym train``, seconds, an indication only (``fovgym eval`` measures)."""
    try:
        success, in_view = screen.run(policy)
    finally:
        screen.close()
    last = screen.first_seed + screen.episodes - 1
    return {"episodes": screen.episodes, "seeds": f"{screen.first_seed}-{last}", "layout": dict(VALIDATION_LAYOUT),
            "env": screen.env_kind, "success_rate": success, "in_view_fraction": in_view}
