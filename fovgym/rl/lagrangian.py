"""PPO-Lagrangian on Stable-Baselines3's PPO (no maintained safe-RL library runs on
Gymnasium 1.x, so this one is ours).

Constrained problem: maximise the return subject to J_c = E[sum of ``info["cost"]`` over an
episode] <= ``cost_limit`` (fovgym: cost 1 on a step with any point out of view). Lagrangian
relaxation, as PPO-Lagrangian in the safe-RL benchmarks (Ray et al. 2019; OmniSafe):

* a cost critic V_c (:class:`CostMultiInputPolicy`: a second value MLP on the same
  features, the features detached so the cost does not reshape them) regressed on the
  discounted cost returns; cost advantages A_c by GAE, like the reward's;
* the policy's PPO surrogate uses A = (A_r - lambda A_c) / (1 + lambda) (then SB3
  normalises it per minibatch), the value net keeps the reward returns;
* after each rollout the multiplier follows J_c, the mean cost of the episodes that ended in
  the rollout: projected gradient ascent, lambda <- clip(lambda + lambda_lr (J_c -
  cost_limit), 0, lambda_max) (OmniSafe uses Adam on it, with the same learning rate), or
  PID-Lagrangian (:mod:`fovgym.rl.multipliers`);
* ``normalize_cost``: the costs the cost critic and its advantages see are divided by a
  running estimate of the standard deviation of the discounted cost return (as VecNormalize
  scales the reward), so lambda weighs advantages of comparable size; J_c stays in raw cost.

Logged to TensorBoard under ``lagrangian/``: ``lambda``, ``episode_cost``, ``cost_limit``,
``cost_value_loss``, ``cost_value_mean``. The cost head is part of the policy module, so a
saved model loads with ``PPO.load`` too (for acting; training continues with
:meth:`PPOLagrangian.load`).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.utils import obs_as_tensor
from torch import nn
from torch.nn import functional as F

from fovgym.rl.multipliers import GradientAscent, Multiplier


class CostMultiInputPolicy(MultiInputActorCriticPolicy):
    """SB3's MultiInputPolicy with a cost value head (MLP ``cost_net_arch``, tanh)."""

    def __init__(self, *args: Any, cost_net_arch: Sequence[int] = (64, 64), **kwargs: Any) -> None:
        self.cost_net_arch = tuple(int(w) for w in cost_net_arch)
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule) -> None:
        layers: list[nn.Module] = []
        width = self.features_dim
        for w in self.cost_net_arch:
            layers += [nn.Linear(width, w), nn.Tanh()]
            width = w
        self.cost_net = nn.Sequential(*layers, nn.Linear(width, 1))
        super()._build(lr_schedule)          # builds the optimizer over every parameter, cost head included

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["cost_net_arch"] = self.cost_net_arch
        return data

    def predict_cost_values(self, obs: Any) -> th.Tensor:
        """V_c(obs), (batch, 1): expected discounted cost (steps out of view) from obs."""
        pre = preprocess_obs(obs, self.observation_space, normalize_images=self.normalize_images)
        features = self.vf_features_extractor(pre).detach()
        return self.cost_net(features)


class _CostTap:
    """Stands in for the callback during :meth:`PPOLagrangian.collect_rollouts`: records each
    step's cost, cost value and episode start, then forwards to the real callback."""

    def __init__(self, model: "PPOLagrangian", callback: Any) -> None:
        self.model, self.callback = model, callback
        self.locals: dict[str, Any] = {}

    def on_rollout_start(self) -> None:
        self.model._cost_pos = 0
        self.model._finished_costs = []
        self.callback.on_rollout_start()

    def update_locals(self, locals_: dict[str, Any]) -> None:
        self.locals = locals_
        self.callback.update_locals(locals_)

    def on_step(self) -> bool:
        self.model._record_costs(self.locals)
        return self.callback.on_step()

    def on_rollout_end(self) -> None:
        self.model._finish_costs(self.locals)
        self.callback.on_rollout_end()


class PPOLagrangian(PPO):
    """PPO with a cost critic and a Lagrange multiplier (see the module doc).

    Args (beyond PPO's): cost_limit (cost per episode), lambda_lr, lambda_init, lambda_max
    (of the default gradient-ascent multiplier), multiplier (a
    :mod:`fovgym.rl.multipliers` object, replacing the gradient-ascent one; its
    ``cost_limit`` must be ``cost_limit``), normalize_cost, cost_gamma, cost_gae_lambda.
    The policy must be :class:`CostMultiInputPolicy` (``"CostMultiInputPolicy"`` or the
    class).
    """

    policy_aliases = {**PPO.policy_aliases, "CostMultiInputPolicy": CostMultiInputPolicy}

    def __init__(self, policy: Any, env: Any, *, cost_limit: float = 1.0, lambda_lr: float = 0.035,
                 lambda_init: float = 0.0, lambda_max: float = 100.0, cost_gamma: float = 0.99,
                 cost_gae_lambda: float = 0.95, multiplier: Multiplier | None = None,
                 normalize_cost: bool = False, **kwargs: Any) -> None:
        if multiplier is None:
            multiplier = GradientAscent(cost_limit, lr=lambda_lr, value=lambda_init, lambda_max=lambda_max)
        elif multiplier.cost_limit != cost_limit:
            raise ValueError(f"multiplier: its cost_limit {multiplier.cost_limit!r} differs from "
                             f"cost_limit {cost_limit!r}")
        for name, value in (("cost_gamma", cost_gamma), ("cost_gae_lambda", cost_gae_lambda)):
            if not 0 <= value <= 1:
                raise ValueError(f"{name}: expected a number in [0, 1], got {value!r}")
        self.cost_limit = float(multiplier.cost_limit)
        self.multiplier = multiplier
        self.normalize_cost = bool(normalize_cost)
        self.cost_return_rms = RunningMeanStd(shape=())
        self.cost_gamma = float(cost_gamma)
        self.cost_gae_lambda = float(cost_gae_lambda)
        self.last_episode_cost = float("nan")
        super().__init__(policy, env, **kwargs)

    # ------------------------------------------------------------------ saving
    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_costs", "_cost_values", "_cost_starts", "_running_cost",
                                                  "_finished_costs", "_cost_adv", "_cost_returns", "_cost_pos",
                                                  "_discounted_cost"]

    @property
    def lagrange_multiplier(self) -> float:
        """lambda now (the multiplier's value)."""
        return self.multiplier.value

    def _setup_model(self) -> None:
        super()._setup_model()
        if not isinstance(self.policy, CostMultiInputPolicy):
            raise ValueError(f"policy: PPOLagrangian needs CostMultiInputPolicy, got {type(self.policy).__name__}")
        t, n = self.n_steps, self.n_envs
        self._costs, self._cost_values, self._cost_starts = np.zeros((t, n)), np.zeros((t, n)), np.zeros((t, n))
        self._running_cost = np.zeros(n)
        self._discounted_cost = np.zeros(n)
        self._finished_costs: list[float] = []
        self._cost_adv, self._cost_returns = np.zeros((t, n)), np.zeros((t, n))
        self._cost_pos = 0

    # ------------------------------------------------------------------ rollouts
    def collect_rollouts(self, env, callback, rollout_buffer, n_rollout_steps: int) -> bool:
        return super().collect_rollouts(env, _CostTap(self, callback), rollout_buffer, n_rollout_steps)

    def _cost_value(self, obs: Any) -> np.ndarray:
        with th.no_grad():
            return self.policy.predict_cost_values(obs).cpu().numpy().reshape(-1)

    def _record_costs(self, loc: dict[str, Any]) -> None:
        """One rollout step: cost (with the cost critic's bootstrap at a time-limit end),
        V_c of the step's observation and episode starts; episode costs of finished episodes."""
        p = self._cost_pos
        infos, dones = loc["infos"], loc["dones"]
        cost = np.array([float(info.get("cost", 0.0)) for info in infos])
        self._running_cost += cost
        cost = self._scaled_costs(cost, dones)
        for i, done in enumerate(dones):
            if not done:
                continue
            self._finished_costs.append(float(self._running_cost[i]))
            self._running_cost[i] = 0.0
            if infos[i].get("TimeLimit.truncated", False) and infos[i].get("terminal_observation") is not None:
                terminal = self.policy.obs_to_tensor(infos[i]["terminal_observation"])[0]
                cost[i] += self.cost_gamma * self._cost_value(terminal)[0]
        self._costs[p] = cost
        self._cost_values[p] = self._cost_value(loc["obs_tensor"])
        self._cost_starts[p] = self._last_episode_starts
        self._cost_pos = p + 1

    def _scaled_costs(self, cost: np.ndarray, dones: np.ndarray) -> np.ndarray:
        """``cost`` divided by the running standard deviation of the discounted cost return
        (``normalize_cost``; the estimate updated with this step), else ``cost`` as it is."""
        if not self.normalize_cost:
            return cost
        self._discounted_cost = self._discounted_cost * self.cost_gamma + cost
        self.cost_return_rms.update(self._discounted_cost)
        self._discounted_cost[np.asarray(dones, dtype=bool)] = 0.0
        return cost / np.sqrt(self.cost_return_rms.var + 1e-8)

    def _finish_costs(self, loc: dict[str, Any]) -> None:
        """GAE of the cost over the rollout (as SB3 does for the reward)."""
        last = self._cost_value(obs_as_tensor(loc["new_obs"], self.device))
        dones = loc["dones"].astype(np.float64)
        g, lam = self.cost_gamma, self.cost_gae_lambda
        gae = np.zeros(self.n_envs)
        t_end = self._cost_pos
        for t in reversed(range(t_end)):
            if t == t_end - 1:
                nonterminal, next_v = 1.0 - dones, last
            else:
                nonterminal, next_v = 1.0 - self._cost_starts[t + 1], self._cost_values[t + 1]
            delta = self._costs[t] + g * next_v * nonterminal - self._cost_values[t]
            gae = delta + g * lam * nonterminal * gae
            self._cost_adv[t] = gae
        self._cost_returns[:t_end] = self._cost_adv[:t_end] + self._cost_values[:t_end]

    # ------------------------------------------------------------------ updates
    def update_multiplier(self, episode_costs: Sequence[float]) -> float:
        """The multiplier's update from the mean of ``episode_costs``; returns lambda
        (unchanged when no episode ended)."""
        if len(episode_costs):
            self.last_episode_cost = float(np.mean(episode_costs))
            self.multiplier.update(self.last_episode_cost)
        return self.lagrange_multiplier

    def train(self) -> None:
        lam = self.update_multiplier(self._finished_costs)
        buf = self.rollout_buffer
        buf.advantages = ((buf.advantages - lam * self._cost_adv) / (1.0 + lam)).astype(np.float32)
        super().train()
        loss = self._train_cost_critic()
        self.logger.record("lagrangian/lambda", lam)
        self.logger.record("lagrangian/episode_cost", self.last_episode_cost)
        self.logger.record("lagrangian/cost_limit", self.cost_limit)
        self.logger.record("lagrangian/cost_value_loss", loss)
        self.logger.record("lagrangian/cost_value_mean", float(np.mean(self._cost_values)))
        if self.normalize_cost:
            self.logger.record("lagrangian/cost_scale", float(np.sqrt(self.cost_return_rms.var + 1e-8)))

    def _train_cost_critic(self) -> float:
        """``n_epochs`` passes of minibatch regression of V_c on the cost returns; mean loss."""
        buf = self.rollout_buffer
        obs = buf.observations                      # flattened (T * n_envs, ...) by super().train()
        target = self._cost_returns.swapaxes(0, 1).reshape(-1)
        size = target.shape[0]
        losses = []
        self.policy.set_training_mode(True)
        for _ in range(self.n_epochs):
            order = np.random.permutation(size)
            for start in range(0, size, self.batch_size):
                idx = order[start:start + self.batch_size]
                batch = {k: th.as_tensor(v[idx], device=self.device) for k, v in obs.items()}
                pred = self.policy.predict_cost_values(batch).flatten()
                loss = F.mse_loss(pred, th.as_tensor(target[idx], dtype=th.float32, device=self.device))
                self.policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(self.policy.cost_net.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
                losses.append(loss.item())
        return float(np.mean(losses)) if losses else float("nan")
