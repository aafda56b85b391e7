"""Every shipped training recipe and study config (configs/*.yaml) reads through the checked
readers, and names an env id that exists: a typo in a shipped file fails here, not an hour
into a study."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import yaml

import fovgym  # noqa: F401  (registers the ids)
from fovgym.rl.recipe import load_recipe
from fovgym.rl.study.config import load_study, variant_recipe

CONFIGS = Path(fovgym.__file__).resolve().parent.parent / "configs"
FILES = sorted(CONFIGS.glob("*.yaml"))


def _is_study(path: Path) -> bool:
    return "variants" in (yaml.safe_load(path.read_text()) or {})


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_shipped_config_reads(path: Path) -> None:
    if _is_study(path):
        study = load_study(path)
        recipes = [variant_recipe(study, v) for v in study.variants]
    else:
        recipes = [load_recipe(path)]
    for cfg in recipes:
        assert cfg.env.id in gym.registry, f"{path.name}: unknown env id {cfg.env.id}"


def _engines(path: Path) -> list[str]:
    """The engines a recipe can train with: SB3 always; RLlib for plain PPO with the flattening
    extractor and no training shield (the Lagrangian agents and the shield are SB3 code)."""
    agent = load_recipe(path).agent
    plain = agent.algo.value == "ppo" and not agent.shield_training and agent.extractor.kind.value == "flatten"
    return ["sb3", "rllib"] if plain else ["sb3"]


RECIPE_ENGINES = [(p, e) for p in FILES if not _is_study(p) for e in _engines(p)]


@pytest.mark.parametrize("path, engine", RECIPE_ENGINES, ids=[f"{p.stem}-{e}" for p, e in RECIPE_ENGINES])
def test_every_recipe_reads_for_every_engine_it_claims(path: Path, engine: str) -> None:
    cfg = load_recipe(path, [f"engine={engine}"])     # the batch-size checks of that engine
    assert cfg.engine.value == engine
    if engine == "rllib":
        assert cfg.ppo.batch_size <= cfg.rllib_batch


def test_v1_recipes_train_on_v1_ids() -> None:
    for name in ("ppo_v1", "ppo_pantilt_v1", "ppo_pid_lagrangian_v1"):
        assert load_recipe(name).env.id.endswith("-v1")
    study = load_study("study_v1")
    assert set(study.variants) == {"ppo_random_v1", "ppo_random_v1_no_rna"}
    assert len(study.seeds) >= 5
    assert variant_recipe(study, "ppo_random_v1_no_rna").env.config["observation"]["rna"] == "none"


def test_pid_lagrangian_v1_is_the_v0_agent_on_the_v1_env() -> None:
    """Only the env (and its layouts) differ from the v0 constrained baseline's agent."""
    v0, v1 = load_recipe("ppo_pid_lagrangian_v0"), load_recipe("ppo_pid_lagrangian_v1")
    assert v1.agent == v0.agent and v1.total_timesteps == v0.total_timesteps
    assert v1.env.config["layout"] == load_recipe("ppo_v1").env.config["layout"]
    assert all(v1.env.config["reward"][k] == 0.0 for k in ("out_of_view", "low_margin", "in_rna"))
    assert len(load_study("study_pid_lagrangian_v1").seeds) >= 5
