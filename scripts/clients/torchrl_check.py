"""torchrl (0.15) on fovgym: a client recipe (docs/clients.md).

Wraps fovgym/FovNav-v2 with torchrl's GymEnv, runs torchrl's check_env_specs and a short
random rollout, and prints the rollout's keys and shapes. torchrl renames the observation's
``state`` key to ``observation`` (its conventional name); the other keys keep their names.
Then the same for the batched env (gym.make_vec(..., vectorization_mode="vector_entry_point"))
through GymWrapper: torchrl takes a gymnasium VectorEnv made with autoreset_mode="Disabled"
(or "SameStep", which fails on fovgym's nested info) and resets the sub-envs that ended with
options={"reset_mask": ...}, which fovgym's batched env implements.

    python scripts/clients/torchrl_check.py --steps 50

Needs the [clients] extra (pip install -e ".[clients]").
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import torch
from torchrl.envs import GymEnv, GymWrapper, check_env_specs

import fovgym  # noqa: F401  (registers the fovgym/... ids, which GymEnv looks up)


def describe(rollout) -> None:
    """Each leaf of a rollout with its shape (batch dims first)."""
    for key in sorted(rollout.keys(True, True), key=lambda k: (k,) if isinstance(k, str) else k):
        name = key if isinstance(key, str) else "/".join(key)
        print(f"  {name:24s} {tuple(rollout.get(key).shape)}  {rollout.get(key).dtype}")


def check_partial_resets(rollout) -> int:
    """Across steps, a sub-env that did not end carries its observation on; one that ended starts
    anew (torchrl reset only it). Returns the number of episode ends seen."""
    done = rollout["next", "done"][..., :-1, 0]
    carried = rollout["next", "observation"][..., :-1, :]
    following = rollout["observation"][..., 1:, :]
    same = (carried == following).all(-1)
    assert same[~done].all(), "a sub-env that had not ended did not carry its observation on"
    assert not same[done].any(), "a sub-env that ended was not reset"
    return int(done.sum())


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="fovgym/FovNav-v2")
    parser.add_argument("--steps", type=int, default=50, help="rollout length")
    parser.add_argument("--num-envs", type=int, default=4, help="sub-envs of the batched env")
    args = parser.parse_args(argv)
    torch.manual_seed(0)

    env = GymEnv(args.env)
    check_env_specs(env)
    print(f"GymEnv({args.env!r}): check_env_specs passed")
    rollout = env.rollout(args.steps)
    print(f"random rollout: batch {tuple(rollout.batch_size)}")
    describe(rollout)
    env.close()

    venv = gym.make_vec(args.env, num_envs=args.num_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode="Disabled", max_episode_steps=max(2, args.steps // 3))
    batched = GymWrapper(venv)
    check_env_specs(batched)
    print(f"GymWrapper(make_vec({args.env!r}, num_envs={args.num_envs})): check_env_specs passed")
    rollout = batched.rollout(args.steps, break_when_any_done=False)
    ends = check_partial_resets(rollout)
    print(f"random rollout: batch {tuple(rollout.batch_size)}, {ends} episode ends, each sub-env reset on its own")
    batched.close()


if __name__ == "__main__":
    main()
