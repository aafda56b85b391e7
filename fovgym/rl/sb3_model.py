"""A recipe's SB3 model and what wraps its envs: the algorithm class (PPO or
PPO-Lagrangian), the policy and its keyword arguments (the features extractor, the cost
critic), the model itself, the training-time shield around the envs and the observation
keys VecNormalize leaves raw; all read from the recipe (:class:`fovgym.rl.recipe.RecipeConfig`,
its ``ppo`` and ``agent`` sections). The default ``agent`` section gives exactly the shipped
PPO recipe's model and envs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from stable_baselines3 import PPO
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from fovgym.core.errors import ConfigError
from fovgym.rl.extractors import RasterCNN
from fovgym.rl.lagrangian import CostMultiInputPolicy, PPOLagrangian
from fovgym.rl.multipliers import MULTIPLIERS, Multiplier, MultiplierKind
from fovgym.rl.recipe import SOURCE, Algorithm, ExtractorKind, LagrangianConfig, RecipeConfig
from fovgym.rl.sb3_shield import VecRNAShield


def algorithm_class(cfg: RecipeConfig) -> type:
    """SB3 ``PPO`` or :class:`fovgym.rl.lagrangian.PPOLagrangian` (for ``load`` and building)."""
    return PPOLagrangian if cfg.agent.algo is Algorithm.PPO_LAGRANGIAN else PPO


def build_multiplier(lag: LagrangianConfig) -> Multiplier:
    """The recipe's Lagrange multiplier (``agent.lagrangian.multiplier``, a
    :data:`fovgym.rl.multipliers.MULTIPLIERS` class) with its settings."""
    cls = MULTIPLIERS[lag.multiplier]
    if lag.multiplier is MultiplierKind.PID:
        p = lag.pid
        return cls(lag.cost_limit, kp=p.kp, ki=p.ki, kd=p.kd, d_delay=p.d_delay, d_ema=p.d_ema,
                   lambda_max=lag.lambda_max, value=lag.lambda_init)
    return cls(lag.cost_limit, lr=lag.lambda_lr, value=lag.lambda_init, lambda_max=lag.lambda_max)


def policy_and_kwargs(cfg: RecipeConfig) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """(policy name or class, extra policy_kwargs, extra algorithm kwargs) of the recipe."""
    agent = cfg.agent
    policy_kwargs: dict[str, Any] = {}
    if agent.extractor.kind is ExtractorKind.RASTER_CNN:
        e = agent.extractor
        policy_kwargs["features_extractor_class"] = RasterCNN
        policy_kwargs["features_extractor_kwargs"] = {"raster_key": e.raster_key, "channels": list(e.channels),
                                                      "raster_features": e.raster_features}
    if agent.algo is Algorithm.PPO_LAGRANGIAN:
        lag = agent.lagrangian
        policy_kwargs["cost_net_arch"] = list(cfg.ppo.net_arch)
        algo_kwargs = {"cost_limit": lag.cost_limit, "multiplier": build_multiplier(lag),
                       "normalize_cost": lag.normalize_cost, "cost_gamma": lag.cost_gamma,
                       "cost_gae_lambda": lag.cost_gae_lambda}
        return CostMultiInputPolicy, policy_kwargs, algo_kwargs
    return "MultiInputPolicy", policy_kwargs, {}


def build_model(cfg: RecipeConfig, venv: Any, tensorboard_log: Path) -> Any:
    """A new model of the recipe on ``venv`` (the ``ppo`` hyperparameters, seed, device)."""
    p = cfg.ppo
    policy, extra_policy_kwargs, extra_kwargs = policy_and_kwargs(cfg)
    return algorithm_class(cfg)(
        policy, venv, learning_rate=p.learning_rate, n_steps=p.n_steps,
        batch_size=p.batch_size, n_epochs=p.n_epochs, gamma=p.gamma, gae_lambda=p.gae_lambda,
        clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef, max_grad_norm=p.max_grad_norm,
        policy_kwargs={"net_arch": list(p.net_arch), "log_std_init": p.log_std_init, **extra_policy_kwargs},
        tensorboard_log=str(tensorboard_log), seed=cfg.seed, device=cfg.device, verbose=0, **extra_kwargs)


def without_log_files(model: Any) -> Any:
    """``model`` with a logger that writes nothing, returned for chaining. Without a
    ``tensorboard_log``, SB3's default logger makes an empty ``$TMPDIR/SB3-<date>`` folder
    on every ``learn()``; the benchmarks, which time training without logs, use this."""
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def norm_obs_keys(cfg: RecipeConfig, venv: Any) -> list[str] | None:
    """Keys VecNormalize normalises: all (None) unless ``agent.raw_obs_keys`` names some."""
    raw = set(cfg.agent.raw_keys)
    if not raw:
        return None
    keys = list(venv.observation_space.spaces)
    missing = raw - set(keys)
    if missing:
        raise ConfigError(SOURCE, "agent.raw_obs_keys", f"{sorted(missing)} are not observation keys "
                          f"(have {keys})")
    return [k for k in keys if k not in raw]


def normalize_envs(cfg: RecipeConfig, venv: Any) -> VecNormalize:
    """``venv`` inside a new VecNormalize of the recipe's ``normalize`` section (the keys of
    :func:`norm_obs_keys`, rewards discounted with ``ppo.gamma``)."""
    n = cfg.normalize
    return VecNormalize(venv, norm_obs=n.norm_obs, norm_reward=n.norm_reward, clip_obs=n.clip_obs,
                        clip_reward=n.clip_reward, gamma=cfg.ppo.gamma, norm_obs_keys=norm_obs_keys(cfg, venv))


def wrap_envs(cfg: RecipeConfig, venv: Any, eval_env: Any) -> tuple[Any, Any]:
    """Insert the training-time shield (``agent.shield_training``): above the training envs'
    VecMonitor, and the same into the evaluation env below its VecNormalize (so SB3's
    normalisation sync walks both in step); make the evaluation env normalise the same keys."""
    if cfg.agent.shield_training:
        venv = VecRNAShield(venv, cfg.agent.shield)
        if eval_env is not None:
            eval_env.venv = VecRNAShield(eval_env.venv, cfg.agent.shield)
    keys = norm_obs_keys(cfg, venv)
    if eval_env is not None and keys is not None:
        eval_env.norm_obs_keys = keys
        eval_env.obs_rms = {k: RunningMeanStd(shape=eval_env.observation_space[k].shape) for k in keys}
    return venv, eval_env
