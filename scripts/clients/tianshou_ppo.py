"""PPO from tianshou (2.1, its algorithm API) on fovgym/FovNav-v2: a client recipe (docs/clients.md).

tianshou's MLPs take a flat vector, so each env is wrapped in gymnasium's FlattenObservation
(the Dict's keys in sorted order: camera, rna, rna_sdf, scan, state: 1,077 floats). Trains for
--steps env steps, then prints the mean return of --test-episodes test episodes and the rate
at which tianshou's collector stepped the envs. Torch runs on one thread: on a small machine
its default threads slowed collection about five-fold (docs/clients.md).

    python scripts/clients/tianshou_ppo.py --steps 20000

Needs the [clients] extra (pip install -e ".[clients]").
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch
from tianshou.algorithm import PPO
from tianshou.algorithm.modelfree.reinforce import ProbabilisticActorPolicy
from tianshou.algorithm.optim import AdamOptimizerFactory
from tianshou.data import Collector, CollectStats, VectorReplayBuffer
from tianshou.env import DummyVectorEnv, VectorEnvNormObs
from tianshou.trainer import OnPolicyTrainerParams
from tianshou.utils.net.common import Net
from tianshou.utils.net.continuous import ContinuousActorProbabilistic, ContinuousCritic

import fovgym  # noqa: F401  (registers the fovgym/... ids)


def make_env(env_id: str) -> gym.Env:
    return gym.wrappers.FlattenObservation(gym.make(env_id))


def build_ppo(env: gym.Env, hidden: list[int], lr: float) -> PPO:
    """A Gaussian actor and a critic, two MLPs over the flat observation."""
    obs_dim, act_shape = env.observation_space.shape, env.action_space.shape
    actor = ContinuousActorProbabilistic(
        preprocess_net=Net(state_shape=obs_dim, hidden_sizes=hidden, activation=torch.nn.Tanh),
        action_shape=act_shape, unbounded=True)
    torch.nn.init.constant_(actor.sigma_param, -0.5)
    critic = ContinuousCritic(preprocess_net=Net(state_shape=obs_dim, hidden_sizes=hidden, activation=torch.nn.Tanh))

    def gaussian(loc_scale: tuple[torch.Tensor, torch.Tensor]) -> torch.distributions.Distribution:
        loc, scale = loc_scale
        return torch.distributions.Independent(torch.distributions.Normal(loc, scale), 1)

    # fovgym's actions are in [-1, 1] already: clip the Gaussian's samples, no rescaling
    policy = ProbabilisticActorPolicy(actor=actor, dist_fn=gaussian, action_space=env.action_space,
                                      action_scaling=False, action_bound_method="clip", deterministic_eval=True)
    return PPO(policy=policy, critic=critic, optim=AdamOptimizerFactory(lr=lr), gamma=0.99,
               gae_lambda=0.95, eps_clip=0.2, ent_coef=0.0, vf_coef=0.5, max_grad_norm=0.5)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="fovgym/FovNav-v2")
    parser.add_argument("--steps", type=int, default=20_000, help="env steps to train for")
    parser.add_argument("--envs", type=int, default=4, help="training envs (a DummyVectorEnv)")
    parser.add_argument("--test-episodes", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)                   # small MLPs: more threads only contend with the env

    train_envs = VectorEnvNormObs(DummyVectorEnv([lambda: make_env(args.env)] * args.envs))
    test_envs = VectorEnvNormObs(DummyVectorEnv([lambda: make_env(args.env)]), update_obs_rms=False)
    test_envs.set_obs_rms(train_envs.get_obs_rms())        # the test envs see the training statistics
    train_envs.seed(args.seed)
    test_envs.seed(args.seed + 10_000)

    algorithm = build_ppo(make_env(args.env), hidden=[128, 128], lr=3e-4)
    per_collect = min(args.steps, 512 * args.envs)
    train_collector = Collector[CollectStats](algorithm, train_envs, VectorReplayBuffer(per_collect, args.envs))
    train_collector.reset()
    result = algorithm.run_training(OnPolicyTrainerParams(
        training_collector=train_collector, max_epochs=1, epoch_num_steps=args.steps,
        collection_step_num_env_steps=per_collect, update_step_num_repetitions=4, batch_size=256,
        test_collector=None, verbose=False, show_progress=False))
    # tianshou 2.1's Collector leaves timing.train_time_collect at 0: collection is the rest of train_time
    timing = result.timing
    collect_s = timing.train_time - timing.train_time_update
    print(f"trained {result.train_step} steps in {timing.train_time:.1f} s: collect "
          f"{result.train_step / collect_s:.0f} steps/s, update {timing.train_time_update:.1f} s")

    algorithm.eval()
    test = Collector[CollectStats](algorithm, test_envs).collect(n_episode=args.test_episodes,
                                                                 reset_before_collect=True)
    print(f"mean test return over {test.n_collected_episodes} episodes: {test.returns_stat.mean:.2f} "
          f"(length {test.lens_stat.mean:.0f})")
    train_envs.close()
    test_envs.close()


if __name__ == "__main__":
    main()
