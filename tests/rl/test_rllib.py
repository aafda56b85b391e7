"""RLlib PPO (marker ``ray``; skipped without Ray): two iterations with two env runners on a
local Ray instance, one runner killed (SIGKILL) after the first iteration and restarted,
then ``--resume`` for one more iteration, and ``fovgym eval`` of the run beside the planners
and an SB3 policy."""

from __future__ import annotations

import json
import os
import signal
import time

import pytest

ray = pytest.importorskip("ray")

from fovgym.cli import main  # noqa: E402
from fovgym.rl import recipe  # noqa: E402
from fovgym.rl.evaluate import evaluate  # noqa: E402
from fovgym.rl.policy import shipped_policies  # noqa: E402
from fovgym.rl.rllib.checkpoints import complete_rllib_checkpoints, is_rllib_run  # noqa: E402
from fovgym.rl.rllib.trainer import train_rllib  # noqa: E402

pytestmark = pytest.mark.ray
FAST_ENV = {"rna": {"resolution": 0.1}}
BATCH = 256
TINY = {
    "name": "rllib_smoke", "seed": 1, "total_timesteps": 2 * BATCH, "checkpoint_freq": BATCH, "engine": "rllib",
    "env": {"id": "fovgym/FovNav-v0", "scenario": "paper_sim", "max_episode_steps": 40, "config": FAST_ENV},
    "ppo": {"batch_size": 64, "n_epochs": 2, "net_arch": [16]},
    "rllib": {"num_env_runners": 2, "num_envs_per_env_runner": 1, "train_batch_size": BATCH,
              "max_num_env_runner_restarts": 3, "sample_timeout_s": 120},
}



def _runner_pids(algo) -> list[int]:
    return list(algo.env_runner_group.foreach_env_runner(lambda runner: os.getpid(), local_env_runner=False))


def test_rllib_trains_survives_a_killed_runner_resumes_and_evaluates(tmp_path, local_ray):
    run = tmp_path / "run"
    cfg = recipe.parse_train_config(TINY)
    seen: dict = {}

    def kill_one_runner(algo, iteration: int, result: dict) -> None:
        if iteration == 1:
            pids = _runner_pids(algo)
            assert len(pids) == 2 and len(set(pids)) == 2
            os.kill(pids[0], signal.SIGKILL)             # iteration 2 samples with the other one
            seen["killed"], seen["before"] = pids[0], pids
        elif iteration == 2:
            seen["healthy_during"] = algo.env_runner_group.num_healthy_remote_workers()
            # Ray restarts the actor; RLlib restores it (syncs weights and connector states)
            # at the start of the next iteration, or here when asked
            deadline = time.monotonic() + 120
            while not algo.restore_env_runners(algo.env_runner_group):
                assert time.monotonic() < deadline, "the killed env runner did not come back"
                time.sleep(0.5)
            seen["after"] = _runner_pids(algo)

    first = train_rllib(cfg, run, command="first", on_iteration=kill_one_runner)
    assert first.num_timesteps >= 2 * BATCH and len(first.iterations) == 2
    assert first.env_runner_restarts >= 1, first.iterations
    assert first.iterations[1]["env_steps"] == BATCH, "sampling went on with the healthy runner"
    assert seen["healthy_during"] == 1 and seen["killed"] not in seen["after"] and len(seen["after"]) == 2, seen
    assert [c.num_timesteps for c in complete_rllib_checkpoints(run)][-1] == first.num_timesteps
    assert is_rllib_run(run)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["env_runner_restarts"] >= 1 and summary["steps_per_s"] > 0
    assert summary["healthy_env_runners"] == 2

    # a half-written checkpoint (renamed folder without manifest) is never resumed from
    (run / "checkpoints" / "step_0000099999").mkdir()
    longer = recipe.parse_train_config({**TINY, "total_timesteps": 3 * BATCH})
    second = train_rllib(longer, run, resume=True, command="resume")
    assert second.resumed_from == first.num_timesteps and len(second.iterations) == 1
    assert second.num_timesteps >= 3 * BATCH
    assert json.loads((run / "summary.json").read_text())["commands"] == ["first", "resume"]

    policies = [f"rllib={run}", "rna_planner"] + [f"sb3=shipped:{n}" for n in shipped_policies()[:1]]
    result = evaluate(policies, seeds=[0], out=tmp_path / "eval", env_id="fovgym/FovNav-v0", env_config=FAST_ENV,
                      figures=False, verbose=False)
    rows = {r["policy"]: r for r in result.rows}
    assert set(rows) == {"rllib", "rna_planner", *(["sb3"] if shipped_policies() else [])}
    assert rows["rllib"]["episodes"] == 1 and rows["rllib"]["mean_path_length_m"] > 0   # it drove

    with pytest.raises(FileExistsError, match="--resume"):
        train_rllib(cfg, run)


def test_fovgym_train_engine_rllib_and_eval_commands(tmp_path, local_ray, capsys):
    run = tmp_path / "cli"
    path = tmp_path / "recipe.yaml"
    import yaml
    path.write_text(yaml.safe_dump({**TINY, "engine": "sb3", "total_timesteps": BATCH}))
    assert main(["train", "--config", str(path), "--engine", "rllib", "--run-dir", str(run)]) == 0
    assert "steps/s" in capsys.readouterr().out
    assert is_rllib_run(run)
    assert main(["eval", f"rl={run}", "straight", "--seeds", "0", "--out", str(tmp_path / "eval"), "--no-figures",
                 "--env", "fovgym/FovNav-v0", "--env-config", "{rna: {resolution: 0.1}}"]) == 0
    out = capsys.readouterr().out
    assert "| rl | 1 |" in out and "| straight | 1 |" in out


def test_default_recipe_trains_with_rllib_and_ends_with_a_quality_line(tmp_path, local_ray, capsys):
    """configs/ppo.yaml (FovNavRandom-v2) with --engine rllib on a tiny budget: the docs'
    command (docs/scaling.md) with a smaller batch; the quality check runs the RLlib policy."""
    run = tmp_path / "v2"
    assert main(["train", "--config", "ppo", "--engine", "rllib", "--steps", "256", "--n-envs", "2", "--set",
                 "ppo.n_steps=128", "--set", "ppo.batch_size=64", "--set", "env.config.layout.pool_size=2", "--set",
                 "rllib.num_env_runners=1", "--eval-episodes", "4", "--no-progress", "--run-dir", str(run)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["engine"] == "rllib" and summary["num_timesteps"] >= 256
    assert summary["quality"]["env"] == "pybullet" and summary["quality"]["episodes"] == 4
    assert last.startswith("quality: ") and "on 4 validation episodes" in last
