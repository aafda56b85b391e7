"""Reliability (issue 6): long runs, killed workers, crash safety, determinism.

* a 20,000-step run in one process keeps its RSS flat and leaks no PyBullet client
  (the 1,000,000-step version is ``fovgym bench long-run``, see docs/reliability.md);
* an ``AsyncVectorEnv`` whose worker is SIGKILLed raises at the next ``step`` instead of
  hanging; a stopped (hung) worker is caught by ``step_wait(timeout=...)``;
* ``fovgym train`` SIGKILLed after a checkpoint resumes with ``--resume`` from the newest
  complete checkpoint (losing at most one checkpoint interval) and gives a model that
  ``PPO.load`` reads; a truncated checkpoint zip is skipped; evaluation outputs and
  checkpoint files are replaced atomically (a crash mid-write leaves the old file);
* the same seeds give bit-identical episodes in SB3 ``SubprocVecEnv`` under the
  ``spawn``, ``forkserver`` and ``fork`` start methods and in this process.

Every test that could hang on a dead process runs under a SIGALRM guard or a subprocess
timeout.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
import warnings
from functools import partial
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import fovgym  # noqa: F401  (registers the ids)
from fovgym.core.atomic_files import write_bytes_atomic
from fovgym.envs import FOVNAV_ID
from fovgym.rl import checkpoints, summary
from fovgym.sim import connected_clients


@contextlib.contextmanager
def deadline(seconds: int):
    """Fail (instead of hanging) when the block takes longer than ``seconds``."""
    def expired(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s: the call hangs")
    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def make_env(max_episode_steps: int | None = None) -> gym.Env:
    """Module-level factory (picklable for spawned workers)."""
    kwargs = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    return gym.make(FOVNAV_ID, **kwargs)


# ============================================================================ long runs
@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_20000_steps_flat_memory_and_no_client_leak(capsys):
    from fovgym.bench.long_run import drive

    result = drive(FOVNAV_ID, 20_000, 2_000, seed=1, config={})
    assert result["lines"][-1]["steps"] == 20_000 and result["lines"][-1]["episodes"] > 20
    # after the first 2,000 steps (allocator pools, caches warm) the RSS stays flat
    assert result["rss_end_mb"] - result["rss_warm_mb"] < 5.0, capsys.readouterr().out
    assert result["max_connections"] == 1 and result["after_close"] == 0


def test_random_layouts_open_one_client_at_a_time():
    # every new layout rebuilds the world: the old PyBullet client must be disconnected
    before = connected_clients()
    env = gym.make("fovgym/FovNavRandom-v0", config={"layout": {"pool_size": 3}, "rna": {"method": "analytic"}})
    try:
        layouts = set()
        for seed in range(6):
            env.reset(seed=seed)
            layouts.add(env.unwrapped.scenario.content_hash())
            assert connected_clients() == before + 1
        assert len(layouts) > 1
    finally:
        env.close()
    assert connected_clients() == before


# ============================================================================ killed workers
@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_async_vector_env_with_a_killed_worker_raises(context):
    vec = gym.vector.AsyncVectorEnv([make_env] * 2, context=context)
    try:
        with deadline(60):
            vec.reset(seed=0)
            vec.step(vec.action_space.sample())
        victim = vec.processes[1]
        os.kill(victim.pid, signal.SIGKILL)
        victim.join(10)
        assert not victim.is_alive()
        start = time.monotonic()
        with deadline(20), pytest.raises((BrokenPipeError, ConnectionError, EOFError)):
            vec.step(vec.action_space.sample())
        assert time.monotonic() - start < 5.0
    finally:
        _close(vec)


def _close(vec: gym.vector.AsyncVectorEnv) -> None:
    """Close a vector env with a dead worker (the way docs/reliability.md recommends).

    ``close(terminate=True)`` ends the workers without talking to them (a plain close()
    sends "close" down the broken pipe and raises BrokenPipeError). When the worker died
    while a step was pending, gymnasium 1.x's close first collects that step and raises
    the EOFError again, leaving the env open; then terminate the workers by hand and mark
    the env closed, or its ``__del__`` raises the same error later.
    """
    with deadline(20), warnings.catch_warnings():
        warnings.simplefilter("ignore")        # "Calling close while waiting for a pending call"
        try:
            vec.close(terminate=True)
        except (EOFError, OSError):
            for process in vec.processes:
                process.terminate()
                process.join(5)
            vec.closed = True
    assert not any(p.is_alive() for p in vec.processes)


def test_async_vector_env_killed_during_step_wait_raises():
    vec = gym.vector.AsyncVectorEnv([make_env] * 2, context="fork")
    try:
        with deadline(60):
            vec.reset(seed=0)
        victim = vec.processes[0]
        os.kill(victim.pid, signal.SIGSTOP)        # it cannot answer the step sent next
        vec.step_async(vec.action_space.sample())
        os.kill(victim.pid, signal.SIGKILL)
        victim.join(10)
        with deadline(20), pytest.raises((BrokenPipeError, ConnectionError, EOFError)):
            vec.step_wait()
    finally:
        _close(vec)


def test_async_vector_env_hung_worker_times_out():
    # a worker that stops answering (SIGSTOP) is not dead: only a timeout catches it
    vec = gym.vector.AsyncVectorEnv([make_env] * 2, context="fork")
    stopped = None
    try:
        with deadline(60):
            vec.reset(seed=0)
        stopped = vec.processes[1].pid
        os.kill(stopped, signal.SIGSTOP)
        vec.step_async(vec.action_space.sample())
        start = time.monotonic()
        with deadline(20), pytest.raises(multiprocessing.TimeoutError):
            vec.step_wait(timeout=1.0)
        assert time.monotonic() - start < 5.0
    finally:
        if stopped is not None:
            os.kill(stopped, signal.SIGKILL)
        _close(vec)


# ============================================================================ crash safety
CRASH_CONFIG = {
    "name": "crash", "seed": 5, "total_timesteps": 1024, "n_envs": 1, "checkpoint_freq": 128,
    "progress_bar": False, "torch_threads": 1,
    "env": {"id": FOVNAV_ID, "scenario": "paper_sim", "max_episode_steps": 40,
            "config": {"rna": {"resolution": 0.1}}},
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2, "net_arch": [16]},
    "eval": {"freq": 0},
}


def _train_command(*args: str) -> list[str]:
    return [sys.executable, "-m", "fovgym.cli", "train", "--no-progress", *args]


def _checkpoint_steps(run: Path) -> list[int]:
    return sorted(int(p.stem.split("_")[1]) for p in (run / "checkpoints").glob("step_*.json"))


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_sigkill_resume_loses_at_most_one_interval_and_skips_a_torn_checkpoint(tmp_path):
    from stable_baselines3 import PPO

    config, run = tmp_path / "crash.yaml", tmp_path / "run"
    config.write_text(yaml.safe_dump(CRASH_CONFIG))
    proc = subprocess.Popen(_train_command("--config", str(config), "--run-dir", str(run)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        end = time.monotonic() + 90
        while len(_checkpoint_steps(run)) < 2:
            assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
            assert time.monotonic() < end, "no two checkpoints within 90 s"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    assert proc.returncode == -signal.SIGKILL
    assert not (run / "final_model.zip").exists(), "killed before the end"
    freq = CRASH_CONFIG["checkpoint_freq"]
    seen = _checkpoint_steps(run)
    assert seen == [freq * (i + 1) for i in range(len(seen))], "a checkpoint every interval, none missing"
    newest = checkpoints.latest_checkpoint(run)
    # at most one interval lost: the newest checkpoint on disk is complete (the one being
    # written at the kill, if any, has no manifest yet and does not count)
    assert newest is not None and newest.num_timesteps == seen[-1]

    # tear the newest checkpoint (a half-written zip): it is detected and never loaded
    data = newest.model.read_bytes()
    newest.model.write_bytes(data[: len(data) // 2])
    # SB3 raises ValueError for a file that is no zip at all, AssertionError ("No data found")
    # when the cut leaves an embedded .pth archive's end record to be read as the archive
    with pytest.raises((AssertionError, ValueError)):
        PPO.load(str(newest.model))
    fallback = checkpoints.latest_checkpoint(run)
    assert fallback is not None and fallback.num_timesteps == seen[-2]

    out = subprocess.run(_train_command("--resume", str(run)), capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert f"resumed from {seen[-2]}" in out.stdout
    summary = json.loads((run / "summary.json").read_text())
    assert summary["resumed_from"] == seen[-2] and summary["num_timesteps"] >= CRASH_CONFIG["total_timesteps"]
    assert summary["commands"][-1].startswith("fovgym train --no-progress --resume"), summary["commands"]
    model = PPO.load(str(run / "final_model.zip"), device="cpu")
    assert model.num_timesteps == summary["num_timesteps"]
    assert checkpoints.latest_checkpoint(run).num_timesteps == summary["num_timesteps"]


def _crash_on_replace(*args, **kwargs):
    raise KeyboardInterrupt("simulated crash before os.replace")


def test_evaluation_outputs_are_replaced_atomically(tmp_path, monkeypatch):
    rows = [{c: 1.0 for c in summary.SUMMARY_COLUMNS} | {"policy": "old", "episodes": 1}]
    paths = summary.write_outputs(tmp_path, rows, [], {"run": "old"})
    before = {k: p.read_bytes() for k, p in paths.items()}

    # a crash after the temporary file is written but before it replaces the output
    monkeypatch.setattr(os, "replace", _crash_on_replace)
    new_rows = [dict(rows[0], policy="new")]
    with pytest.raises(KeyboardInterrupt):
        summary.write_outputs(tmp_path, new_rows, [], {"run": "new"})
    monkeypatch.undo()
    assert {k: p.read_bytes() for k, p in paths.items()} == before

    # a crash while the temporary file is being written (before it is synced)
    def crash_in_sync(fd):
        raise KeyboardInterrupt("simulated crash mid-write")
    monkeypatch.setattr(os, "fsync", crash_in_sync)
    with pytest.raises(KeyboardInterrupt):
        summary.write_outputs(tmp_path, new_rows, [], {"run": "new"})
    monkeypatch.undo()
    assert {k: p.read_bytes() for k, p in paths.items()} == before
    assert json.loads(paths["json"].read_text())["meta"]["run"] == "old"
    assert not list(tmp_path.glob(".*.tmp*")), "no temporary files left behind"

    # without a crash the new outputs replace the old ones
    summary.write_outputs(tmp_path, new_rows, [], {"run": "new"})
    assert json.loads(paths["json"].read_text())["meta"]["run"] == "new"


def test_checkpoint_files_are_replaced_atomically(tmp_path, monkeypatch):
    target = tmp_path / "file.bin"
    write_bytes_atomic(target, b"old contents")
    monkeypatch.setattr(os, "replace", _crash_on_replace)
    with pytest.raises(KeyboardInterrupt):
        write_bytes_atomic(target, b"new contents, never complete")
    monkeypatch.undo()
    assert target.read_bytes() == b"old contents"


# ============================================================================ determinism
DET_SEED, DET_STEPS, DET_EPISODE = 21, 120, 30


def _vec_hash(vec) -> str:
    """SHA-256 of the observations, rewards and dones of DET_STEPS seeded steps (with
    auto-resets every DET_EPISODE steps at the latest, so several episodes per env)."""
    digest = hashlib.sha256()
    rng = np.random.default_rng(DET_SEED)
    vec.seed(DET_SEED)
    obs = vec.reset()
    for _ in range(DET_STEPS):
        for key in sorted(obs):
            digest.update(np.ascontiguousarray(obs[key]).tobytes())
        actions = rng.uniform(-1, 1, size=(vec.num_envs, 2)).astype(np.float32)
        obs, rewards, dones, _ = vec.step(actions)
        # float32: DummyVecEnv keeps rewards in a float32 buffer, SubprocVecEnv as float64
        digest.update(np.asarray(rewards, np.float32).tobytes() + np.asarray(dones, bool).tobytes())
    return digest.hexdigest()


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_same_seed_bit_identical_across_subproc_start_methods():
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [partial(make_env, DET_EPISODE)] * 2
    dummy = DummyVecEnv(fns)
    try:
        reference = _vec_hash(dummy)
    finally:
        dummy.close()
    hashes = {}
    for method in ("spawn", "forkserver", "fork"):
        vec = SubprocVecEnv(fns, start_method=method)
        try:
            with deadline(120):
                hashes[method] = _vec_hash(vec)
        finally:
            vec.close()
    assert hashes == dict.fromkeys(hashes, reference)


@pytest.mark.parametrize("kind", ["rna", "bestview"])
def test_truncated_cache_files_are_never_loaded(tmp_path, monkeypatch, kind):
    from fovgym.core import cache

    monkeypatch.setenv("FOVGYM_CACHE", str(tmp_path))
    arrays = {"a": np.arange(5000, dtype=np.float64), "b": np.ones((40, 40), np.float32)}
    path = cache.store(kind, "key", arrays)
    whole = path.read_bytes()
    assert cache.load(kind, "key")["a"].tolist() == arrays["a"].tolist()
    for cut in (0, 1, 100, len(whole) // 2, len(whole) - 1):     # a torn write of any length
        path.write_bytes(whole[:cut])
        assert cache.load(kind, "key") is None, cut


def test_atomic_writes_get_the_usual_file_mode(tmp_path):
    """Outputs are readable like any file the user writes (mkstemp alone gives 0600)."""
    import os
    import stat

    path = write_bytes_atomic(tmp_path / "out.json", b"{}")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_json_safe_gives_strict_json_and_rounds_on_request():
    import json

    from fovgym.core.atomic_files import json_safe

    value = {"a": np.float64(1.234567), "b": [np.nan, np.int64(3), np.bool_(True)], "c": (0.5, float("inf"))}
    assert json_safe(value) == {"a": 1.234567, "b": [None, 3, True], "c": [0.5, None]}
    assert json_safe(value, digits=2) == {"a": 1.23, "b": [None, 3, True], "c": [0.5, None]}
    json.loads(json.dumps(json_safe(value, digits=2), allow_nan=False))
