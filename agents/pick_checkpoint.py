"""Pick a run's checkpoint on validation seeds: ``python agents/pick_checkpoint.py RUN_DIR``.

Every complete checkpoint of the run is evaluated (``agents/evaluate.py``) on the same
validation seeds (default 20000-20099: apart from training seeds 0.. and the test seeds
10000-10099 the README reports), and the pick is the checkpoint with the highest rate of
successes with every feature point in view at every step; ties go to the larger fraction
of steps in view, then to fewer steps. Writes ``<RUN_DIR>/pick/summary.{csv,json,md}``
(atomically, one row per checkpoint) and ``<RUN_DIR>/pick/pick.json``, and prints the
table and the ``agents/ship_policy.py --which step:N`` that ships the pick.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

if __package__ in (None, ""):                          # run as a script: make `agents` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.evaluate import RANDOM_SCENARIO, evaluate, json_safe, markdown_table, parse_seeds  # noqa: E402
from agents.train_ppo import CONFIG_FILE, complete_checkpoints, write_atomic  # noqa: E402
from fovgym.envs import FOVNAV_ID, FOVNAV_RANDOM_ID  # noqa: E402
from fovgym.errors import ScenarioError  # noqa: E402


def pick_key(row: Mapping[str, Any]) -> tuple[float, float, float]:
    """Sort key of a checkpoint's row: larger is better (see the module doc)."""
    return (row["success_in_view_rate"], row["in_view_fraction"], -row["num_timesteps"])


def pick(run_dir: str | Path, seeds: Sequence[int] = tuple(range(20_000, 20_100)),
         env_config: Mapping[str, Any] | None = None, verbose: bool = True) -> dict[str, Any]:
    """Evaluate every complete checkpoint of ``run_dir`` on ``seeds`` and pick one.

    The env and scenario are the run's (``config.yaml``): a run on random layouts is
    evaluated on ``scenario: random``; ``env_config`` adds evaluation env overrides (for
    example another ``layout.pool_seed`` to validate on layouts the run never saw).

    Returns:
        {"num_timesteps": the pick's steps, "rows": one summary row per checkpoint, ...}.

    Raises:
        FileNotFoundError: no config.yaml or no complete checkpoint in ``run_dir``.
    """
    run_dir = Path(run_dir)
    config_path = run_dir / CONFIG_FILE
    if not config_path.is_file():
        raise FileNotFoundError(f"{config_path}: missing (is {run_dir} a training run directory?)")
    env = (yaml.safe_load(config_path.read_text()) or {}).get("env", {})
    checkpoints = complete_checkpoints(run_dir)
    if not checkpoints:
        raise FileNotFoundError(f"{run_dir}: no complete checkpoint")
    steps = [c.num_timesteps for c in checkpoints]
    specs = [f"step:{c.num_timesteps}={c.model}" for c in checkpoints]
    env_id = env.get("id", FOVNAV_ID)
    scenario = env.get("scenario") or (RANDOM_SCENARIO if env_id == FOVNAV_RANDOM_ID else "paper_sim")
    out = run_dir / "pick"
    result = evaluate(specs, scenarios=[scenario], seeds=seeds, out=out, env_id=env_id,
                      env_config=env_config, figures=False, verbose=verbose)
    rows = [{**row, "num_timesteps": n} for row, n in zip(result.rows, steps)]
    best = max(rows, key=pick_key)
    chosen = {"num_timesteps": best["num_timesteps"], "seeds": [int(seeds[0]), int(seeds[-1])],
              "env_config": dict(env_config or {}),
              "rule": "max success_in_view_rate, then in_view_fraction, then fewer steps", "rows": rows}
    write_atomic(out / "pick.json", json.dumps(json_safe(chosen), indent=2).encode())
    return chosen


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, help="training run directory (holds config.yaml, checkpoints/)")
    parser.add_argument("--seeds", default="20000-20099", help="validation seeds (default 20000-20099)")
    parser.add_argument("--env-config", default=None, help="evaluation env overrides as YAML/JSON text")


def run_from_args(args: argparse.Namespace) -> dict[str, Any]:
    env_config = yaml.safe_load(args.env_config) if args.env_config else None
    if env_config is not None and not isinstance(env_config, dict):
        raise ScenarioError("--env-config", "", "expected a mapping of config sections")
    chosen = pick(args.run_dir, parse_seeds(args.seeds), env_config)
    print(markdown_table(chosen["rows"]), end="")
    n = chosen["num_timesteps"]
    print(f"pick: step {n} -> python agents/ship_policy.py {args.run_dir} --name NAME --which step:{n}")
    return chosen


def main(argv: list[str] | None = None) -> int:
    from agents.script import script_main

    return script_main("pick_checkpoint", __doc__, add_arguments, run_from_args,
                       (ScenarioError, FileNotFoundError), argv)


if __name__ == "__main__":
    sys.exit(main())
