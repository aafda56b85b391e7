"""Training recipes: the dataclasses of a PPO training config and their checked reading
(no SB3 or Ray import here).

A recipe is a YAML file of :class:`RecipeConfig` keys. Shipped recipes live in the
repository's ``configs/`` (installed as ``fovgym.configs``) and are named like scenarios:
``load_recipe("ppo")`` reads the shipped ``ppo.yaml``; a path works too. Every key is
checked by :func:`fovgym.core.schema.read_dataclass`: an unknown key is a
:class:`fovgym.core.errors.ConfigError` naming its path (and the key it probably meant).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from fovgym.core.deprecation import renamed
from fovgym.core.errors import ConfigError
from fovgym.core.resources import DataKind, resolve_yaml, shipped_names
from fovgym.core.schema import Section, option, plain, read_dataclass
from fovgym.envs import DEFAULT_ENV_ID
from fovgym.rl.multipliers import MultiplierKind
from fovgym.shield import ShieldConfig

SOURCE = "PPO config"
DEFAULT_RECIPE = "ppo"
"""The shipped recipe ``fovgym train`` uses by default (``configs/ppo.yaml``, FovNavRandom-v2)."""


class VecEnvKind(str, Enum):
    """How ``n_envs > 1`` training envs run."""

    SUBPROC = "subproc"
    """one process per env (SB3 SubprocVecEnv, spawn): scales with free cores."""
    DUMMY = "dummy"
    """all envs in the training process, stepped in turn (SB3 DummyVecEnv): no
    inter-process traffic, and one policy call serves all envs; faster on 2 cores."""
    NATIVE = "native"
    """the native batched env (:mod:`fovgym.envs.vector`: numpy, no PyBullet) in this
    process, through :class:`fovgym.rl.sb3_vec.NativeVecEnv`; evaluation stays in PyBullet."""


class EngineKind(str, Enum):
    """Which library trains (``fovgym train --engine``)."""

    SB3 = "sb3"
    """Stable-Baselines3 PPO in this process (:mod:`fovgym.rl.train`)."""
    RLLIB = "rllib"
    """RLlib PPO on Ray, env runners as Ray actors on one machine or a cluster
    (:mod:`fovgym.rl.rllib.trainer`, the ``[ray]`` extra)."""


@dataclass(frozen=True)
class RLlibConfig:
    """RLlib settings of ``engine: rllib`` (the PPO hyperparameters come from ``ppo``).

    Attributes:
        num_env_runners: Ray actors that sample (0: sample in the driver).
        num_envs_per_env_runner: envs stepped in turn inside each env runner.
        cpus_per_env_runner: CPUs Ray reserves per env runner.
        train_batch_size: env steps per training iteration (over all env runners); None: the
            recipe's SB3 rollout, ``ppo.n_steps * n_envs`` (:meth:`RecipeConfig.rllib_batch`).
        normalize_obs: a running mean/std filter after the flattening (like SB3's VecNormalize
            on observations; rewards are not normalised).
        restart_failed_env_runners: restart an env runner that crashed and go on sampling.
        max_num_env_runner_restarts: restarts allowed over the run.
        sample_timeout_s: how long an iteration waits for samples, s.
    """

    num_env_runners: int = option(2, "env runner actors (0: sample in the driver)", lo=0)
    num_envs_per_env_runner: int = option(1, "envs per env runner", lo=1)
    cpus_per_env_runner: float = option(1.0, "CPUs per env runner", lo=0.0)
    train_batch_size: int | None = option(None, "env steps per training iteration (null: ppo.n_steps x n_envs, "
                                                "the SB3 rollout)", lo=1)
    normalize_obs: bool = option(True, "running mean/std filter on the flattened observation")
    restart_failed_env_runners: bool = option(True, "restart crashed env runners")
    max_num_env_runner_restarts: int = option(1000, "restarts allowed over the run", lo=0)
    sample_timeout_s: float = option(300.0, "seconds an iteration waits for samples", lo=0.0, lo_open=True)


@dataclass(frozen=True)
class RecipeEnvConfig:
    """Which env to train on.

    Attributes:
        id: Gymnasium id (``fovgym/FovNav-v0``, ``fovgym/FovNavPanTilt-v0``, ...).
        scenario: scenario name or YAML path passed to ``gym.make`` (None: the env's default).
        config: env config overrides (see :mod:`fovgym.envs.config`).
        max_episode_steps: time limit override, steps (None: the registered one).
    """

    id: str = option(DEFAULT_ENV_ID, "Gymnasium id")
    scenario: str | None = option("paper_sim", "scenario name or YAML path (null: the env's default)")
    config: dict = option(factory=dict, doc="env config overrides (fovgym.envs.config)")
    max_episode_steps: int | None = option(None, "time limit override, steps (null: registered)", lo=1)

    def make_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``gym.make`` (without the id)."""
        kwargs: dict[str, Any] = {"config": copy.deepcopy(self.config)}
        if self.scenario is not None:
            kwargs["scenario"] = self.scenario
        if self.max_episode_steps is not None:
            kwargs["max_episode_steps"] = self.max_episode_steps
        return kwargs


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters (SB3 names; steps are per env unless said otherwise)."""

    learning_rate: float = option(3e-4, "Adam step size", lo=0.0, lo_open=True)
    n_steps: int = option(512, "rollout steps per env and update", lo=1)
    batch_size: int = option(128, "minibatch size, at most n_steps * n_envs", lo=1)
    n_epochs: int = option(10, "passes over each rollout", lo=1)
    gamma: float = option(0.99, "discount", lo=0.0, hi=1.0)
    gae_lambda: float = option(0.95, "GAE lambda", lo=0.0, hi=1.0)
    clip_range: float = option(0.2, "PPO clip range", lo=0.0, lo_open=True)
    ent_coef: float = option(0.0, "entropy bonus", lo=0.0)
    vf_coef: float = option(0.5, "value-loss weight", lo=0.0)
    max_grad_norm: float = option(0.5, "gradient clip", lo=0.0, lo_open=True)
    net_arch: tuple[int, ...] = option((64, 64), "hidden layer widths of policy and value MLPs", lo=1)
    log_std_init: float = option(0.0, "initial log standard deviation of the actions")


@dataclass(frozen=True)
class NormalizeConfig:
    """VecNormalize settings."""

    norm_obs: bool = option(True, "normalise observations")
    norm_reward: bool = option(True, "normalise rewards")
    clip_obs: float = option(10.0, "clip normalised observations", lo=0.0, lo_open=True)
    clip_reward: float = option(10.0, "clip normalised rewards", lo=0.0, lo_open=True)


@dataclass(frozen=True)
class TrainingEvalConfig:
    """EvalCallback on held-out seeds ``seed, seed + 1, ..., seed + episodes - 1``.

    Attributes:
        freq: evaluate every this many total env steps (0: never).
        episodes: episodes per evaluation.
        seed: first held-out seed (keep it far from the training seeds).
    """

    freq: int = option(10_000, "evaluate every this many total env steps (0: never)", lo=0)
    episodes: int = option(10, "episodes per evaluation", lo=1)
    seed: int = option(10_000, "first held-out seed", lo=0)


# ---------------------------------------------------------------------------- agent
class Algorithm(str, Enum):
    """The training algorithm."""

    PPO = "ppo"
    """SB3 PPO on the reward."""
    PPO_LAGRANGIAN = "ppo_lagrangian"
    """PPO with a cost critic and a Lagrange multiplier on the episode cost (:mod:`fovgym.rl.lagrangian`)."""


class ExtractorKind(str, Enum):
    """The features extractor of the policy and value networks."""

    FLATTEN = "flatten"
    """SB3's CombinedExtractor: every key flattened and concatenated."""
    RASTER_CNN = "raster_cnn"
    """the RNA raster as a (1, H, W) image through a small CNN, the other keys flattened
    (:class:`fovgym.rl.extractors.RasterCNN`)."""


@dataclass(frozen=True)
class PIDConfig:
    """The gains of ``multiplier: pid`` (:class:`fovgym.rl.multipliers.PIDMultiplier`; the
    defaults are OmniSafe's CPPOPID ones)."""

    kp: float = option(0.1, "proportional gain (per cost unit)", lo=0.0)
    ki: float = option(0.01, "integral gain", lo=0.0)
    kd: float = option(0.01, "derivative gain", lo=0.0)
    d_delay: int = option(10, "updates between the two smoothed costs of the D term", lo=1)
    d_ema: float = option(0.95, "weight of the old value in the D term's moving average of the cost",
                          lo=0.0, hi=1.0, hi_open=True)


@dataclass(frozen=True)
class LagrangianConfig:
    """PPO-Lagrangian: maximise the return subject to mean episode cost <= ``cost_limit``.

    After every rollout the multiplier follows J_c, the mean cost (``info["cost"]`` summed) of
    the episodes that ended in the rollout, by ``multiplier`` (:mod:`fovgym.rl.multipliers`):
    ``gradient``, lambda <- clip(lambda + lambda_lr * (J_c - cost_limit), 0, lambda_max), or
    ``pid`` with the gains of ``pid``.
    """

    cost_limit: float = option(1.0, "allowed cost per episode (steps with a point out of view)", lo=0.0)
    multiplier: MultiplierKind = option(MultiplierKind.GRADIENT, "gradient or pid")
    lambda_lr: float = option(0.035, "step size of the gradient multiplier (OmniSafe's default)", lo=0.0)
    lambda_init: float = option(0.0, "initial multiplier", lo=0.0)
    lambda_max: float = option(100.0, "upper bound of the multiplier", lo=0.0, lo_open=True)
    pid: PIDConfig = option(factory=PIDConfig, doc="gains of the pid multiplier")
    normalize_cost: bool = option(False, "scale the critic's costs by a running std of the discounted cost return")
    cost_gamma: float = option(0.99, "discount of the cost critic", lo=0.0, hi=1.0)
    cost_gae_lambda: float = option(0.95, "GAE lambda of the cost advantages", lo=0.0, hi=1.0)


@dataclass(frozen=True)
class ExtractorConfig:
    """Features extractor (``raster_cnn``: see :class:`fovgym.rl.extractors.RasterCNN`)."""

    kind: ExtractorKind = option(ExtractorKind.FLATTEN, "flatten or raster_cnn")
    raster_key: str = option("rna", "observation key of the flattened square raster")
    channels: tuple[int, ...] = option((16, 32, 32), "conv channels (stride 2 each)", lo=1)
    raster_features: int = option(64, "features out of the CNN", lo=1)


@dataclass(frozen=True)
class BCStartConfig:
    """The ``agent.bc_start:`` section: a behaviour-cloning start for PPO
    (:mod:`fovgym.rl.bc_start`). Before the first PPO update the RNA planner drives the
    recipe's own batched training env for ``steps`` env steps, and the new policy is fitted
    to its actions; ``dagger_rounds`` rounds follow in which the fitted policy drives (the
    planner with probability ``beta ** k`` in round k) and the planner labels every state.
    The fit makes the policy as sure as the planner's actions allow (a small action noise);
    ``log_std`` then sets the noise PPO explores with (default -1.4, std 0.25: the fitted noise
    of the BC run whose PPO continuation reached 85% validation success at 500k steps;
    docs/imitation.md). ``steps: 0`` (the default) is no BC start. Needs ``vec_env: native``."""

    steps: int = option(0, "planner-driven env steps over all training envs (0: no BC start)", lo=0)
    epochs: int = option(30, "passes over the data per fit", lo=1)
    batch_size: int = option(512, "transitions per gradient step", lo=1)
    learning_rate: float = option(1e-3, "Adam step size of the fit", lo=0.0, lo_open=True)
    dagger_rounds: int = option(0, "DAgger rounds after the first fit, `steps` env steps each", lo=0)
    beta: float = option(0.5, "the planner drives with probability beta ** k in DAgger round k", lo=0.0, hi=1.0)
    log_std: float | None = option(-1.4, "the policy's log std of the actions after the fit, for PPO to explore "
                                   "from (null: the fitted one)")


@dataclass(frozen=True)
class AgentConfig:
    """The ``agent:`` section of a recipe: the algorithm (PPO or PPO-Lagrangian), the
    features extractor, the training-time shield and which observation keys VecNormalize
    leaves raw (:mod:`fovgym.rl.sb3_model` builds them). The default is plain PPO with SB3's
    flattening extractor, no shield, every key normalised: the shipped recipe unchanged."""

    algo: Algorithm = option(Algorithm.PPO, "ppo or ppo_lagrangian")
    lagrangian: LagrangianConfig = option(factory=LagrangianConfig, doc="PPO-Lagrangian settings")
    extractor: ExtractorConfig = option(factory=ExtractorConfig, doc="features extractor")
    shield_training: bool = option(False, "train with the RNA shield inside the env (and eval with it)")
    shield: ShieldConfig = option(factory=ShieldConfig, doc="RNA shield settings (penalty: reward per "
                                    "replaced action in training)")
    raw_obs_keys: str = option("", "comma-separated observation keys VecNormalize leaves raw (e.g. rna)")
    bc_start: BCStartConfig = option(factory=BCStartConfig, doc="behaviour-cloning start from the RNA planner "
                                     "(default: none)")

    @property
    def raw_keys(self) -> list[str]:
        """``raw_obs_keys`` as a list."""
        return [k.strip() for k in self.raw_obs_keys.split(",") if k.strip()]


# ---------------------------------------------------------------------------- the recipe
@dataclass(frozen=True)
class RecipeConfig:
    """The whole training config (a recipe such as ``configs/ppo.yaml``).

    Attributes:
        name: run name (default run directory ``runs/ppo/<name>``).
        seed: seed of the model and of the training envs (env i gets ``seed + i``).
        total_timesteps: step budget, total env steps over all envs.
        n_envs: parallel training envs.
        checkpoint_freq: checkpoint every this many total env steps.
        device: torch device (``cpu``: small MLPs gain nothing from a GPU).
        torch_threads: torch intra-op threads (0: torch's default). 1 is best for these
            small MLPs on a shared machine: more threads only contend with the env.
        progress_bar: show SB3's progress bar (tqdm + rich).
        vec_env: how more than one env runs (:class:`VecEnvKind`).
        engine: which library trains (:class:`EngineKind`); ``rllib`` uses ``rllib`` and
            ``ppo`` and ignores ``n_envs``, ``vec_env``, ``normalize`` and ``eval``.
        agent: PPO-Lagrangian, the CNN extractor, the training-time shield
            (:class:`AgentConfig`).
    """

    name: str = option("ppo", "run name")
    seed: int = option(0, "seed of the model and the training envs", lo=0)
    total_timesteps: int = option(200_000, "env steps over all envs", lo=1)
    n_envs: int = option(2, "parallel training envs", lo=1)
    checkpoint_freq: int = option(20_000, "checkpoint every this many env steps", lo=1)
    device: str = option("cpu", "torch device")
    torch_threads: int = option(1, "torch intra-op threads (0: torch's default)", lo=0)
    progress_bar: bool = option(True, "show SB3's progress bar")
    vec_env: VecEnvKind = option(VecEnvKind.SUBPROC, "subproc, dummy or native")
    env: RecipeEnvConfig = option(factory=RecipeEnvConfig, doc="the env")
    ppo: PPOConfig = option(factory=PPOConfig, doc="PPO hyperparameters")
    normalize: NormalizeConfig = option(factory=NormalizeConfig, doc="VecNormalize")
    eval: TrainingEvalConfig = option(factory=TrainingEvalConfig, doc="held-out evaluation")
    engine: EngineKind = option(EngineKind.SB3, "sb3 or rllib")
    rllib: RLlibConfig = option(factory=RLlibConfig, doc="RLlib settings (engine: rllib)")
    agent: AgentConfig = option(factory=AgentConfig, doc="algorithm, features extractor, training shield "
                                  "(default: plain PPO)")

    def __post_init__(self) -> None:
        batched_sb3 = self.engine is EngineKind.SB3 and self.vec_env is VecEnvKind.NATIVE
        if self.agent.bc_start.steps > 0 and not batched_sb3:
            raise ConfigError(SOURCE, "agent.bc_start.steps", "a BC start needs engine: sb3 and vec_env: native "
                              f"(the planner drives the batched training env), got engine: {self.engine.value}, "
                              f"vec_env: {self.vec_env.value}")
        if self.engine is EngineKind.RLLIB:
            if self.ppo.batch_size > self.rllib_batch:
                raise ConfigError(SOURCE, "ppo.batch_size", f"expected at most rllib.train_batch_size = "
                                  f"{self.rllib_batch}, got {self.ppo.batch_size}")
        elif self.ppo.batch_size > self.ppo.n_steps * self.n_envs:
            raise ConfigError(SOURCE, "ppo.batch_size", f"expected at most n_steps * n_envs = "
                              f"{self.ppo.n_steps * self.n_envs}, got {self.ppo.batch_size}")

    @property
    def rllib_batch(self) -> int:
        """Env steps per RLlib training iteration: ``rllib.train_batch_size``, or the SB3
        rollout ``ppo.n_steps * n_envs`` when that is None."""
        return self.rllib.train_batch_size or self.ppo.n_steps * self.n_envs

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (enums as strings, tuples as lists); :func:`parse_train_config`
        reads it back."""
        return plain(self)


def parse_train_config(data: Mapping[str, Any] | None = None, source: str = SOURCE) -> RecipeConfig:
    """A :class:`RecipeConfig` from a nested dict; unknown keys and bad values raise
    :class:`ConfigError` naming the key path."""
    return read_dataclass(Section({} if data is None else data, source, error=ConfigError), RecipeConfig())


def load_recipe(name_or_path: "str | Path | None" = None, overrides: Sequence[str] = ()) -> RecipeConfig:
    """Read a recipe (a shipped name such as ``ppo``, or a YAML path; default ``ppo``) and
    apply ``key.path=value`` overrides (values parsed as YAML, e.g.
    ``env.config.observation.rna=none``)."""
    data, source = read_config_yaml(DEFAULT_RECIPE if name_or_path is None else name_or_path, overrides)
    return parse_train_config(data, source=source)


def read_config_yaml(name_or_path: "str | Path", overrides: Sequence[str] = ()) -> tuple[dict, str]:
    """The document of a shipped config (by name) or a YAML path, with ``key.path=value``
    overrides applied, and its source for error messages (recipes and studies alike)."""
    path = resolve_yaml(name_or_path, DataKind.RECIPE)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(str(path), "", f"not valid YAML: {exc}") from None
    return apply_overrides(data, overrides, str(path)), str(path)


def shipped_recipes() -> dict[str, str]:
    """The shipped training recipes (``configs/*.yaml`` that are not studies: a study has
    ``variants``), each with the env id it trains on; read as plain YAML, not checked."""
    out = {}
    for name in shipped_names(DataKind.RECIPE):
        data, _ = read_config_yaml(name)
        if "variants" not in data:
            out[name] = str((data.get("env") or {}).get("id", DEFAULT_ENV_ID))
    return out


def apply_overrides(data: Mapping[str, Any], overrides: Sequence[str], source: str = SOURCE) -> dict:
    """A copy of ``data`` with ``dotted.key=value`` overrides set (value parsed as YAML)."""
    out = copy.deepcopy(dict(data))
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ConfigError(source, item, "expected an override of the form key.path=value")
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(source, key, f"{part!r} is not a section")
        node[parts[-1]] = yaml.safe_load(text)
    return out

__getattr__ = renamed(__name__, {'TrainConfig': 'RecipeConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
