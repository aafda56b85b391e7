"""A study resumed by a fovgym that reads its frozen recipes differently fails at once, in
the driver, naming the file and the key (no Ray needed: the check comes before Ray starts)."""

from __future__ import annotations

import pytest
import yaml

from fovgym.core.errors import ConfigError
from fovgym.rl.study.config import load_study, variant_recipe
from fovgym.rl.study.results import STUDY_FILE, recipe_path
from fovgym.rl.study.runner import run_study


def test_resume_names_a_key_this_fovgym_does_not_know(tmp_path):
    recipe = {"name": "tiny", "total_timesteps": 256, "n_envs": 1, "vec_env": "dummy",
              "env": {"id": "fovgym/FovNav-v0", "scenario": "paper_sim"}}
    (tmp_path / "recipe.yaml").write_text(yaml.safe_dump(recipe))
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(
        {"name": "tiny", "recipe": str(tmp_path / "recipe.yaml"), "variants": {"a": []}, "seeds": [0]}))
    study = load_study(tmp_path / "study.yaml")
    study_dir = tmp_path / "study"
    recipe_path(study_dir, "a").parent.mkdir(parents=True)
    (study_dir / STUDY_FILE).write_text(yaml.safe_dump(study.to_dict(), sort_keys=False))
    frozen = variant_recipe(study, "a").to_dict()
    frozen["agent"]["shield"]["margin"] = 0.15        # a key an older fovgym wrote
    recipe_path(study_dir, "a").write_text(yaml.safe_dump(frozen, sort_keys=False))
    with pytest.raises(ConfigError, match=r"a\.yaml: agent\.shield\.margin: unknown key 'margin'.*frozen"):
        run_study(None, study_dir, resume=True, verbose=0)
