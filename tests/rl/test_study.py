"""Studies on a real local Ray instance (marker ``ray``; skipped without Ray): a tiny study
of 2 variants x 2 seeds with a killed trial worker (retried, continuing from its
checkpoint), a resume that reruns nothing, and a killed driver resumed with
``fovgym study --resume``. Each trial trains a few thousand steps on paper_sim."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

ray = pytest.importorskip("ray")

from fovgym.rl.checkpoints import latest_checkpoint  # noqa: E402
from fovgym.rl.recipe import load_recipe  # noqa: E402
from fovgym.rl.study.config import load_study, variant_recipe  # noqa: E402
from fovgym.rl.study.report import make_report  # noqa: E402
from fovgym.rl.study.results import TRIAL_FILE, WORKER_FILE, trial_dir  # noqa: E402
from fovgym.rl.study.runner import run_study  # noqa: E402

pytestmark = pytest.mark.ray
REPO = Path(__file__).resolve().parents[2]
FAST_ENV = {"rna": {"resolution": 0.1}}
VARIANTS = {"rna": [], "no_rna": ["env.config.observation.rna=none"]}


def _study_yaml(tmp_path: Path, steps: int) -> Path:
    recipe = {"name": "tiny", "total_timesteps": steps, "n_envs": 1, "vec_env": "dummy", "checkpoint_freq": 256,
              "progress_bar": False,
              "env": {"id": "fovgym/FovNav-v0", "scenario": "paper_sim", "max_episode_steps": 40, "config": FAST_ENV},
              "ppo": {"n_steps": 128, "batch_size": 64, "n_epochs": 2, "net_arch": [16]}, "eval": {"freq": 0}}
    (tmp_path / "recipe.yaml").write_text(yaml.safe_dump(recipe))
    study = {"name": "tiny", "recipe": str(tmp_path / "recipe.yaml"), "variants": VARIANTS, "seeds": [0, 1],
             "max_failures": 2,
             "evaluation": {"validation": {"scenario": "paper_sim", "seeds": "20000-20001", "env_config": FAST_ENV},
                            "sets": {"paper_sim": {"scenario": "paper_sim", "seeds": "10000-10001",
                                                   "env_config": FAST_ENV}}},
             "report": {"comparisons": [["rna", "no_rna"]], "resamples": 200}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study))
    return path



def _trials(study_dir: Path) -> dict[tuple[str, int], Path]:
    return {(v, s): trial_dir(study_dir, v, s) for v in VARIANTS for s in (0, 1)}


def _kill_a_running_trial(study_dir: Path, killed: dict, stop: threading.Event) -> None:
    """Kill (SIGKILL) the worker process of the first trial seen with a checkpoint and no result."""
    while not stop.is_set():
        for key, run in _trials(study_dir).items():
            worker = run / WORKER_FILE
            if worker.is_file() and latest_checkpoint(run) is not None and not (run / TRIAL_FILE).exists():
                pid = json.loads(worker.read_text())["pid"]
                os.kill(pid, signal.SIGKILL)
                killed.update(key=key, pid=pid)
                return
        time.sleep(0.05)


def test_tiny_study_retries_a_killed_trial_and_resumes_without_rerunning(tmp_path, local_ray):
    study = load_study(_study_yaml(tmp_path, 2048))
    study_dir = tmp_path / "study"
    killed: dict = {}
    stop = threading.Event()
    killer = threading.Thread(target=_kill_a_running_trial, args=(study_dir, killed, stop), daemon=True)
    killer.start()
    try:
        result = run_study(study, study_dir, verbose=0)
    finally:
        stop.set()
        killer.join(timeout=5)
    assert result.status["finished"] == 4 and not result.errors, result.status
    assert killed, "no trial was seen running with a checkpoint"
    run = trial_dir(study_dir, *killed["key"])
    summary = json.loads((run / "summary.json").read_text())
    worker = json.loads((run / WORKER_FILE).read_text())
    assert worker["pid"] != killed["pid"] and worker["resume"], "the retry runs in a new worker and resumes"
    assert summary["resumed_from"] is not None and summary["num_timesteps"] == 2048, summary
    for _key, trial in _trials(study_dir).items():
        data = json.loads((trial / TRIAL_FILE).read_text())
        assert set(data["metrics"]) == {"validation", "paper_sim"} and data["num_timesteps"] == 2048
        assert (trial / "eval" / "paper_sim" / "summary.json").is_file()
    assert (study_dir / "baselines" / "paper_sim" / "summary.json").is_file()
    assert (study_dir / "study.json").is_file() and set(result.status["shipped"]) == set(VARIANTS)

    # a finished study resumed: no trial is rerun
    stamps = {k: (t / TRIAL_FILE).stat().st_mtime_ns for k, t in _trials(study_dir).items()}
    again = run_study(None, study_dir, resume=True, verbose=0)
    assert again.status["finished"] == 4
    assert stamps == {k: (t / TRIAL_FILE).stat().st_mtime_ns for k, t in _trials(study_dir).items()}

    rep = make_report(study_dir)
    assert rep.data["variants"]["rna"]["runs"] == 2 and "rna_planner" in rep.data["baselines"]
    assert rep.outputs["profile"].stat().st_size > 0

    with pytest.raises(FileExistsError, match="--resume"):
        run_study(study, study_dir, verbose=0)


@pytest.mark.slow       # ~170 s: CI runs the retry/resume test above; run this with -m "ray and slow"
def test_killed_driver_resumes_where_it_stopped(tmp_path):
    config = _study_yaml(tmp_path, 4096)
    study_dir = tmp_path / "study"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "fovgym.cli", "study", "--config", str(config), "--study-dir", str(study_dir),
           "--num-cpus", "2", "--verbose", "0"]
    driver = subprocess.Popen(cmd, env=env, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)     # its own process group: Ray's processes too
    trials = _trials(study_dir)

    def early(run: Path) -> bool:      # a checkpoint in its first quarter: far from finishing
        ckpt = latest_checkpoint(run)
        return ckpt is not None and ckpt.num_timesteps <= 1024 and not (run / TRIAL_FILE).exists()
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and driver.poll() is None:
            if any((t / TRIAL_FILE).exists() for t in trials.values()) and any(early(t) for t in trials.values()):
                break
            time.sleep(0.05)
        assert driver.poll() is None, "the study ended before it could be killed"
        driver.send_signal(signal.SIGKILL)
        driver.wait(timeout=30)
        time.sleep(3.0)                # trial workers notice the dead driver and exit
    finally:
        # Ray's agents outlive a SIGKILLed driver: end the process group this test started
        try:
            os.killpg(driver.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    finished = {k for k, t in trials.items() if (t / TRIAL_FILE).exists()}
    interrupted = {k for k, t in trials.items() if k not in finished and latest_checkpoint(t) is not None}
    assert finished and interrupted, (finished, interrupted)
    stamps = {k: (trials[k] / TRIAL_FILE).stat().st_mtime_ns for k in finished}

    resumed = subprocess.run([sys.executable, "-m", "fovgym.cli", "study", "--resume", str(study_dir),
                              "--num-cpus", "2", "--verbose", "0"], env=env, cwd=REPO, capture_output=True,
                             text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "4/4 trials finished" in resumed.stdout
    assert stamps == {k: (trials[k] / TRIAL_FILE).stat().st_mtime_ns for k in finished}, "finished trials rerun"
    for key in interrupted:
        summary = json.loads((trials[key] / "summary.json").read_text())
        assert summary["resumed_from"] is not None and summary["num_timesteps"] == 4096, (key, summary)
    for _key, trial in trials.items():
        assert json.loads((trial / TRIAL_FILE).read_text())["num_timesteps"] == 4096
    assert (study_dir / "report" / "report.md").is_file()


def test_shipped_study_config_builds_every_variant():
    study = load_study(REPO / "configs" / "study.yaml")
    with_rna = variant_recipe(study, "ppo_random_v2", 3)
    ablation = variant_recipe(study, "ppo_random_v2_no_rna", 3)
    no_scan = variant_recipe(study, "ppo_random_v2_no_scan", 3)
    assert with_rna.seed == ablation.seed == 3 and with_rna.total_timesteps == load_recipe("ppo").total_timesteps
    assert with_rna.env.config["observation"]["rna"] == "sdf" and ablation.env.config["observation"]["rna"] == "none"
    assert no_scan.env.config["observation"]["scan"] is False and with_rna.env.id == "fovgym/FovNavRandom-v2"
