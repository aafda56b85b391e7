"""The client recipes of docs/clients.md, run as a user runs them: rl-zoo3 with the shipped
hyperparameter file (the documented command, from a shell), the tianshou PPO example and the
torchrl check (scripts/clients/), each a subprocess on a tiny budget in a temporary folder.

Those three are marked ``clients``: they need the [clients] extra (rl-zoo3, tianshou, torchrl)
and skip without it, with the reason; CI runs them in its Ray venv:
``python -m pytest -m clients tests/rl/test_clients.py``. The subprocesses inherit the test
session's region cache (FOVGYM_CACHE, tests/conftest.py). The shipped rl-zoo3 file and
Gymnasium's and SB3's env checkers on the v2 ids need no client library: they run everywhere.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import pytest
from support import REPO

from fovgym.envs import ENV_IDS
from fovgym.rl.clients import RL_ZOO3_CONF, rl_zoo3_conf, rl_zoo3_hyperparams

RL_ZOO3_COMMAND = ("python -m rl_zoo3.train --algo ppo --env fovgym/FovNav-v2 --gym-packages fovgym "
                   "-conf \"$(python -c 'import fovgym.rl.clients as c; print(c.RL_ZOO3_CONF)')\"")
"""The command docs/clients.md gives, word for word."""
TINY = "-n 2048 --num-threads 1 --seed 0"
"""rl-zoo3's flags for the test: one PPO update (8 envs x 256 steps), one torch thread."""


def _run(command: list[str], cwd: Path, timeout: float) -> subprocess.CompletedProcess:
    """``command`` with this interpreter's folder first on PATH (``python`` is this venv's)."""
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"{command} exited {done.returncode}:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


def test_the_rl_zoo3_file_covers_the_v1_and_v2_ids_with_a_dict_policy():
    assert Path(RL_ZOO3_CONF) == rl_zoo3_conf() and rl_zoo3_conf().is_file()
    ids = [env_id for env_id in ENV_IDS if env_id.endswith(("-v1", "-v2"))]
    assert len(ids) == 6
    for env_id in ids:
        params = rl_zoo3_hyperparams(env_id)
        assert params["policy"] == "MultiInputPolicy" and params["normalize"] is True, env_id
        assert params["n_timesteps"] <= 1e6 and params["n_steps"] * params["n_envs"] % params["batch_size"] == 0
    with pytest.raises(KeyError, match="fovgym/FovNav-v2"):
        rl_zoo3_hyperparams("fovgym/FovNav-v9")


@pytest.mark.parametrize("env_id", ["fovgym/FovNav-v2", "fovgym/FovNavPanTilt-v2", "fovgym/FovNavRandom-v2"])
def test_gymnasiums_and_sb3s_checkers_pass_on_the_v2_ids_without_a_warning(env_id):
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, config={"layout": {"pool_size": 4}} if "Random" in env_id else {})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


@pytest.mark.clients
def test_rl_zoo3_trains_with_the_documented_command(tmp_path):
    pytest.importorskip("rl_zoo3", reason="needs rl-zoo3 (the [clients] extra)")
    assert RL_ZOO3_COMMAND in (REPO / "docs" / "clients.md").read_text()
    logs = tmp_path / "logs"
    done = _run(["bash", "-c", f"{RL_ZOO3_COMMAND} {TINY} --log-folder {logs}"], cwd=tmp_path, timeout=150)
    run = logs / "ppo" / "fovgym-FovNav-v2_1"
    assert (run / "fovgym-FovNav-v2.zip").stat().st_size > 0, done.stdout[-2000:]
    assert (run / "fovgym-FovNav-v2" / "vecnormalize.pkl").is_file()          # normalize: true
    assert "Loading hyperparameters from: " + RL_ZOO3_CONF in done.stdout
    assert re.search(r"total_timesteps\s*\|\s*2048", done.stdout)


@pytest.mark.clients
def test_the_tianshou_example_trains_and_prints_a_test_return(tmp_path):
    pytest.importorskip("tianshou", reason="needs tianshou (the [clients] extra)")
    script = REPO / "scripts" / "clients" / "tianshou_ppo.py"
    done = _run([sys.executable, str(script), "--steps", "512", "--envs", "2", "--test-episodes", "1"],
                cwd=tmp_path, timeout=150)
    assert re.search(r"trained 5\d\d steps .*collect \d+ steps/s", done.stdout), done.stdout
    assert re.search(r"mean test return over 1 episodes: -?\d+\.\d\d", done.stdout), done.stdout


@pytest.mark.clients
def test_the_torchrl_check_passes_on_the_env_and_the_batched_env(tmp_path):
    pytest.importorskip("torchrl", reason="needs torchrl (the [clients] extra)")
    script = REPO / "scripts" / "clients" / "torchrl_check.py"
    done = _run([sys.executable, str(script), "--steps", "30", "--num-envs", "3"], cwd=tmp_path, timeout=150)
    out = done.stdout
    assert "GymEnv('fovgym/FovNav-v2'): check_env_specs passed" in out, out
    assert "check_env_specs passed" in out.split("GymWrapper(")[1], out
    assert re.search(r"^  observation\s+\(\d+, 13\)", out, flags=re.M), out       # torchrl's name for 'state'
    assert re.search(r"^  rna_sdf\s+\(\d+, 3\)", out, flags=re.M), out
    assert re.search(r"batch \(3, 30\), [1-9]\d* episode ends", out), out
