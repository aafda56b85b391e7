"""Where a PPO training step's time goes on the native batched env (cProfile).

python scripts/profile_training.py [--envs 32 256] [--rollouts 3] [--steps 4096]

FovNavRandom-v0 with a 32-layout pool and ``rna: sdf``, same-step autoreset, through
NativeVecEnv, VecMonitor and VecNormalize (as the recipe wraps it), trained by plain SB3 PPO
(n_steps = steps / n_envs, batch 1024, 10 epochs, 1 torch thread unless --threads). Prints, per
n_envs, the share of the wall time in each part (cumulative cProfile time of the part's
function, less the parts nested in it), ms per env step, and the raw env's per-call cost.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import fovgym  # noqa: F401
from fovgym.envs.config import config_for
from fovgym.envs.layout_source import prepare_pool
from fovgym.rl.sb3_vec import NativeVecEnv

ENV_ID = "fovgym/FovNavRandom-v0"
CONFIG = {"observation": {"rna": "sdf"}, "layout": {"pool_size": 32}}

# (label, file suffix, function name): the cumulative time of each; "self" parts are the
# outer ones less what is listed inside them.
PARTS = [
    ("learn (total)", "on_policy_algorithm.py", "learn"),
    ("collect_rollouts", "on_policy_algorithm.py", "collect_rollouts"),
    ("VecNormalize.step_wait", "vec_normalize.py", "step_wait"),
    ("VecMonitor.step_wait", "vec_monitor.py", "step_wait"),
    ("NativeVecEnv.step_wait", "sb3_vec.py", "step_wait"),
    ("FovNavVectorEnv.step", "vector.py", "step"),
    ("policy forward (rollout)", "policies.py", "forward"),
    ("obs_as_tensor", "utils.py", "obs_as_tensor"),
    ("rollout_buffer.add", "buffers.py", "add"),
    ("callback.on_step", "callbacks.py", "on_step"),
    ("compute_returns_and_advantage", "buffers.py", "compute_returns_and_advantage"),
    ("PPO.train (update)", "ppo.py", "train"),
    ("rollout_buffer.get", "buffers.py", "get"),
    ("evaluate_actions", "policies.py", "evaluate_actions"),
    ("backward", "_tensor.py", "backward"),
    ("optimizer.step", "optimizer.py", "wrapper"),
]


def make_env(n: int):
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode="SameStep",
                        config=CONFIG)


def cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    total = 0.0
    for (file, _, fn), (_, _, _, ct, _) in stats.stats.items():
        if fn == name and file.endswith(suffix):
            total += ct
    return total


def raw_call_ms(n: int, steps: int = 300) -> float:
    venv = make_env(n)
    venv.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, n, 2))
    for a in actions[:50]:
        venv.step(a)
    t = time.perf_counter()
    for a in actions:
        venv.step(a)
    return (time.perf_counter() - t) / steps * 1e3


def profile(n: int, rollouts: int, steps: int, threads: int, top: int = 0) -> None:
    torch.set_num_threads(threads)
    venv = VecNormalize(VecMonitor(NativeVecEnv(make_env(n)), info_keywords=("is_success",)), gamma=0.99)
    n_steps = max(1, steps // n)
    model = PPO("MultiInputPolicy", venv, n_steps=n_steps, batch_size=1024, n_epochs=10, seed=0, device="cpu",
                policy_kwargs={"net_arch": [64, 64]}, verbose=0)
    model.learn(n_steps * n)                                  # warm-up rollout
    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.enable()
    model.learn(rollouts * n_steps * n, reset_num_timesteps=False)
    prof.disable()
    wall = time.perf_counter() - t
    st = pstats.Stats(prof)
    env_steps = rollouts * n_steps * n
    print(f"\n## n_envs {n}: {env_steps} env steps in {wall:.2f} s = {env_steps / wall:,.0f} steps/s "
          f"(profiled; n_steps {n_steps}, batch 1024, 10 epochs, {threads} torch thread(s))")
    c = {label: cumulative(st, suffix, name) for label, suffix, name in PARTS}
    rows = [
        ("env: FovNavVectorEnv.step", c["FovNavVectorEnv.step"]),
        ("adapter: NativeVecEnv.step_wait less env", c["NativeVecEnv.step_wait"] - c["FovNavVectorEnv.step"]),
        ("VecMonitor less inner", c["VecMonitor.step_wait"] - c["NativeVecEnv.step_wait"]),
        ("VecNormalize less inner", c["VecNormalize.step_wait"] - c["VecMonitor.step_wait"]),
        ("policy forward (rollout)", c["policy forward (rollout)"]),
        ("obs_as_tensor", c["obs_as_tensor"]),
        ("rollout_buffer.add", c["rollout_buffer.add"]),
        ("callbacks", c["callback.on_step"]),
        ("rest of collect_rollouts", c["collect_rollouts"] - c["VecNormalize.step_wait"]
         - c["policy forward (rollout)"] - c["obs_as_tensor"] - c["rollout_buffer.add"] - c["callback.on_step"]),
        ("PPO update: PPO.train", c["PPO.train (update)"]),
        ("  of which evaluate_actions", c["evaluate_actions"]),
        ("  of which backward", c["backward"]),
        ("  of which optimizer.step", c["optimizer.step"]),
        ("  of which rollout_buffer.get", c["rollout_buffer.get"]),
    ]
    for label, sec in rows:
        print(f"{label:45s} {sec:7.2f} s {sec / wall:6.1%}  {sec / env_steps * 1e6:7.1f} us/env step")
    print(f"{'raw env, ms per call (unprofiled)':45s} {raw_call_ms(n):7.2f} ms")
    if top:
        st.sort_stats("tottime").print_stats(top)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--envs", type=int, nargs="+", default=[32, 256])
    parser.add_argument("--rollouts", type=int, default=3)
    parser.add_argument("--steps", type=int, default=4096, help="env steps per rollout (all envs)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--top", type=int, default=0, help="also print the top functions by own time")
    args = parser.parse_args()
    prepare_pool(config_for(ENV_ID, "random", CONFIG), progress=False)
    for n in args.envs:
        profile(n, args.rollouts, args.steps, args.threads, args.top)


if __name__ == "__main__":
    main()
