"""Policies meet the env version they were trained for: ``fovgym eval`` refuses a v0 policy
on a v1 id (and the reverse) with a one-line message, and picks version-matched defaults."""

from __future__ import annotations

import pytest

from fovgym.cli import main
from fovgym.core.errors import ConfigError
from fovgym.rl.evaluate import env_id_for, evaluate
from fovgym.rl.policy import shipped_env_id, shipped_policies
from fovgym.rl.policy_specs import default_policies


def test_shipped_policies_know_their_version():
    assert shipped_policies(0) == ["ppo_random", "ppo_random_no_rna"]
    assert all(shipped_env_id(n) == "fovgym/FovNavRandom-v0" for n in shipped_policies(0))
    assert set(shipped_policies()) >= set(shipped_policies(0)) | set(shipped_policies(1))
    assert default_policies("fovgym/FovNav-v0") == ["rna_planner", "straight", "shipped:ppo_random",
                                                    "shipped:ppo_random_no_rna"]
    v1 = default_policies("fovgym/FovNav-v1")
    assert v1[:2] == ["rna_planner", "straight"] and not {"shipped:ppo_random", "shipped:ppo_random_no_rna"} & set(v1)


def test_a_v0_policy_on_a_v1_env_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"ppo_random: trained on fovgym/FovNavRandom-v0 \(v0\), but this evaluation "
                                          r"runs fovgym/FovNav-v1 \(v1\)"):
        evaluate(["shipped:ppo_random"], seeds=[0], out=tmp_path, env_id="fovgym/FovNav-v1", figures=False,
                 verbose=False)


def test_the_refusal_is_one_line_from_the_command_line(tmp_path, capsys):
    code = main(["eval", "shielded:shipped:ppo_random", "--env", "fovgym/FovNavRandom-v1", "--scenario", "random",
                 "--seeds", "0-1", "--no-figures", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("fovgym: policies: shielded:ppo_random: trained on")


def test_random_layout_ids_run_fixed_scenarios_in_their_own_version():
    assert env_id_for("fovgym/FovNavRandom-v0", "paper_sim") == "fovgym/FovNav-v0"
    assert env_id_for("fovgym/FovNavRandom-v1", "paper_sim") == "fovgym/FovNav-v1"
    assert env_id_for("fovgym/FovNavRandom-v1", "random") == "fovgym/FovNavRandom-v1"
    assert env_id_for("fovgym/FovNavPanTilt-v1", "paper_sim") == "fovgym/FovNavPanTilt-v1"
