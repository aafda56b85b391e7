"""PPO from Stable-Baselines3 on fovgym's native batched env: a baseline to copy and edit.

    python agents/ppo_sb3.py --steps 1000000 --out runs/agents/ppo_sb3

Trains on ``--env`` (a random-layout id by default) with N sub-envs stepped as numpy arrays,
normalises observations and rewards (VecNormalize), saves the model, its statistics and
its env settings side by side, then scores it in the PyBullet env on held-out layouts with
fovgym's evaluation (the table of ``fovgym eval``). Public API only: ``gym.make_vec``,
``fovgym.rl.sb3_vec.NativeVecEnv`` (SB3 takes no Gymnasium vector env) and
``fovgym.rl.evaluate.evaluate``. ``fovgym train`` is the full-featured version of this
script (recipes, checkpoints, resume, RLlib).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import fovgym  # noqa: F401  (registers the fovgym/* ids)
from fovgym.rl.evaluate import evaluate
from fovgym.rl.sb3_vec import NativeVecEnv
from fovgym.rl.summary import markdown_table

ENV_CONFIG = {"observation": {"rna": "sdf"}, "layout": {"pool_size": 64}}
"""The RNA as a signed distance (a small MLP input) and a 64-layout training pool."""
HELD_OUT = {"layout": {"pool_seed": 7}}
"""Evaluation layouts from another pool than the training one: layouts the policy never saw."""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="fovgym/FovNavRandom-v1", help="env id")
    p.add_argument("--steps", type=int, default=1_000_000, help="env steps of training")
    p.add_argument("--n-envs", type=int, default=128, help="sub-envs of the batched env")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, default=20, help="held-out evaluation episodes (PyBullet)")
    p.add_argument("--out", type=Path, default=Path("runs/agents/ppo_sb3"))
    args = p.parse_args()
    torch.set_num_threads(1)                              # small MLPs: one thread is fastest on CPU

    # 1. the batched env, as SB3 wants it (same-step autoreset), with running normalisation
    venv = gym.make_vec(args.env, num_envs=args.n_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode="SameStep", config=ENV_CONFIG)
    env = VecNormalize(NativeVecEnv(venv), norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=0.99)
    env.seed(args.seed)

    # 2. PPO with a [64, 64] MLP over the concatenated observation keys (MultiInputPolicy)
    model = PPO("MultiInputPolicy", env, n_steps=max(8, 4096 // args.n_envs), batch_size=2048, n_epochs=8,
                learning_rate=3e-4, gamma=0.99, gae_lambda=0.95, clip_range=0.2, ent_coef=0.0,
                policy_kwargs={"net_arch": [64, 64], "log_std_init": -0.5}, seed=args.seed, device="cpu",
                verbose=0)
    model.learn(args.steps, progress_bar=False)

    # 3. model, normalisation statistics and env settings side by side: the files that
    #    fovgym's evaluation (and `fovgym eval PATH/model.zip`) reads
    args.out.mkdir(parents=True, exist_ok=True)
    model.save(args.out / "model.zip")
    env.save(str(args.out / "model.vecnormalize.pkl"))
    settings = {"env": {"id": args.env, "scenario": "random", "config": ENV_CONFIG}}
    (args.out / "model.yaml").write_text(yaml.safe_dump(settings))
    env.close()

    # 4. score it beside the RNA planner in the PyBullet env, on layouts it never saw
    result = evaluate([f"ppo={args.out / 'model.zip'}", "rna_planner"], scenarios=["random"],
                      seeds=range(10000, 10000 + args.episodes), out=args.out / "eval", env_id=args.env,
                      env_config=HELD_OUT, figures=False, verbose=False)
    print(markdown_table(result.rows), end="")


if __name__ == "__main__":
    main()
