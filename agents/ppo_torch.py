"""Single-file PPO in plain PyTorch (no RL library) on fovgym's native batched env.

    python agents/ppo_torch.py --steps 1000000

In the style of CleanRL's ``ppo_continuous_action.py``: everything a researcher changes is in
this file. The env is ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``
with NEXT_STEP autoreset: after a sub-env ends, its next step's action is ignored and it
returns the new episode's first observation (that step is masked out of the update below).
The Dict observation is flattened in a fixed key order and normalised with running statistics.
At the end the policy is scored in the PyBullet env with fovgym's evaluation.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from torch import nn

import fovgym  # noqa: F401  (registers the fovgym/* ids)
from fovgym.rl.evaluate import evaluate
from fovgym.rl.policy_specs import PolicySpec
from fovgym.rl.summary import markdown_table

ENV_CONFIG = {"observation": {"rna": "sdf"}, "layout": {"pool_size": 64}}


class RunningNorm:
    """Running mean and variance of the flattened observation (Welford, batched)."""

    def __init__(self, size: int) -> None:
        self.mean, self.var, self.count = np.zeros(size), np.ones(size), 1e-4

    def update(self, x: np.ndarray) -> None:
        n, mean, var = len(x), x.mean(0), x.var(0)
        delta, total = mean - self.mean, self.count + len(x)
        self.var = (self.var * self.count + var * n + delta ** 2 * self.count * n / total) / total
        self.mean, self.count = self.mean + delta * n / total, total

    def __call__(self, x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.clip((x - self.mean) / np.sqrt(self.var + 1e-8), -10, 10), dtype=torch.float32)


def flat(obs: dict) -> np.ndarray:
    """(N, features): every observation key in sorted order, flattened."""
    return np.concatenate([np.asarray(obs[k], dtype=np.float64).reshape(len(obs[k]), -1) for k in sorted(obs)], 1)


class Agent(nn.Module):
    def __init__(self, n_obs: int, n_act: int) -> None:
        super().__init__()
        self.critic = nn.Sequential(nn.Linear(n_obs, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(), nn.Linear(64, 1))
        self.actor = nn.Sequential(nn.Linear(n_obs, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh(), nn.Linear(64, n_act))
        self.log_std = nn.Parameter(torch.full((n_act,), -0.5))

    def dist(self, x: torch.Tensor) -> torch.distributions.Normal:
        return torch.distributions.Normal(self.actor(x), self.log_std.exp())


class TorchPolicy:
    """The trained actor as a fovgym policy (``reset`` and ``act``) for the evaluation."""

    def __init__(self, agent: Agent, norm: RunningNorm) -> None:
        self.agent, self.norm = agent, norm

    def reset(self) -> None:
        pass

    def act(self, obs: dict) -> np.ndarray:
        with torch.no_grad():
            mean = self.agent.actor(self.norm(flat({k: v[None] for k, v in obs.items()})))
        return mean[0].clamp(-1, 1).numpy().astype(np.float32)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="fovgym/FovNavRandom-v1")
    p.add_argument("--steps", type=int, default=1_000_000)
    p.add_argument("--n-envs", type=int, default=128)
    p.add_argument("--n-steps", type=int, default=32, help="steps per sub-env per rollout")
    p.add_argument("--epochs", type=int, default=8)
    p.add_argument("--minibatch", type=int, default=2048)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--lam", type=float, default=0.95)
    p.add_argument("--clip", type=float, default=0.2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, default=20, help="held-out evaluation episodes (PyBullet)")
    p.add_argument("--out", type=Path, default=Path("runs/agents/ppo_torch"))
    args = p.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    envs = gym.make_vec(args.env, num_envs=args.n_envs, vectorization_mode="vector_entry_point", config=ENV_CONFIG)
    obs, _ = envs.reset(seed=args.seed)
    x = flat(obs)
    norm, n, t = RunningNorm(x.shape[1]), args.n_envs, args.n_steps
    agent = Agent(x.shape[1], envs.single_action_space.shape[0])
    optim = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)
    restarting = np.zeros(n, dtype=bool)           # NEXT_STEP: this step only resets the sub-env
    for _ in range(max(1, args.steps // (n * t))):
        xs, acts, logps, rews, dones, vals, valid = [], [], [], [], [], [], []
        for _ in range(t):                          # rollout: t steps of every sub-env
            norm.update(x)
            with torch.no_grad():
                xt = norm(x)
                d = agent.dist(xt)
                a = d.sample()
                xs.append(xt), acts.append(a), logps.append(d.log_prob(a).sum(1)), vals.append(agent.critic(xt)[:, 0])
            obs, r, term, trunc, _ = envs.step(a.clamp(-1, 1).numpy())
            valid.append(torch.as_tensor(~restarting))
            rews.append(torch.as_tensor(r, dtype=torch.float32)), dones.append(torch.as_tensor(term | trunc))
            restarting = term | trunc
            x = flat(obs)
        with torch.no_grad():                       # GAE over the rollout
            next_v = agent.critic(norm(x))[:, 0]
            adv, last = torch.zeros(t, n), torch.zeros(n)
            for k in reversed(range(t)):
                v_next = next_v if k == t - 1 else vals[k + 1]
                live = (~dones[k]).float()
                delta = rews[k] + args.gamma * v_next * live - vals[k]
                last = delta + args.gamma * args.lam * live * last
                adv[k] = last
            ret = adv + torch.stack(vals)
        keep = torch.stack(valid).reshape(-1)
        b_x, b_a = torch.cat(xs)[keep], torch.cat(acts)[keep]
        b_logp, b_adv, b_ret = torch.cat(logps)[keep], adv.reshape(-1)[keep], ret.reshape(-1)[keep]
        for _ in range(args.epochs):                # clipped-surrogate updates on minibatches
            for idx in torch.randperm(len(b_x)).split(args.minibatch):
                d = agent.dist(b_x[idx])
                ratio = (d.log_prob(b_a[idx]).sum(1) - b_logp[idx]).exp()
                a_n = (b_adv[idx] - b_adv[idx].mean()) / (b_adv[idx].std() + 1e-8)
                pg = -torch.min(ratio * a_n, ratio.clamp(1 - args.clip, 1 + args.clip) * a_n).mean()
                v_loss = 0.5 * ((agent.critic(b_x[idx])[:, 0] - b_ret[idx]) ** 2).mean()
                optim.zero_grad()
                (pg + 0.5 * v_loss).backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                optim.step()
    envs.close()

    spec = PolicySpec("ppo_torch", "agents/ppo_torch.py", env_id=args.env, interface={"observation": {"rna": "sdf"}},
                      build=lambda env: TorchPolicy(agent, norm))
    result = evaluate([spec, "rna_planner"], scenarios=["random"], seeds=range(10000, 10000 + args.episodes),
                      out=args.out, env_id=args.env, env_config={"layout": {"pool_seed": 7}}, figures=False,
                      verbose=False)
    print(markdown_table(result.rows), end="")


if __name__ == "__main__":
    main()
