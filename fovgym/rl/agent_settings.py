"""Recipe settings of the agents beyond plain PPO (no SB3 import here): the algorithm
(PPO or PPO-Lagrangian), the features extractor, the training-time shield and which
observation keys VecNormalize leaves raw. A recipe's ``agent:`` section (read by
:func:`fovgym.schema.read_dataclass`, every key checked); the default is plain PPO with
SB3's flattening extractor, no shield, every key normalised: the shipped recipe unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from fovgym.schema import option
from fovgym.shield import ShieldSettings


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
class LagrangianSettings:
    """PPO-Lagrangian: maximise the return subject to mean episode cost <= ``cost_limit``.

    The multiplier follows projected gradient ascent after every rollout,
    lambda <- clip(lambda + lambda_lr * (J_c - cost_limit), 0, lambda_max), with J_c the mean
    cost (``info["cost"]`` summed) of the episodes that ended in the rollout.
    """

    cost_limit: float = option(1.0, "allowed cost per episode (steps with a point out of view)", lo=0.0)
    lambda_lr: float = option(0.035, "step size of the multiplier's ascent (OmniSafe's default)", lo=0.0)
    lambda_init: float = option(0.0, "initial multiplier", lo=0.0)
    lambda_max: float = option(100.0, "upper bound of the multiplier", lo=0.0, lo_open=True)
    cost_gamma: float = option(0.99, "discount of the cost critic", lo=0.0, hi=1.0)
    cost_gae_lambda: float = option(0.95, "GAE lambda of the cost advantages", lo=0.0, hi=1.0)


@dataclass(frozen=True)
class ExtractorSettings:
    """Features extractor (``raster_cnn``: see :class:`fovgym.rl.extractors.RasterCNN`)."""

    kind: ExtractorKind = option(ExtractorKind.FLATTEN, "flatten or raster_cnn")
    raster_key: str = option("rna", "observation key of the flattened square raster")
    channels: tuple[int, ...] = option((16, 32, 32), "conv channels (stride 2 each)", lo=1)
    raster_features: int = option(64, "features out of the CNN", lo=1)


@dataclass(frozen=True)
class AgentSettings:
    """The ``agent:`` section of a recipe."""

    algo: Algorithm = option(Algorithm.PPO, "ppo or ppo_lagrangian")
    lagrangian: LagrangianSettings = option(factory=LagrangianSettings, doc="PPO-Lagrangian settings")
    extractor: ExtractorSettings = option(factory=ExtractorSettings, doc="features extractor")
    shield_training: bool = option(False, "train with the RNA shield inside the env (and eval with it)")
    shield: ShieldSettings = option(factory=ShieldSettings, doc="RNA shield settings (penalty: reward per "
                                    "replaced action in training)")
    raw_obs_keys: str = option("", "comma-separated observation keys VecNormalize leaves raw (e.g. rna)")

    @property
    def raw_keys(self) -> list[str]:
        """``raw_obs_keys`` as a list."""
        return [k.strip() for k in self.raw_obs_keys.split(",") if k.strip()]
