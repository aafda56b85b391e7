"""``fovgym bench vector`` reports its rows side by side (tiny sizes; timings are never checked)."""

from __future__ import annotations

import re

import pytest

from fovgym.bench import vector as bench


@pytest.mark.slow    # 25 s: the bench's plumbing, not the env's behaviour (CI stays under 10 min)
def test_bench_vector_has_every_row_at_tiny_sizes(monkeypatch):
    monkeypatch.setattr(bench, "VECTOR_SIZES", (1, 2))
    monkeypatch.setattr(bench, "ADAPTER_SIZES", (2, 4))
    monkeypatch.setattr(bench, "PPO_SIZES", (2, 4))
    monkeypatch.setattr(bench, "PPO_ROLLOUT", 64)
    monkeypatch.setattr(bench, "PPO_SETTINGS", {"tiny": {"batch_size": 32, "n_epochs": 1},
                                                "tiny fused": {"batch_size": 32, "n_epochs": 1, "fused": True}})
    monkeypatch.setattr(bench, "PER_CALL_SIZES", (1,))
    monkeypatch.setattr(bench, "BENCH_STEPS", 5)
    monkeypatch.setattr(bench, "RANDOM_VERSION_STEPS", 5)
    monkeypatch.setattr(bench, "TRAIN_CONFIG", {"observation": {"rna": "sdf"}, "layout": {"pool_size": 8}})
    monkeypatch.setattr(bench, "ENV_STEPS", 8)
    monkeypatch.setattr(bench, "env_steps_per_second", lambda make, steps=8, repeats=1, seed=0: 100.0)
    monkeypatch.setattr(bench, "_native_kb_per_sub_env", lambda: 1.0)
    rows = dict(bench.run())
    labels = "\n".join(rows)
    for pattern in [r"FovNav-v0, PyBullet env", r"FovNav-v1, PyBullet env", r"PyBullet env v1 / v0",
                    r"FovNav-v0 native batched env, 2 sub-envs", r"batched FovNav-v1 / v0 at 2",
                    r"batched step per call, fovgym/FovNavRandom-v0, 1 sub-envs",
                    r"FovNavRandom-v0 raw batched env .*, 4 sub-envs", r"batched FovNavRandom-v1 / v0 at 2"]:
        assert re.search(pattern, labels), pattern
    adapter = [v for k, v in rows.items() if "through NativeVecEnv" in k]
    ppo = [v for k, v in rows.items() if "plain SB3 PPO" in k]
    assert len(adapter) == 2 and len(ppo) == 4
    assert all(re.fullmatch(r"[\d,]+ steps/s \(\d+\.\d\d\)", v) for v in adapter + ppo), adapter + ppo
