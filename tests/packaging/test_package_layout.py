"""The package is complete wherever it is installed: shipped data through importlib.resources,
every subpackage listed for the wheel, no sys.path edits, one-line errors that list what is
shipped. (The wheel itself is built and run from outside the checkout by .ci/wheel_check.)"""

from __future__ import annotations

import re

import pytest
import tomllib
from support import REPO

import fovgym
from fovgym.core.errors import ConfigError, ScenarioError
from fovgym.core.resources import DataKind, resolve_yaml, shipped_names
from fovgym.rl.recipe import load_recipe


def test_every_package_under_fovgym_is_listed_for_the_wheel():
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "fovgym").rglob("__init__.py")}
    assert found | {"fovgym.configs"} == listed


def test_shipped_scenarios_and_recipes_are_found_by_name():
    assert {"paper_sim", "three_markers"} <= set(fovgym.shipped_scenarios())
    assert "ppo" in shipped_names(DataKind.RECIPE)
    assert resolve_yaml("ppo", DataKind.RECIPE).name == "ppo.yaml"
    assert load_recipe("ppo").env.id == "fovgym/FovNavRandom-v2"            # the default recipe is v2's
    assert load_recipe("ppo_v0").env.id == "fovgym/FovNavRandom-v0"
    assert load_recipe(REPO / "configs" / "ppo.yaml") == load_recipe()


def test_unknown_names_list_what_is_shipped():
    with pytest.raises(ScenarioError, match="no such shipped scenario.*paper_sim"):
        fovgym.load_scenario("paper_simm")
    with pytest.raises(ConfigError, match="no such shipped training recipe.*ppo"):
        load_recipe("ppo_typo")


def test_misspelled_keys_say_what_they_probably_meant():
    data = fovgym.load_scenario("paper_sim").to_dict()
    data["camera"]["mount_hieght"] = data["camera"].pop("mount_height")
    with pytest.raises(ScenarioError, match=r"camera.mount_height: missing .*'mount_hieght': did you mean"):
        fovgym.load_scenario(data)
    data["camera"]["mount_height"] = 0.4
    with pytest.raises(ScenarioError, match=r"camera.mount_hieght: unknown key .*did you mean 'mount_height'"):
        fovgym.load_scenario(data)
    with pytest.raises(ConfigError, match=r"did you mean 'total_timesteps'"):
        load_recipe("ppo", ["total_timestep=10"])


def test_no_sys_path_edits_in_the_package():
    offenders = [str(p.relative_to(REPO)) for p in (REPO / "fovgym").rglob("*.py")
                 if re.search(r"\bsys\.path\b", p.read_text())]
    assert offenders == []


def test_scenario_error_is_a_config_error():
    assert issubclass(ScenarioError, ConfigError) and issubclass(ConfigError, ValueError)
