"""How often the view shield replaces each shielded policy's action (the share of steps with
info["shield"] = 1), on the same seeds as ``fovgym eval``.

    python scripts/shield_interventions.py shielded:straight name=shielded:RUN ... \
        --env fovgym/FovNavRandom-v0 --scenario random --seeds 10000-10029 --out docs/shield_interventions.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym

import fovgym  # noqa: F401
from fovgym.core.atomic_files import write_json_atomic
from fovgym.rl.episode import run_episode
from fovgym.rl.evaluate import env_id_for
from fovgym.rl.policy_specs import ShieldedPolicy, parse_policy
from fovgym.rl.seeds import parse_seeds


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="+")
    p.add_argument("--env", default="fovgym/FovNav-v0")
    p.add_argument("--scenario", default="paper_sim")
    p.add_argument("--seeds", default="10000-10019")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    rows = []
    for text in args.policies:
        spec = parse_policy(text)
        config = {"observation": spec.observation} if spec.observation is not None else {}
        env = gym.make(env_id_for(spec.env_id or args.env, args.scenario), scenario=args.scenario, config=config)
        policy = spec.build(env)
        if not isinstance(policy, ShieldedPolicy):
            raise ValueError(f"{text}: expected a shielded: policy spec")
        for seed in parse_seeds(args.seeds):
            run_episode(env, policy, seed, spec.label, args.scenario, float("nan"))
        env.close()
        row = {"policy": spec.label, "steps": policy.steps, "interventions": policy.interventions,
               "share": policy.interventions / max(policy.steps, 1)}
        rows.append(row)
        print(f"{row['policy']}: {row['interventions']} of {row['steps']} steps ({row['share']:.1%})", flush=True)
    write_json_atomic(args.out, {"env": args.env, "scenario": args.scenario, "seeds": args.seeds, "rows": rows})


if __name__ == "__main__":
    main()
