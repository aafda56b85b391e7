"""The batched env's fixed-seed trajectories stay bit-identical across speed work.

A digest (sha256 of the raw bytes) of every observation, reward, termination, truncation and
info array over a fixed-seed run of random actions, per env id, against the digests recorded
in ``vector_golden.json`` (beside this file) before the batched step was optimised. Any change
of the numbers, down to the last bit, fails here with the names of the arrays that changed;
a change that is meant to alter results needs a new env version (v0 numbers must not move).

The runs happen in a child process with NumPy's run-time SIMD dispatch pinned to the targets
the digests were recorded with (``_numpy_dispatch`` in the JSON, NumPy's names, e.g. X86_V3 =
AVX2 + FMA): NumPy's AVX-512 kernels of sin, cos and friends round differently in the last bit,
so without the pin a host with AVX-512 fails every case although no code changed (seen when
the project machine moved to such a host). A host that lacks a recorded target, or a NumPy
that names its targets otherwise (before 2.4: AVX2, FMA3, ...), skips, naming them.

Re-record (only for an intended change that comes with a new env version, for a NumPy whose
kernels round differently, or for a change of the solvers within their tolerances, as below):
``FOVGYM_RECORD_GOLDEN=1 python -m pytest tests/env/test_vector_golden.py``.

Re-recorded once for the compiled best_view (BEST_VIEW_VERSION 4): its poses are certified to
the same 1e-3 px, but where the best view is flat (ties in the pan) it picks other poses
within that tolerance, so the head's view field moved: over these runs, pan/tilt by up to
2.7e-4 rad, margins by up to 1.04 px and rewards by up to 4.4e-6 (the low-margin term).
Every outcome kept its digest: terminations, truncations, successes, collisions, lost view,
visibility, the robot's pose, the RNA channels and the costs. ``vector_golden_outcomes_v3.json``
holds those digests as recorded before, and a test checks them still.


Also: sub-env i of a batch of N steps exactly as the same sub-env alone (batch size changes
no bit), a check that holds on any platform.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fovgym  # noqa: F401

GOLDEN = Path(__file__).with_name("vector_golden.json")
STEPS = 120
N_ENVS = 6
CASES = {
    "FovNav-v0 paper_sim next-step": ("fovgym/FovNav-v0", {"rna": {"resolution": 0.1}}, "NextStep"),
    "FovNavPanTilt-v0 same-step": ("fovgym/FovNavPanTilt-v0", {"rna": {"resolution": 0.1}}, "SameStep"),
    "FovNavRandom-v0 sdf same-step": ("fovgym/FovNavRandom-v0",
                                      {"layout": {"pool_size": 4}, "observation": {"rna": "sdf"}}, "SameStep"),
    "FovNavRandom-v0 raster next-step": ("fovgym/FovNavRandom-v0", {"layout": {"pool_size": 4}}, "NextStep"),
    "FovNavRandom-v1 sdf same-step": ("fovgym/FovNavRandom-v1",
                                      {"layout": {"pool_size": 8}, "observation": {"rna": "sdf"}}, "SameStep"),
    "FovNavPanTilt-v1 residual same-step": ("fovgym/FovNavPanTilt-v1",
                                            {"rna": {"resolution": 0.1}, "action": {"head": "residual"}},
                                            "SameStep"),
}


def _flatten(prefix: str, value, out: dict[str, list[np.ndarray]]) -> None:
    if isinstance(value, dict):
        for k in sorted(value):
            _flatten(f"{prefix}.{k}", value[k], out)
    else:
        out.setdefault(prefix, []).append(np.ascontiguousarray(value))


def run_case(env_id: str, config: dict, autoreset: str, n: int = N_ENVS, seed: int = 3,
             actions: np.ndarray | None = None) -> dict[str, list[np.ndarray]]:
    """Every array of a fixed-seed run of random actions (or ``actions`` (steps, n, dims)),
    by name, one entry per call."""
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", config=config,
                        autoreset_mode=autoreset)
    arrays: dict[str, list[np.ndarray]] = {}
    try:
        obs, info = venv.reset(seed=seed)
        _flatten("reset.obs", obs, arrays)
        _flatten("reset.info", info, arrays)
        if actions is None:
            actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (STEPS, n, venv.single_action_space.shape[0]))
        for a in actions:
            obs, reward, terminated, truncated, info = venv.step(a)
            _flatten("obs", obs, arrays)
            _flatten("reward", reward, arrays)
            _flatten("terminated", terminated, arrays)
            _flatten("truncated", truncated, arrays)
            _flatten("info", info, arrays)
    finally:
        venv.close()
    return arrays


def digests(arrays: dict[str, list[np.ndarray]]) -> dict[str, str]:
    out = {}
    for name, parts in arrays.items():
        h = hashlib.sha256()
        for a in parts:
            h.update(str((a.dtype.str, a.shape)).encode())
            h.update(a.tobytes())
        out[name] = h.hexdigest()[:20]
    return out


PINNED = ["X86_V3"]          # NumPy dispatch targets new recordings are made with


def _dispatch_env(targets: list[str], cache: str) -> dict[str, str]:
    """The environment of a child whose NumPy dispatches to ``targets`` only: every other
    dispatch target this CPU has is disabled (NPY_DISABLE_CPU_FEATURES), and its region cache
    is ``cache`` (tables cached by this unpinned session would carry its rounding in)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:         # NumPy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    missing = [t for t in targets if not __cpu_features__.get(t)]
    if missing:
        pytest.skip(f"the digests were recorded with NumPy dispatching to {targets}; this CPU lacks {missing}")
    extra = [t for t in __cpu_dispatch__ if __cpu_features__.get(t) and t not in targets]
    return {**os.environ, "NPY_DISABLE_CPU_FEATURES": " ".join(extra), "FOVGYM_CACHE": cache}


@pytest.fixture(scope="module")
def pinned_digests(tmp_path_factory) -> tuple[dict, dict[str, dict[str, str]]]:
    """(the recorded JSON, every case's digests computed now), the latter in one child process
    with NumPy's dispatch pinned to the recorded targets."""
    recorded = json.loads(GOLDEN.read_text()) if GOLDEN.exists() else {}
    record = bool(os.environ.get("FOVGYM_RECORD_GOLDEN"))
    targets = PINNED if record else recorded.get("_numpy_dispatch", PINNED)
    child = subprocess.run([sys.executable, __file__], capture_output=True, text=True, timeout=600,
                           env=_dispatch_env(targets, str(tmp_path_factory.mktemp("pinned-cache"))))
    assert child.returncode == 0, f"the pinned child failed:\n{child.stderr[-3000:]}"
    got = json.loads(child.stdout.splitlines()[-1])
    if record:
        recorded = {**got, "_numpy_dispatch": targets}
        GOLDEN.write_text(json.dumps(recorded, indent=1, sort_keys=True) + "\n")
    return recorded, got


@pytest.mark.parametrize("case", list(CASES))
def test_fixed_seed_trajectory_is_bit_identical_to_the_recorded_one(case, pinned_digests):
    recorded, computed = pinned_digests
    if os.environ.get("FOVGYM_RECORD_GOLDEN"):
        pytest.skip("recorded")
    assert case in recorded, f"no digests for {case!r} in {GOLDEN.name}: record them (see the module doc)"
    got, expected = computed[case], recorded[case]
    assert set(got) == set(expected), f"array names changed: {sorted(set(got) ^ set(expected))}"
    changed = sorted(k for k in got if got[k] != expected[k])
    assert not changed, f"{case}: these arrays changed: {changed}"


OUTCOMES_V3 = Path(__file__).with_name("vector_golden_outcomes_v3.json")


@pytest.mark.parametrize("case", list(CASES))
def test_outcomes_are_those_recorded_before_the_compiled_best_view(case, pinned_digests):
    # the agreement of the one re-recording (module doc): every outcome array as before
    _, computed = pinned_digests
    before = json.loads(OUTCOMES_V3.read_text())[case]
    assert len(before) >= 50
    changed = sorted(k for k in before if computed[case].get(k) != before[k])
    assert not changed, f"{case}: these outcome arrays changed: {changed}"


@pytest.mark.parametrize("case", ["FovNavRandom-v0 sdf same-step", "FovNavPanTilt-v1 residual same-step"])
def test_a_sub_env_steps_the_same_in_a_batch_as_alone(case):
    env_id, config, autoreset = CASES[case]
    steps, n, seed = 60, 4, 11
    dims = 4 if "PanTilt" in env_id else 2
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, n, dims))
    batch = run_case(env_id, config, autoreset, n=n, seed=seed, actions=actions)
    for i in (0, 3):
        alone = run_case(env_id, config, autoreset, n=1, seed=seed + i, actions=actions[:, i:i + 1])
        for name in ("obs.state", "reward", "terminated", "truncated", "info.pose", "info.margins", "info.cost"):
            for step, (b, a) in enumerate(zip(batch[name], alone[name])):
                assert np.array_equal(b[i], a[0]), f"{name} of sub-env {i} at step {step}"


if __name__ == "__main__":      # the pinned child: every case's digests as one JSON line
    print(json.dumps({case: digests(run_case(*spec)) for case, spec in CASES.items()}))
