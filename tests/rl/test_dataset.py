"""fovgym dataset: planner episodes written as a Minari dataset, read back with
minari.load_dataset and checked step for step against a replay of the stored actions in the
env its spec recreates."""

from __future__ import annotations

import numpy as np
import pytest
from support import TINY_DATASET
from support import TINY_RECIPE as SMALL

from fovgym.core.errors import ConfigError
from fovgym.rl.dataset import INFO_KEYS, load_dataset, write_dataset
from fovgym.rl.recipe import load_recipe


@pytest.fixture
def written(tiny_dataset):
    return tiny_dataset


def test_reads_back_with_minari(written):
    import minari

    ds = load_dataset(TINY_DATASET, out=written)
    assert isinstance(ds, minari.MinariDataset)
    assert ds.total_episodes == 2
    meta = list(ds.storage.get_episode_metadata(range(2)))
    assert [m["seed"] for m in meta] == [3, 4]
    for ep in ds.iterate_episodes():
        n = len(ep.actions)
        assert n == len(ep.rewards) == len(ep.terminations) == len(ep.truncations) > 0
        assert set(ep.observations) == {"camera", "rna_sdf", "scan", "state"}
        assert all(len(v) == n + 1 for v in ep.observations.values())
        assert set(ep.infos) == set(INFO_KEYS)
        assert ep.infos["cost"].shape == (n + 1,)
        assert np.all(np.abs(ep.actions) <= 1.0)
        assert ep.terminations[-1] or ep.truncations[-1]


def test_step_for_step_against_a_replay(written):
    ds = load_dataset(TINY_DATASET, out=written)
    env = ds.recover_environment()
    assert env.spec.id == "fovgym/FovNavRandom-v2"
    seeds = [m["seed"] for m in ds.storage.get_episode_metadata(range(ds.total_episodes))]
    try:
        for seed, ep in zip(seeds, ds.iterate_episodes()):
            obs, info = env.reset(seed=seed)
            for key in obs:
                np.testing.assert_allclose(ep.observations[key][0], obs[key], rtol=0, atol=1e-6)
            for t, action in enumerate(ep.actions):
                obs, reward, terminated, truncated, info = env.step(action)
                for key in obs:
                    np.testing.assert_allclose(ep.observations[key][t + 1], obs[key], rtol=0, atol=1e-5,
                                               err_msg=f"seed {seed} step {t} obs[{key}]")
                assert ep.rewards[t] == pytest.approx(reward, abs=1e-6)
                assert bool(ep.terminations[t]) == terminated and bool(ep.truncations[t]) == truncated
                assert ep.infos["cost"][t + 1] == pytest.approx(info["cost"])
                assert bool(ep.infos["is_success"][t + 1]) == bool(info["is_success"])
                np.testing.assert_allclose(ep.infos["pose"][t + 1], info["pose"], atol=1e-9)
            assert terminated or truncated
    finally:
        env.close()


def test_the_planner_reaches_the_goal_in_the_dataset(written):
    ds = load_dataset(TINY_DATASET, out=written)
    assert all(bool(ep.infos["is_success"][-1]) for ep in ds.iterate_episodes())


def test_held_out_seeds_are_refused(tmp_path):
    cfg = load_recipe("ppo", SMALL)
    with pytest.raises(ConfigError, match="seeds.*10000-10099 are the test seeds"):
        write_dataset(cfg, [5, 10003], out=tmp_path)
    with pytest.raises(ConfigError, match="seeds.*validation"):
        write_dataset(cfg, [20000], out=tmp_path)
    assert not any(tmp_path.iterdir())


def test_an_existing_dataset_is_kept(written):
    cfg = load_recipe("ppo", SMALL)
    with pytest.raises(FileExistsError, match=TINY_DATASET.split("/")[1]):
        write_dataset(cfg, [7], dataset_id=TINY_DATASET, out=written)
    assert load_dataset(TINY_DATASET, out=written).total_episodes == 2


def test_a_malformed_id_names_the_key(tmp_path):
    with pytest.raises(ConfigError, match="id.*not an id"):
        write_dataset(load_recipe("ppo", SMALL), [1], dataset_id="not an id", out=tmp_path)
