"""PPO smoke run (train, checkpoint, resume, evaluate end to end) and `fovgym eval` outputs.

Tiny budgets: a few hundred steps with n_steps=64, so the whole file takes seconds.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from fovgym.cli import main
from fovgym.core.errors import ConfigError
from fovgym.rl import checkpoints, evaluate, pick, policy, recipe, ship, training_envs, validation
from fovgym.rl.train import train

FAST_ENV = {"rna": {"resolution": 0.1}}
TINY = {
    "name": "smoke", "seed": 3, "total_timesteps": 192, "n_envs": 1, "checkpoint_freq": 64,
    "progress_bar": False,
    "env": {"id": "fovgym/FovNav-v0", "scenario": "paper_sim", "max_episode_steps": 40, "config": FAST_ENV},
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2, "net_arch": [16]},
    "eval": {"freq": 128, "episodes": 1, "seed": 10_000},
}


def test_ppo_trains_checkpoints_resumes_and_evaluates(tmp_path):
    run = tmp_path / "run"
    cfg = recipe.parse_train_config(TINY)
    first = train(cfg, run, command="train --first")
    assert first.num_timesteps == 192 and first.resumed_from is None
    for name in ("config.yaml", "final_model.zip", "vecnormalize.pkl", "summary.json", "eval/evaluations.npz"):
        assert (run / name).is_file(), name
    assert list((run / "tb").iterdir()), "TensorBoard logs"
    assert checkpoints.latest_checkpoint(run).num_timesteps == 192

    # a half-written newer checkpoint (model file torn, manifest stale) and a stray temp file
    torn = run / "checkpoints" / "step_0000009999"
    (torn.parent / f"{torn.name}.zip").write_bytes(b"PK\x03\x04 torn")
    (torn.parent / f"{torn.name}.vecnormalize.pkl").write_bytes(b"")
    (torn.parent / f"{torn.name}.json").write_text(json.dumps(
        {"num_timesteps": 9999, "files": {f"{torn.name}.zip": {"bytes": 1, "sha256": "0"},
                                          f"{torn.name}.vecnormalize.pkl": {"bytes": 0, "sha256": "0"}}}))
    (torn.parent / ".step_0000010000.zip.tmp123").write_bytes(b"partial")
    assert checkpoints.latest_checkpoint(run).num_timesteps == 192

    longer = recipe.parse_train_config({**TINY, "total_timesteps": 256})
    second = train(longer, run, resume=True, command="train --resume")
    assert second.resumed_from == 192 and second.num_timesteps == 256 and second.steps_this_run == 64
    with np.load(run / "eval" / "evaluations.npz") as log:
        assert list(log["timesteps"]) == [128, 256]          # the eval log survived the resume

    result = evaluate.evaluate([f"ppo={run}", "rna_planner"], seeds=[0], out=tmp_path / "eval",
                               env_id=TINY["env"]["id"], env_config=FAST_ENV, figures=False, verbose=False)
    labels = [r["policy"] for r in result.rows]
    assert labels == ["ppo", "rna_planner"]
    assert (tmp_path / "eval" / "summary.md").read_text().count("\n") == 4

    # picking on validation seeds: every complete checkpoint evaluated, the torn one skipped
    chosen = pick.pick(run, seeds=[7], env_config=FAST_ENV, verbose=False)
    assert [r["num_timesteps"] for r in chosen["rows"]] == [64, 128, 192, 256]
    assert chosen["num_timesteps"] in (64, 128, 192, 256)
    assert json.loads((run / "pick" / "pick.json").read_text())["num_timesteps"] == chosen["num_timesteps"]
    assert (run / "pick" / "summary.md").read_text().count("step:") == 4

    # shipping: model without optimizer state, stats and env settings found beside the zip
    info = ship.ship(run, "tiny", "final", out=tmp_path / "policies")
    assert info["trained"]["num_timesteps"] == 256
    assert info["trained"]["commands"] == ["train --first", "train --resume"]   # provenance kept over the resume
    files = policy.find_policy_files(tmp_path / "policies" / "tiny.zip")
    assert files.stats.name == "tiny.vecnormalize.pkl" and files.env["scenario"] == "paper_sim"
    assert files.model.stat().st_size < (run / "final_model.zip").stat().st_size
    assert ship.ship(run, "at128", "step:128", out=tmp_path / "policies")["trained"]["num_timesteps"] == 128
    with pytest.raises(FileNotFoundError, match="no complete checkpoint at 100 steps"):
        ship.ship(run, "x", "step:100", out=tmp_path / "policies")
    with pytest.raises(ValueError, match="final, best, latest or step:N"):
        ship.ship(run, "x", "newest", out=tmp_path / "policies")
    rna = result.rows[1]
    assert rna["success_rate"] == 1.0 and rna["min_margin_px"] > 0 and rna["spl"] == pytest.approx(1.0, abs=0.1)


def test_training_refuses_to_overwrite_and_needs_a_checkpoint_to_resume(tmp_path):
    cfg = recipe.parse_train_config(TINY)
    (tmp_path / "config.yaml").write_text("name: x\n")
    with pytest.raises(FileExistsError, match="--resume"):
        train(cfg, tmp_path)
    with pytest.raises(FileNotFoundError, match="no complete checkpoint"):
        train(cfg, tmp_path / "empty", resume=True)


def test_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="ppo.n_stpes"):
        recipe.parse_train_config({"ppo": {"n_stpes": 8}})
    with pytest.raises(ConfigError, match="net_arch"):
        recipe.parse_train_config({"ppo": {"net_arch": []}})
    cfg = recipe.load_recipe(None, ["env.config.observation.rna=none", "total_timesteps=1000"])
    assert cfg.env.config["observation"]["rna"] == "none" and cfg.total_timesteps == 1000
    with pytest.raises(ConfigError, match=r"vec_env.*'subproc', 'dummy'.*'threads'"):
        recipe.parse_train_config({"vec_env": "threads"})
    shipped = recipe.load_recipe()                  # configs/ppo.yaml parses
    assert shipped.env.id == "fovgym/FovNavRandom-v2" and shipped.vec_env == "native"


def test_pick_prefers_all_in_view_successes_then_steps_in_view_then_fewer_steps():
    key = validation.checkpoint_key
    rows = [{"success_in_view_rate": 0.9, "in_view_fraction": 0.99, "num_timesteps": 300},
            {"success_in_view_rate": 0.95, "in_view_fraction": 0.97, "num_timesteps": 900},
            {"success_in_view_rate": 0.95, "in_view_fraction": 0.98, "num_timesteps": 1200},
            {"success_in_view_rate": 0.95, "in_view_fraction": 0.98, "num_timesteps": 600}]
    assert max(rows, key=key)["num_timesteps"] == 600


def test_write_gif_checks_its_frames(tmp_path):
    from fovgym.figures.video import write_gif
    frame = np.zeros((8, 10, 3), np.uint8)
    with pytest.raises(ValueError, match="at least one frame"):
        write_gif([], tmp_path / "a.gif", fps=10)
    with pytest.raises(ValueError, match=r"frames\[1\]"):
        write_gif([frame, frame[:4]], tmp_path / "a.gif", fps=10)
    with pytest.raises(ValueError, match="fps"):
        write_gif([frame], tmp_path / "a.gif", fps=0)
    assert not list(tmp_path.iterdir())
    frames = [np.full((8, 10, 3), 40 * i, np.uint8) for i in range(6)]
    write_gif(frames, tmp_path / "a.gif", fps=10, every=2)                # frames 0, 2, 4 and the last
    from PIL import Image
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 4 and _gif_duration_ms(gif) == 800
        gif.seek(3)
        assert np.asarray(gif.convert("RGB"))[0, 0, 0] == 200


def _gif_duration_ms(gif) -> int:
    total = 0
    for i in range(gif.n_frames):
        gif.seek(i)
        total += gif.info["duration"]
    return total


@pytest.mark.parametrize("kind", ["dummy", "subproc"])
def test_vec_env_kinds_run_n_envs_with_their_own_seeds(kind):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    cfg = recipe.parse_train_config({**TINY, "n_envs": 2, "vec_env": kind})
    venv = training_envs.make_vec_env(cfg)
    try:
        assert isinstance(venv, {"dummy": DummyVecEnv, "subproc": SubprocVecEnv}[kind]) and venv.num_envs == 2
        obs = venv.reset()
        assert not np.array_equal(obs["state"][0], obs["state"][1])   # seeds 3 and 4: other start noise
    finally:
        venv.close()


def test_fovgym_eval_writes_all_outputs(tmp_path, capsys):
    out = tmp_path / "eval"
    assert main(["eval", "rna_planner", "straight", "--seeds", "0-1", "--out", str(out),
                 "--env-config", "{rna: {resolution: 0.1}}", "--gif"]) == 0
    printed = capsys.readouterr().out
    assert "| rna_planner | 2 | 100% |" in printed
    for name in ("summary.csv", "summary.json", "summary.md", "trajectories_paper_sim.png", "margins_paper_sim.png"):
        assert (out / name).stat().st_size > 100, name
    data = json.loads((out / "summary.json").read_text())
    assert len(data["episodes"]) == 4 and data["meta"]["seeds"] == [0, 1]
    straight = next(r for r in data["summary"] if r["policy"] == "straight")
    assert straight["min_margin_px"] < 0 < data["summary"][0]["min_margin_px"]
    assert not list(out.glob(".*tmp*")), "no temporary files left behind"
    from PIL import Image
    episode = next(e for e in data["episodes"] if e["policy"] == "straight" and e["seed"] == 0)
    with Image.open(out / "camera_paper_sim_straight.gif") as gif:       # first seed, every 2nd frame
        assert gif.size[0] > gif.size[1] > 100 and gif.n_frames > 10     # camera view beside the map
        kept = episode["steps"] // 2 + 1 + episode["steps"] % 2           # reset frame .. last frame
        assert _gif_duration_ms(gif) == kept * 200                        # plays in real time (10 Hz)


def test_unknown_policy_is_a_clear_error(tmp_path, capsys):
    assert main(["eval", "no_such_policy", "--seeds", "0", "--out", str(tmp_path)]) == 2
    assert "no_such_policy: unknown policy" in capsys.readouterr().err


def test_resume_survives_a_torn_eval_log(tmp_path):
    # SB3's EvalCallback writes its log in place; a kill during that write tears it
    run = tmp_path / "run"
    train(recipe.parse_train_config(TINY), run)
    log = run / "eval" / "evaluations.npz"
    log.write_bytes(log.read_bytes()[: len(log.read_bytes()) // 2])
    assert checkpoints.read_eval_log(log) is None
    longer = recipe.parse_train_config({**TINY, "total_timesteps": 256})
    result = train(longer, run, resume=True)
    assert result.resumed_from == 192 and result.num_timesteps == 256
    assert list(checkpoints.read_eval_log(log)["timesteps"]) == [256]   # history lost, run goes on


def test_policies_trained_on_random_layouts_run_fixed_scenarios_in_fovnav():
    assert evaluate.env_id_for("fovgym/FovNavRandom-v0", "paper_sim") == "fovgym/FovNav-v0"
    assert evaluate.env_id_for("fovgym/FovNavRandom-v0", "random") == "fovgym/FovNavRandom-v0"
    assert evaluate.env_id_for("fovgym/FovNavPanTilt-v0", "random") == "fovgym/FovNavPanTilt-v0"


def test_shipped_policy_on_random_layouts_with_the_layout_figure(tmp_path):
    result = evaluate.evaluate(["shipped:ppo_random", "straight"], scenarios=["random"], seeds=range(10_000, 10_008),
                               out=tmp_path, env_id="fovgym/FovNavRandom-v0",
                               env_config={"layout": {"pool_size": 4}}, verbose=False)
    ppo, straight = result.rows
    assert ppo["policy"] == "ppo_random" and ppo["display_name"] == "PPO, RNA channel" and ppo["episodes"] == 8
    assert ppo["success_rate"] >= 0.75 and ppo["in_view_fraction"] > straight["in_view_fraction"]
    assert (tmp_path / "trajectories_random.png").stat().st_size > 20_000


def test_layouts_figure_needs_a_panel(tmp_path):
    from fovgym.figures.region_maps import layouts_figure
    with pytest.raises(ValueError, match="at least one"):
        layouts_figure([], tmp_path / "x.png")
