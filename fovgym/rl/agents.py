"""How a recipe's ``agent:`` section (:mod:`fovgym.rl.agent_settings`) turns into the SB3
model and the training envs: the algorithm class, its keyword arguments, the features
extractor, the training-time shield and the observation keys VecNormalize leaves raw.
The default section gives exactly the shipped PPO recipe's model and envs.
"""

from __future__ import annotations

from typing import Any

from fovgym.rl.agent_settings import Algorithm, ExtractorKind
from fovgym.rl.recipe import TrainConfig


def algorithm_class(cfg: TrainConfig) -> type:
    """SB3 ``PPO`` or :class:`fovgym.rl.lagrangian.PPOLagrangian` (for ``load`` and building)."""
    if cfg.agent.algo is Algorithm.PPO_LAGRANGIAN:
        from fovgym.rl.lagrangian import PPOLagrangian
        return PPOLagrangian
    from stable_baselines3 import PPO
    return PPO


def policy_and_kwargs(cfg: TrainConfig) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """(policy name or class, extra policy_kwargs, extra algorithm kwargs) of the recipe."""
    agent = cfg.agent
    policy_kwargs: dict[str, Any] = {}
    if agent.extractor.kind is ExtractorKind.RASTER_CNN:
        from fovgym.rl.extractors import RasterCNN
        e = agent.extractor
        policy_kwargs["features_extractor_class"] = RasterCNN
        policy_kwargs["features_extractor_kwargs"] = {"raster_key": e.raster_key, "channels": list(e.channels),
                                                      "raster_features": e.raster_features}
    if agent.algo is Algorithm.PPO_LAGRANGIAN:
        from fovgym.rl.lagrangian import CostMultiInputPolicy
        lag = agent.lagrangian
        policy_kwargs["cost_net_arch"] = list(cfg.ppo.net_arch)
        algo_kwargs = {"cost_limit": lag.cost_limit, "lambda_lr": lag.lambda_lr, "lambda_init": lag.lambda_init,
                       "lambda_max": lag.lambda_max, "cost_gamma": lag.cost_gamma,
                       "cost_gae_lambda": lag.cost_gae_lambda}
        return CostMultiInputPolicy, policy_kwargs, algo_kwargs
    return "MultiInputPolicy", policy_kwargs, {}


def norm_obs_keys(cfg: TrainConfig, venv: Any) -> list[str] | None:
    """Keys VecNormalize normalises: all (None) unless ``agent.raw_obs_keys`` names some."""
    raw = set(cfg.agent.raw_keys)
    if not raw:
        return None
    keys = list(venv.observation_space.spaces)
    missing = raw - set(keys)
    if missing:
        from fovgym.errors import ConfigError
        raise ConfigError("PPO config", "agent.raw_obs_keys", f"{sorted(missing)} are not observation keys "
                          f"(have {keys})")
    return [k for k in keys if k not in raw]


def wrap_envs(cfg: TrainConfig, venv: Any, eval_env: Any) -> tuple[Any, Any]:
    """Insert the training-time shield (``agent.shield_training``): above the training envs'
    VecMonitor, and the same into the evaluation env below its VecNormalize (so SB3's
    normalisation sync walks both in step); make the evaluation env normalise the same keys."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd

    if cfg.agent.shield_training:
        from fovgym.rl.shielded import VecRNAShield
        venv = VecRNAShield(venv, cfg.agent.shield)
        if eval_env is not None:
            eval_env.venv = VecRNAShield(eval_env.venv, cfg.agent.shield)
    keys = norm_obs_keys(cfg, venv)
    if eval_env is not None and keys is not None:
        eval_env.norm_obs_keys = keys
        eval_env.obs_rms = {k: RunningMeanStd(shape=eval_env.observation_space[k].shape) for k in keys}
    return venv, eval_env
