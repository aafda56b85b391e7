"""Pick a run's checkpoint on validation seeds: ``python agents/pick_checkpoint.py RUN_DIR``.

Every complete checkpoint of the run is evaluated (:mod:`fovgym.rl.evaluate`) on the same
validation seeds (default 20000-20099), and the pick follows the validation rule
(:mod:`fovgym.rl.validation`): the checkpoint with the highest rate of successes with every
feature point in view at every step; ties go to the larger fraction of steps in view, then
to fewer steps. Writes ``<RUN_DIR>/pick/summary.{csv,json,md}``
(one row per checkpoint) and ``<RUN_DIR>/pick/pick.json``, each atomically.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from fovgym.core.atomic_files import write_json_atomic
from fovgym.envs import DEFAULT_ENV_ID
from fovgym.envs.config import variant_of
from fovgym.rl.checkpoints import complete_checkpoints
from fovgym.rl.evaluate import RANDOM_SCENARIO, evaluate
from fovgym.rl.runs import CONFIG_FILE
from fovgym.rl.seeds import parse_seeds
from fovgym.rl.validation import CHECKPOINT_RULE, VALIDATION_SEEDS, checkpoint_key

DEFAULT_SEEDS = tuple(parse_seeds(VALIDATION_SEEDS))


def pick(run_dir: str | Path, seeds: Sequence[int] = DEFAULT_SEEDS,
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
    env_id = env.get("id", DEFAULT_ENV_ID)
    scenario = env.get("scenario") or (RANDOM_SCENARIO if variant_of(env_id).random_layout else "paper_sim")
    out = run_dir / "pick"
    result = evaluate(specs, scenarios=[scenario], seeds=seeds, out=out, env_id=env_id,
                      env_config=env_config, figures=False, verbose=verbose)
    rows = [{**row, "num_timesteps": n} for row, n in zip(result.rows, steps)]
    best = max(rows, key=checkpoint_key)
    chosen = {"num_timesteps": best["num_timesteps"], "seeds": [int(seeds[0]), int(seeds[-1])],
              "env_config": dict(env_config or {}),
              "rule": CHECKPOINT_RULE, "rows": rows}
    write_json_atomic(out / "pick.json", chosen)
    return chosen

