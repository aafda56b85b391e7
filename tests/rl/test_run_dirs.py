"""The run directory shared by both engines (fovgym.rl.runs): checkpoint manifests as runs
written before this layout still load, each engine sees only its own checkpoints, torn
manifests are skipped, and the Ray session starts and stops only what it made. No training
and no Ray needed (a fake ``ray`` module stands in for the session test)."""

from __future__ import annotations

import hashlib
import json
import sys
import types

import pytest

from fovgym.core.errors import ConfigError
from fovgym.rl import checkpoints, recipe, runs
from fovgym.rl.ray_session import ray_session
from fovgym.rl.rllib import checkpoints as rllib_checkpoints


def _sb3_checkpoint(run, steps: int) -> None:
    """An SB3 checkpoint as fovgym wrote it before fovgym.rl.runs existed (same bytes)."""
    folder = run / "checkpoints"
    folder.mkdir(parents=True, exist_ok=True)
    files = {}
    for name, data in ((f"step_{steps:010d}.zip", b"model %d" % steps),
                       (f"step_{steps:010d}.vecnormalize.pkl", b"stats %d" % steps)):
        (folder / name).write_bytes(data)
        files[name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    (folder / f"step_{steps:010d}.json").write_text(json.dumps({"num_timesteps": steps, "files": files,
                                                                "time": 1.0}))


def _rllib_checkpoint(run, steps: int) -> None:
    """An RLlib checkpoint folder with its manifest as fovgym wrote them before."""
    folder = run / "checkpoints" / f"step_{steps:010d}"
    (folder / rllib_checkpoints.MODULE_PATH).mkdir(parents=True)
    (run / "checkpoints" / f"step_{steps:010d}.json").write_text(json.dumps(
        {"engine": "rllib", "num_timesteps": steps, "iteration": 1, "time": 1.0}))


def test_old_manifests_load_and_each_engine_sees_its_own(tmp_path):
    run = tmp_path / "run"
    _sb3_checkpoint(run, 128)
    _sb3_checkpoint(run, 1024)
    _rllib_checkpoint(run, 512)
    (run / "checkpoints" / "step_0000002048.json").write_text('{"num_timesteps": 20')      # torn
    (run / "checkpoints" / "step_0000004096.json").write_text("[1, 2]")                    # not a manifest
    assert [c.num_timesteps for c in checkpoints.complete_checkpoints(run)] == [128, 1024]
    assert checkpoints.latest_checkpoint(run).model.name == "step_0000001024.zip"
    assert checkpoints.checkpoint_at(run, 128).stats.name == "step_0000000128.vecnormalize.pkl"
    assert checkpoints.checkpoint_at(run, 512) is None and checkpoints.checkpoint_at(run, 2048) is None
    assert [c.num_timesteps for c in rllib_checkpoints.complete_rllib_checkpoints(run)] == [512]
    # a model that no longer matches its manifest is never loaded
    (run / "checkpoints" / "step_0000001024.zip").write_bytes(b"model 1025")
    assert checkpoints.latest_checkpoint(run).num_timesteps == 128


def test_new_manifests_have_the_old_keys(tmp_path):
    path = runs.write_manifest(tmp_path, 2048, {"engine": "rllib", "iteration": 3})
    assert path == tmp_path / "checkpoints" / "step_0000002048.json"
    data = json.loads(path.read_text())
    assert set(data) == {"engine", "num_timesteps", "iteration", "time"} and data["num_timesteps"] == 2048
    assert runs.read_manifests(tmp_path) == [(path, data)]
    assert runs.checkpoint_stem(7) == "step_0000000007"


def test_run_dir_and_summary(tmp_path):
    cfg = recipe.parse_train_config({"name": "x"})
    run, found = runs.open_run_dir(cfg, tmp_path / "run", False, checkpoints.latest_checkpoint)
    assert found is None and recipe.load_recipe(run / runs.CONFIG_FILE) == cfg
    with pytest.raises(FileExistsError, match="--resume"):
        runs.open_run_dir(cfg, run, False, checkpoints.latest_checkpoint)
    with pytest.raises(FileNotFoundError, match="no complete RLlib checkpoint"):
        runs.open_run_dir(cfg, run, True, rllib_checkpoints.latest_rllib_checkpoint, kind="RLlib ")
    (run / runs.SUMMARY_FILE).write_text(json.dumps({"wall_time_s": 2.0}))        # a summary of old
    result = runs.TrainResult(run, 300, 100, 4.0, 200)
    runs.write_summary(run, result.summary(), result.wall_time_s, "fovgym train --resume")
    summary = json.loads((run / runs.SUMMARY_FILE).read_text())
    assert summary["steps_per_s"] == 25.0 and summary["resumed_from"] == 200
    assert summary["wall_time_total_s"] == 6.0 and summary["commands"] == ["fovgym train --resume"]


class _FakeRay(types.ModuleType):
    """Records what a Ray session does with the ``ray`` module."""

    def __init__(self, running: bool) -> None:
        super().__init__("ray")
        self.running, self.calls = running, []

    def is_initialized(self) -> bool:
        return self.running

    def init(self, **kwargs) -> None:
        self.calls.append(("init", kwargs))
        self.running = True

    def shutdown(self) -> None:
        self.calls.append(("shutdown", {}))
        self.running = False


def test_ray_session_stops_only_what_it_started(monkeypatch):
    fake = _FakeRay(running=False)
    monkeypatch.setitem(sys.modules, "ray", fake)
    with ray_session("fovgym study", num_cpus=2) as session:
        assert session.started_here and session.ray is fake
    assert fake.calls == [("init", {"include_dashboard": False, "log_to_driver": False, "num_cpus": 2}),
                          ("shutdown", {})]
    fake.calls.clear()
    with pytest.raises(RuntimeError):
        with ray_session("x", address="head:6379", num_cpus=2):
            raise RuntimeError("a failed trial")
    assert fake.calls == [("init", {"include_dashboard": False, "log_to_driver": False, "address": "head:6379"}),
                          ("shutdown", {})]
    running = _FakeRay(running=True)
    monkeypatch.setitem(sys.modules, "ray", running)
    with ray_session("x") as session:
        assert not session.started_here
    assert running.calls == [] and running.running


def test_ray_session_without_ray_names_the_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)          # import ray raises ImportError
    with pytest.raises(ConfigError, match=r"fovgym study.*pip install 'fovgym\[ray\]'"):
        with ray_session("fovgym study"):
            pass
