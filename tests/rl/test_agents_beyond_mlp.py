"""The agents beyond the [64, 64] MLP: the raster CNN extractor, the CNN and pan-tilt recipes
trained for a few steps and evaluated through ``fovgym eval`` code, the training-time shield
and the ``shielded:`` policy spec."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from fovgym.core.errors import ConfigError
from fovgym.rl import evaluate, policy_specs, recipe
from fovgym.rl.train import train

LAYOUTS = {"layout": {"pool_size": 2}}
BASE = {
    "seed": 2, "total_timesteps": 512, "n_envs": 4, "checkpoint_freq": 512, "progress_bar": False,
    "vec_env": "native", "env": {"id": "fovgym/FovNavRandom-v0", "scenario": "random", "max_episode_steps": 40,
                                 "config": dict(LAYOUTS)},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "net_arch": [16]},
    "eval": {"freq": 256, "episodes": 1, "seed": 30000},
}


def _space(cells: int = 32) -> spaces.Dict:
    return spaces.Dict({"state": spaces.Box(-1, 1, (13,), np.float32),
                        "rna": spaces.Box(0, 1, (cells * cells,), np.float32)})


def test_raster_cnn_sees_where_rna_is():
    from fovgym.rl.extractors import RasterCNN
    ex = RasterCNN(_space(), channels=(4, 8), raster_features=8)
    assert ex.features_dim == 8 + 13
    ahead, behind = np.zeros((1, 32, 32), np.float32), np.zeros((1, 32, 32), np.float32)
    ahead[0, 2, 14:18], behind[0, 29, 14:18] = 1.0, 1.0          # row 0 is farthest ahead
    obs = {"state": th.zeros(2, 13), "rna": th.as_tensor(np.concatenate([ahead, behind]).reshape(2, -1))}
    out = ex(obs)
    assert out.shape == (2, 21)
    assert not th.allclose(out[0, :8], out[1, :8])              # RNA ahead and RNA behind differ
    with pytest.raises(ValueError, match="raster_key"):
        RasterCNN(_space(), raster_key="image")
    bad = spaces.Dict({"rna": spaces.Box(0, 1, (1000,), np.float32)})
    with pytest.raises(ValueError, match="square"):
        RasterCNN(bad)


@pytest.mark.slow   # 11 s of training (CI stays under 10 min); run with -m slow
def test_cnn_recipe_trains_keeps_the_raster_raw_and_evaluates(tmp_path):
    cfg = recipe.parse_train_config({**BASE, "name": "cnn",
                                     "env": {**BASE["env"], "config": {**LAYOUTS, "observation": {"rna": "raster"}}},
                                     "agent": {"extractor": {"kind": "raster_cnn", "channels": [4, 8]},
                                               "raw_obs_keys": "rna"}})
    train(cfg, tmp_path / "cnn")
    with open(tmp_path / "cnn" / "vecnormalize.pkl", "rb") as fh:
        stats = pickle.load(fh)
    assert stats.norm_obs_keys == ["state"]
    res = evaluate.evaluate([str(tmp_path / "cnn")], scenarios=["random"], seeds=[10000], out=tmp_path / "ev",
                            env_id="fovgym/FovNavRandom-v0", env_config=LAYOUTS, figures=False, verbose=False)
    assert res.rows[0]["episodes"] == 1
    with pytest.raises(ConfigError, match="raw_obs_keys"):
        bad = recipe.parse_train_config({**BASE, "name": "x", "agent": {"raw_obs_keys": "rnaa"}})
        from fovgym.rl.sb3_model import norm_obs_keys
        from fovgym.rl.training_envs import make_vec_env
        norm_obs_keys(bad, make_vec_env(bad))


def test_pantilt_recipe_trains_and_drives_the_head(tmp_path):
    cfg = recipe.parse_train_config({**BASE, "name": "pt", "env": {**BASE["env"], "id": "fovgym/FovNavPanTilt-v0"}})
    train(cfg, tmp_path / "pt")
    spec = policy_specs.parse_policy(str(tmp_path / "pt"))
    assert spec.env_id == "fovgym/FovNavPanTilt-v0"
    res = evaluate.evaluate([str(tmp_path / "pt")], scenarios=["random"], seeds=[10000], out=tmp_path / "ev",
                            env_id="fovgym/FovNavPanTilt-v0", env_config=LAYOUTS, figures=False, verbose=False)
    assert res.episodes[0].steps > 0


def test_a_residual_head_policy_is_evaluated_with_its_residual_head(tmp_path):
    """The evaluation env takes the policy's action section, not only its observation: a
    residual-head policy run with ``head: agent`` would have its corrections taken as the
    head's whole rates (the bug that measured such a policy at 27% success)."""
    config = {**LAYOUTS, "action": {"head": "residual"}}
    cfg = recipe.parse_train_config({**BASE, "name": "res", "env": {**BASE["env"], "id": "fovgym/FovNavPanTilt-v0",
                                                                     "config": config}})
    train(cfg, tmp_path / "res")
    spec = policy_specs.parse_policy(str(tmp_path / "res"))
    assert spec.interface["action"]["head"] == "residual"
    seen = []
    build = spec.build

    def recording(env):
        seen.append(env.unwrapped.config.action.head.value)
        return build(env)
    spec.build = recording
    evaluate.evaluate([spec], scenarios=["random"], seeds=[10000], out=tmp_path / "ev",
                      env_id="fovgym/FovNavPanTilt-v0", env_config=LAYOUTS, figures=False, verbose=False)
    assert seen == ["residual"]


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_training_shield_and_shielded_spec(tmp_path):
    from fovgym.rl.policy_specs import ShieldedPolicy
    from fovgym.rl.sb3_shield import VecRNAShield
    cfg = recipe.parse_train_config({**BASE, "name": "sh", "agent": {"shield_training": True,
                                                                      "shield": {"penalty": 0.3}}})
    from fovgym.rl.sb3_model import wrap_envs
    from fovgym.rl.training_envs import make_eval_env, make_vec_env
    venv, ev = wrap_envs(cfg, make_vec_env(cfg), make_eval_env(cfg))
    assert isinstance(venv, VecRNAShield) and isinstance(ev.venv, VecRNAShield)
    venv.reset()
    _, _, _, infos = venv.step(np.ones((4, 2), np.float32))
    assert all("shield" in i for i in infos)
    venv.close(), ev.close()
    train(cfg, tmp_path / "sh")
    spec = policy_specs.parse_policy(f"s=shielded:{tmp_path / 'sh'}")
    assert spec.label == "s"
    res = evaluate.evaluate([spec, "shielded:straight"], scenarios=["random"], seeds=[10000, 10001],
                            out=tmp_path / "ev", env_id="fovgym/FovNavRandom-v0", env_config=LAYOUTS,
                            figures=False, verbose=False)
    assert [r["policy"] for r in res.rows] == ["s", "shielded:straight"]
    import gymnasium as gym
    env = gym.make("fovgym/FovNavRandom-v0", config=LAYOUTS)
    policy = policy_specs.parse_policy("shielded:straight").build(env)
    assert isinstance(policy, ShieldedPolicy)
    env.close()


@pytest.mark.slow   # 8 s of training (CI stays under 10 min); run with -m slow
def test_image_recipe_trains_on_pybullet_and_evaluates_channel_first_policy(tmp_path):
    """configs/ppo_image_v0.yaml in miniature: SB3 trains the 64x64 image channel-first (its
    VecTransposeImage), VecNormalize leaves it raw, and fovgym eval accepts the (C, H, W)
    policy on the env's (H, W, C) image."""
    shipped = recipe.load_recipe("ppo_image_v0")
    assert shipped.env.config["observation"]["image"] is True and shipped.agent.raw_keys == ["image"]
    cfg = recipe.load_recipe("ppo_image_v0", ["total_timesteps=128", "n_envs=1", "vec_env=dummy", "ppo.n_steps=64",
                                           "ppo.batch_size=64", "ppo.n_epochs=1", "checkpoint_freq=128",
                                           "progress_bar=false", "env.config.layout.pool_size=2",
                                           "env.max_episode_steps=40"])
    trained = train(cfg, tmp_path / "img", quality_episodes=2)
    assert trained.quality["env"] == "pybullet" and trained.quality["episodes"] == 2   # no renderer in the batched env
    with open(tmp_path / "img" / "vecnormalize.pkl", "rb") as fh:
        assert pickle.load(fh).norm_obs_keys == ["state"]
    res = evaluate.evaluate([str(tmp_path / "img")], scenarios=["random"], seeds=[10000], out=tmp_path / "ev",
                            env_id="fovgym/FovNavRandom-v0", env_config={"layout": {"pool_size": 2}},
                            figures=False, verbose=False)
    assert res.rows[0]["episodes"] == 1
