"""SB3's default logger makes an empty ``$TMPDIR/SB3-<date>`` folder on every ``learn()``
without a ``tensorboard_log``; the benchmarks train that way, so they use
:func:`fovgym.rl.sb3_model.without_log_files`, which leaves no folder behind."""

from __future__ import annotations

import tempfile

import gymnasium as gym
import pytest

from fovgym.rl.sb3_model import without_log_files


@pytest.mark.parametrize("quiet", [False, True])
def test_learn_leaves_a_temp_folder_only_with_the_default_logger(quiet, tmp_path, monkeypatch):
    from stable_baselines3 import PPO

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    model = PPO("MlpPolicy", gym.make("CartPole-v1"), n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    if quiet:
        without_log_files(model)
    model.learn(32)
    folders = [p.name for p in tmp_path.iterdir() if p.name.startswith("SB3-")]
    assert len(folders) == (0 if quiet else 1), folders
