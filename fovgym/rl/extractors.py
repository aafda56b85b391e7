"""Features extractors for SB3's ``MultiInputPolicy`` on the env's Dict observation.

:class:`RasterCNN` reads the flattened RNA raster (``obs["rna"]``, (H * W,), row 0 farthest
ahead, column 0 farthest left; see :mod:`fovgym.envs.fovnav`) as a (1, H, W) image through a
small stride-2 CNN, and flattens and concatenates every other key (state, rna_sdf) beside
it. The raster should reach it raw (0/1), not through VecNormalize (``agent.raw_obs_keys``).
"""

from __future__ import annotations

import math
from typing import Sequence

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class RasterCNN(BaseFeaturesExtractor):
    """CNN on the square raster key plus the other keys flattened.

    Args:
        observation_space: the env's Dict space.
        raster_key: key of the flattened square raster (cells * cells,).
        channels: conv channels, each layer 3x3 (the first 5x5), stride 2, ReLU.
        raster_features: width of the linear layer after the convs.
    """

    def __init__(self, observation_space: spaces.Dict, raster_key: str = "rna",
                 channels: Sequence[int] = (16, 32, 32), raster_features: int = 64) -> None:
        if not isinstance(observation_space, spaces.Dict):
            raise ValueError(f"observation_space: expected a Dict space, got {type(observation_space).__name__}")
        if raster_key not in observation_space.spaces:
            raise ValueError(f"raster_key: {raster_key!r} is not an observation key (have "
                             f"{sorted(observation_space.spaces)}); set observation.rna to raster or both")
        size = int(math.prod(observation_space[raster_key].shape))
        side = math.isqrt(size)
        if side * side != size:
            raise ValueError(f"raster_key: {raster_key!r} has {size} values, not a square raster")
        if not channels:
            raise ValueError("channels: expected at least one conv layer")
        others = [k for k in sorted(observation_space.spaces) if k != raster_key]
        other_dim = sum(int(math.prod(observation_space[k].shape)) for k in others)
        super().__init__(observation_space, features_dim=int(raster_features) + other_dim)
        layers: list[nn.Module] = []
        c_in = 1
        for i, c in enumerate(channels):
            k = 5 if i == 0 else 3
            layers += [nn.Conv2d(c_in, int(c), k, stride=2, padding=k // 2), nn.ReLU()]
            c_in = int(c)
        self.cnn = nn.Sequential(*layers, nn.Flatten())
        with th.no_grad():
            n_flat = self.cnn(th.zeros(1, 1, side, side)).shape[1]
        self.head = nn.Sequential(nn.Linear(n_flat, int(raster_features)), nn.ReLU())
        self.raster_key, self.side, self.others = raster_key, side, others

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:
        r = observations[self.raster_key].reshape(-1, 1, self.side, self.side)
        parts = [self.head(self.cnn(r))] + [observations[k].flatten(start_dim=1) for k in self.others]
        return th.cat(parts, dim=1)
