"""Fitting an SB3 policy to expert actions (behaviour cloning), shared by ``fovgym imitate``
(:mod:`fovgym.rl.imitation`) and a recipe's BC start (:mod:`fovgym.rl.bc_start`).

The fit maximises the likelihood of the expert's actions under the policy (the Gaussian
policy's log-probability; its mean is the deterministic action), on observations normalised
by the run's VecNormalize statistics. Actions are the env's normalised ones, in [-1, 1].
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize


def set_obs_stats(stats: VecNormalize, obs: dict[str, np.ndarray]) -> None:
    """Set VecNormalize's observation statistics to the mean and variance of ``obs``."""
    for key, rms in stats.obs_rms.items():
        data = obs[key].astype(np.float64)
        rms.mean, rms.var, rms.count = data.mean(axis=0), data.var(axis=0), float(len(data))


class FitSettings(Protocol):
    """What a fit reads of its settings (:class:`fovgym.rl.imitation.ImitationConfig` and
    :class:`fovgym.rl.recipe.BCStartConfig` both have it)."""

    epochs: int
    batch_size: int
    learning_rate: float


def fit(model: Any, stats: VecNormalize, obs: dict[str, np.ndarray], actions: np.ndarray,
        settings: FitSettings, rng: np.random.Generator) -> float:
    """Fit ``model``'s policy to the expert ``actions`` (maximum likelihood: ``settings.epochs``
    passes of Adam with ``settings.learning_rate`` over minibatches of ``settings.batch_size``,
    gradient norm clipped at 1); returns the last epoch's mean negative log-likelihood."""
    epochs, batch_size = settings.epochs, settings.batch_size
    policy = model.policy
    policy.set_training_mode(True)
    optimiser = torch.optim.Adam(policy.parameters(), lr=settings.learning_rate)
    normed = stats.normalize_obs(obs)           # a normalised copy
    tensors = {k: torch.as_tensor(np.asarray(v, dtype=np.float32)) for k, v in normed.items()}
    target = torch.as_tensor(np.clip(actions, -1.0, 1.0))
    n = len(target)
    loss_value = float("nan")
    for _ in range(epochs):
        order = torch.as_tensor(rng.permutation(n))
        total = 0.0
        for start in range(0, n, batch_size):
            idx = order[start:start + batch_size]
            _, log_prob, _ = policy.evaluate_actions({k: v[idx] for k, v in tensors.items()}, target[idx])
            loss = -log_prob.mean()
            optimiser.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
            optimiser.step()
            total += float(loss.detach()) * len(idx)
        loss_value = total / n
    policy.set_training_mode(False)
    return loss_value
