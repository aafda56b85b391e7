"""Studies on a 2-node Ray cluster on this machine (``ray.cluster_utils.Cluster``: a head of
0 CPUs, as Ray advises for clusters, and a worker node of 1 CPU, so trials run one at a
time, on the worker; one core in all): the worker node is removed (its raylet and workers killed) while one of
its trials trains; the trial must resume from its checkpoint on another node, finished
trials must be kept, and no file may be torn or lost. Prints the measured recovery times
(docs/scaling.md). Markers ``ray`` and ``slow`` (1-2 minutes). And ``fovgym study --address`` from another
process joins such a cluster, runs its trial on the worker node and leaves the cluster up
(marker ``ray``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

ray = pytest.importorskip("ray")

from ray.cluster_utils import Cluster  # noqa: E402

from fovgym.rl.checkpoints import complete_checkpoints, latest_checkpoint, read_manifests  # noqa: E402
from fovgym.rl.study.config import load_study  # noqa: E402
from fovgym.rl.study.results import TRIAL_FILE, WORKER_FILE, trial_dir  # noqa: E402
from fovgym.rl.study.runner import run_study  # noqa: E402

pytestmark = pytest.mark.ray
REPO = Path(__file__).resolve().parents[2]
FAST_ENV = {"rna": {"resolution": 0.1}}
VARIANTS = {"rna": []}
SEEDS = (0, 1)
STEPS = 4096


def _study_yaml(tmp_path: Path, steps: int = STEPS, seeds: tuple[int, ...] = SEEDS) -> Path:
    recipe = {"name": "tiny", "total_timesteps": steps, "n_envs": 1, "vec_env": "dummy", "checkpoint_freq": 256,
              "progress_bar": False,
              "env": {"id": "fovgym/FovNav-v0", "scenario": "paper_sim", "max_episode_steps": 40, "config": FAST_ENV},
              "ppo": {"n_steps": 128, "batch_size": 64, "n_epochs": 2, "net_arch": [16]}, "eval": {"freq": 0}}
    (tmp_path / "recipe.yaml").write_text(yaml.safe_dump(recipe))
    study = {"name": "tiny", "recipe": str(tmp_path / "recipe.yaml"), "variants": VARIANTS, "seeds": list(seeds),
             "max_failures": 2, "evaluation": {
                 "validation": {"scenario": "paper_sim", "seeds": "20000-20001", "env_config": FAST_ENV},
                 "sets": {"paper_sim": {"scenario": "paper_sim", "seeds": "10000-10001", "env_config": FAST_ENV}},
                 "baselines": ["straight"]},
             "report": {"comparisons": [], "resamples": 200}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study))
    return path


def _trials(study_dir: Path) -> dict[tuple[str, int], Path]:
    return {(v, s): trial_dir(study_dir, v, s) for v in VARIANTS for s in SEEDS}


def _read_worker(run: Path) -> dict | None:
    try:
        return json.loads((run / WORKER_FILE).read_text())
    except (OSError, ValueError):
        return None


def _remove_node_mid_trial(cluster: Cluster, node, study_dir: Path, seen: dict, running: threading.Thread) -> None:
    """Once a trial has finished, remove ``node`` (no graceful exit) while a trial on it has a
    checkpoint and no result; then add a fresh node of 1 CPU (a replacement) and time when
    the trial's retry starts (a new ``worker.json``) and when it finishes (``trial.json``).
    Runs in the main thread (Ray's ``Cluster.add_node`` sets signal handlers) while the study
    runs in ``running``."""
    while running.is_alive() and "removed_at" not in seen:
        trials = _trials(study_dir)
        finished = {k: t for k, t in trials.items() if (t / TRIAL_FILE).exists()}
        for key, run in trials.items():
            worker = _read_worker(run)
            if (finished and worker is not None and worker.get("node") == node.node_id
                    and latest_checkpoint(run) is not None and not (run / TRIAL_FILE).exists()):
                seen.update(key=key, pid=worker["pid"], checkpoint=latest_checkpoint(run).num_timesteps,
                            finished={k: (t / TRIAL_FILE).stat().st_mtime_ns for k, t in finished.items()})
                seen["removed_at"] = time.monotonic()
                cluster.remove_node(node, allow_graceful=False)
                seen["removed_s"] = time.monotonic() - seen["removed_at"]
                seen["replacement"] = cluster.add_node(num_cpus=1).node_id
                seen["replacement_s"] = time.monotonic() - seen["removed_at"]
                break
        time.sleep(0.02)
    if "removed_at" not in seen:
        return
    run = trial_dir(study_dir, *seen["key"])
    while running.is_alive():
        worker = _read_worker(run)
        if "retry_s" not in seen and worker is not None and worker["pid"] != seen["pid"]:
            seen["retry_s"] = time.monotonic() - seen["removed_at"]
            seen["retry_node"] = worker.get("node")
        if (run / TRIAL_FILE).exists():
            seen["finished_s"] = time.monotonic() - seen["removed_at"]
            return
        time.sleep(0.02)


@pytest.mark.slow
def test_a_study_survives_losing_a_node_mid_trial(tmp_path):
    study = load_study(_study_yaml(tmp_path))
    study_dir = tmp_path / "study"
    cluster = Cluster(initialize_head=True, connect=True, head_node_args={"num_cpus": 0})
    try:
        worker_node = cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        assert len([n for n in ray.nodes() if n["Alive"]]) == 2
        seen: dict = {}
        outcome: dict = {}

        def study_thread() -> None:
            try:
                outcome["result"] = run_study(study, study_dir, verbose=0)
            except BaseException as exc:       # re-raised in the test below
                outcome["error"] = exc
        running = threading.Thread(target=study_thread, daemon=True)
        t0 = time.monotonic()
        running.start()
        _remove_node_mid_trial(cluster, worker_node, study_dir, seen, running)
        running.join(timeout=600)
        wall = time.monotonic() - t0
        assert not running.is_alive(), "the study did not end within 10 min"
        if "error" in outcome:
            raise outcome["error"]
        result = outcome["result"]
    finally:
        ray.shutdown()                 # the driver first: Cluster.shutdown refuses a connected head
        cluster.shutdown()
    assert "removed_at" in seen, "no trial was seen on the worker node with a checkpoint after a finished one"
    print(f"\nmulti-node recovery: node removed in {seen['removed_s']:.1f} s, replacement up after "
          f"{seen['replacement_s']:.1f} s; the trial's retry started "
          f"{seen.get('retry_s', float('nan')):.1f} s and finished {seen.get('finished_s', float('nan')):.1f} s "
          f"after the removal (killed at its {seen['checkpoint']}-step checkpoint); study {wall:.1f} s")
    assert result.status["finished"] == len(VARIANTS) * len(SEEDS) and not result.errors, result.status

    run = trial_dir(study_dir, *seen["key"])
    worker = json.loads((run / WORKER_FILE).read_text())
    summary = json.loads((run / "summary.json").read_text())
    assert worker["pid"] != seen["pid"] and worker["resume"], "the retry runs in a new worker and resumes"
    assert worker["node"] != worker_node.node_id, "the retry runs on another node"
    assert summary["resumed_from"] is not None and summary["resumed_from"] >= seen["checkpoint"], summary
    assert summary["num_timesteps"] == STEPS

    trials = _trials(study_dir)
    for key, stamp in seen["finished"].items():        # finished before the loss: kept, not rerun
        assert (trials[key] / TRIAL_FILE).stat().st_mtime_ns == stamp, key
    for key, trial in trials.items():                    # nothing torn or lost
        data = json.loads((trial / TRIAL_FILE).read_text())
        assert data["num_timesteps"] == STEPS and set(data["metrics"]) == {"validation", "paper_sim"}
        manifests = list(read_manifests(trial))
        assert len(manifests) == STEPS // 256 and len(complete_checkpoints(trial)) == len(manifests), key
        assert (trial / "final_model.zip").is_file() and (trial / "eval" / "paper_sim" / "summary.json").is_file()
    for path in study_dir.rglob("*.json"):              # every JSON fovgym wrote is complete (Tune's
        if "tune" not in path.relative_to(study_dir).parts:   # own search state is a pickle named .json)
            json.loads(path.read_text())
    assert (study_dir / "baselines" / "paper_sim" / "summary.json").is_file()


@pytest.mark.slow   # 38 s alone, beyond its 300 s timeout beside CI's main lane on 2026-12-25: a two-node cluster
def test_fovgym_study_joins_a_cluster_by_address_and_leaves_it_running(tmp_path):
    config = _study_yaml(tmp_path, steps=512, seeds=(0,))
    study_dir = tmp_path / "study"
    cluster = Cluster(initialize_head=True, connect=True, head_node_args={"num_cpus": 0})
    try:
        worker_node = cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        env = {**os.environ, "PYTHONPATH": str(REPO)}
        done = subprocess.run([sys.executable, "-m", "fovgym.cli", "study", "--config", str(config), "--study-dir",
                               str(study_dir), "--address", cluster.address, "--verbose", "0"],
                              env=env, cwd=REPO, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
        assert "1/1 trials finished" in done.stdout, done.stdout[-2000:]
        worker = json.loads((trial_dir(study_dir, "rna", 0) / WORKER_FILE).read_text())
        assert worker["node"] == worker_node.node_id                 # the head has no CPU for it
        assert len([n for n in ray.nodes() if n["Alive"]]) == 2      # the CLI did not stop the cluster
    finally:
        ray.shutdown()                 # the driver first: Cluster.shutdown refuses a connected head
        cluster.shutdown()
