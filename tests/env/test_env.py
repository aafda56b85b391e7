"""FovNav-v0, FovNavPanTilt-v0, FovNavRandom-v0: env checkers, bounds, determinism,
config checking, info keys, rendering, the fast raster and view probe.

Vector envs and cross-process determinism are in tests/env/test_env_vector.py."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from support import REPO

import fovgym
from fovgym.envs import FOVNAV_ID, FOVNAV_PANTILT_ID, FOVNAV_RANDOM_ID, MAX_EPISODE_STEPS
from fovgym.envs.config import EnvVariant, default_config, parse_config

RANDOM_CONFIG = {"layout": {"pool_size": 3}}
"""A small pool keeps the cost of computing layouts (exact region + tracker field) bounded."""
ID_CONFIGS = {FOVNAV_ID: {}, FOVNAV_PANTILT_ID: {}, FOVNAV_RANDOM_ID: RANDOM_CONFIG}


def make_id(env_id: str, **overrides) -> gym.Env:
    """``env_id`` made the way users make it; the random env gets a small layout pool."""
    config = {**ID_CONFIGS[env_id], **overrides}
    kwargs = {} if env_id == FOVNAV_RANDOM_ID else {"scenario": "paper_sim"}
    return gym.make(env_id, render_mode="rgb_array", config=config, **kwargs)

INFO_KEYS = ("pose", "pan_tilt", "margins", "visible_fraction", "in_rna", "cost", "is_success", "rewards")


def make(**config) -> gym.Env:
    return gym.make(FOVNAV_ID, scenario="paper_sim", render_mode="rgb_array", config=config)


@pytest.fixture(scope="module")
def env():
    e = make()
    yield e
    e.close()


@pytest.fixture(scope="module", params=list(ID_CONFIGS))
def any_env(request):
    e = make_id(request.param)
    yield e
    e.close()


@pytest.mark.parametrize("env_id", list(ID_CONFIGS))
def test_registered_with_time_limit(env_id):
    spec = gym.spec(env_id)
    assert spec.max_episode_steps == MAX_EPISODE_STEPS
    import importlib
    importlib.reload(fovgym.envs)          # registering again is harmless
    fovgym.envs.register_envs()


def test_gymnasium_check_env_no_warnings(any_env):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(any_env.unwrapped)


def test_sb3_check_env_no_warnings(any_env):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(any_env.unwrapped, warn=True)


def test_checkers_accept_the_image_observation():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    e = make_id(FOVNAV_ID, observation={"image": True})
    try:
        assert e.observation_space["image"] == gym.spaces.Box(0, 255, (64, 64, 3), np.uint8)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            gym_check_env(e.unwrapped)
            sb3_check_env(e.unwrapped, warn=True)
        obs, _ = e.reset(seed=0)
        assert obs["image"].shape == (64, 64, 3) and obs["image"].std() > 5   # floor, sky and markers
    finally:
        e.close()


def test_image_size_is_configurable():
    e = make_id(FOVNAV_ID, observation={"image": True, "image_width": 48, "image_height": 40})
    try:
        obs, _ = e.reset(seed=0)
        assert obs["image"].shape == (40, 48, 3) and obs["image"].dtype == np.uint8
    finally:
        e.close()


def _random_steps(env: gym.Env, steps: int, seed: int) -> int:
    """Random actions across resets; every observation finite and inside the space. Returns
    the number of episodes started."""
    space = env.observation_space
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    episodes = 1
    for _ in range(steps):
        assert space.contains(obs), {k: (v.min(), v.max()) for k, v in obs.items()}
        assert all(np.all(np.isfinite(v)) for v in obs.values())
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward)
        if terminated or truncated:
            obs, _ = env.reset()
            episodes += 1
    assert space.contains(obs)
    return episodes


@pytest.mark.parametrize("env_id", [pytest.param(i, marks=() if i == "fovgym/FovNav-v0" else pytest.mark.slow)
                                    for i in ID_CONFIGS])  # one id in CI (under 10 min); -m slow: all
def test_10000_random_steps_stay_finite_and_inside_the_space(env_id):
    e = make_id(env_id)
    try:
        episodes = _random_steps(e, 10_000, seed=3)
        assert episodes > 5
    finally:
        e.close()


def test_same_seed_same_trajectory():
    def run() -> np.ndarray:
        e = make()
        try:
            obs, _ = e.reset(seed=11)
            e.action_space.seed(11)
            rows = [obs["state"]]
            for _ in range(60):
                obs, reward, *_ = e.step(e.action_space.sample())
                rows.append(np.append(obs["state"], reward))
            return np.concatenate(rows)
        finally:
            e.close()

    a, b = run(), run()
    np.testing.assert_array_equal(a, b)


def test_seed_changes_the_start(env):
    poses = {tuple(env.reset(seed=s)[1]["pose"].round(6)) for s in range(4)}
    assert len(poses) == 4


def test_info_keys_and_reward_terms(env):
    _, info = env.reset(seed=0)
    assert set(INFO_KEYS) <= set(info)
    _, reward, _, _, info = env.step(np.array([0.5, 0.0], np.float32))
    assert set(INFO_KEYS) <= set(info)
    assert info["pose"].shape == (3,) and info["pan_tilt"].shape == (2,) and info["margins"].shape == (4,)
    assert info["cost"] in (0.0, 1.0)
    assert reward == pytest.approx(sum(info["rewards"].values()))
    assert {"progress", "out_of_view", "low_margin", "in_rna", "time", "success", "collision"} <= set(info["rewards"])


def test_tracker_keeps_points_in_view_at_start(env):
    _, info = env.reset(seed=0)
    assert info["visible_fraction"] == 1.0 and info["cost"] == 0.0
    for _ in range(10):
        _, _, _, _, info = env.step(np.array([0.6, 0.2], np.float32))
    assert info["margins"].min() > 0.0


def test_render_is_camera_beside_map(env):
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[1] > img.shape[0]


@pytest.mark.parametrize("config, path", [
    ({"observation": {"rnaa": "none"}}, "observation.rnaa"),
    ({"rewards": {}}, "rewards"),
    ({"reward": {"progres": 1.0}}, "reward.progres"),
])
def test_unknown_config_key_is_named(config, path):
    with pytest.raises(fovgym.ScenarioError, match=path.replace(".", r"\.")) as err:
        parse_config(config)
    assert "allowed keys" in str(err.value)


def test_bad_config_values():
    with pytest.raises(fovgym.ScenarioError, match="observation.rna"):
        parse_config({"observation": {"rna": "grid"}})
    with pytest.raises(fovgym.ScenarioError, match="world"):
        parse_config({"world": {"physics_hz": 25, "control_hz": 10}})
    with pytest.raises(fovgym.ScenarioError, match="unknown key 'bogus'"):
        make(bogus=1)


@pytest.mark.parametrize("variant", [EnvVariant(FOVNAV_ID), EnvVariant(FOVNAV_PANTILT_ID, head_actions=True),
                                     EnvVariant(FOVNAV_RANDOM_ID, random_layout=True)])
def test_default_config_round_trips(variant):
    assert parse_config(default_config(variant), variant=variant) == parse_config(None, variant=variant)
    assert default_config()["world"] == {"physics_hz": 60, "control_hz": 10}


def test_rna_none_removes_rna_keys():
    e = make(observation={"rna": "none"})
    try:
        assert set(e.observation_space.spaces) == {"state"}
        obs, _ = e.reset(seed=0)
        assert set(obs) == {"state"}
    finally:
        e.close()


def test_rna_channels_by_name():
    e = make(observation={"rna": "sdf"}, rna={"method": "analytic"})
    try:
        assert set(e.observation_space.spaces) == {"state", "rna_sdf"}
        assert e.unwrapped.region.method == "analytic"
    finally:
        e.close()


def test_reset_options_config(env):
    _, info = env.reset(seed=0, options={"config": {"reset": {"start_xy_noise": 0.0, "start_yaw_noise": 0.0}}})
    np.testing.assert_allclose(info["pose"][:2], fovgym.load_scenario("paper_sim").start[:2], atol=1e-6)
    with pytest.raises(fovgym.ScenarioError, match="observation"):
        env.reset(options={"config": {"observation": {"rna": "none"}}})
    with pytest.raises(fovgym.ScenarioError, match="unknown key"):
        env.reset(options={"confg": {}})
    env.reset(seed=0, options={"config": {"reset": {"start_xy_noise": 0.1, "start_yaw_noise": 0.2}}})


def test_close_is_idempotent():
    e = make()
    e.close()
    e.close()
    with pytest.raises(RuntimeError, match="closed"):
        e.unwrapped.step(np.zeros(2, np.float32))


def _place(env: gym.Env, x: float, y: float, yaw: float, pan_offset: float = 0.0) -> None:
    """Teleport the robot (after a reset), the head at the best view plus ``pan_offset`` rad."""
    inner = env.unwrapped
    pan, tilt = inner.tracker.target(np.array([x, y, inner.scenario.camera.mount_height]))
    inner.world.reset(x, y, yaw, pan + pan_offset, tilt)
    inner._reset_episode_state(inner.world.state())


def test_success_terminates_with_bonus(env):
    env.reset(seed=0)
    gx, gy = env.unwrapped.scenario.goal
    _place(env, gx, gy - 0.05, 1.57)
    _, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    assert terminated and not truncated and info["is_success"]
    assert info["rewards"]["success"] > 0 and reward > 0


def test_leaving_the_workspace_terminates(env):
    env.reset(seed=0)
    xmin, ymin, xmax, ymax = env.unwrapped.scenario.workspace
    _place(env, xmax - 0.02, 0.0, 0.0)
    _, _, terminated, _, info = env.step(np.array([1.0, 0.0], np.float32))
    assert terminated and info["out_of_workspace"] and info["rewards"]["collision"] < 0


def test_consecutive_out_of_view_terminates_when_enabled():
    e = make(termination={"max_consecutive_out_of_view": 1})
    try:
        e.reset(seed=0)
        x, y, yaw = e.unwrapped.scenario.start
        _place(e, x, y, yaw, pan_offset=np.pi)      # head looking away from the markers
        _, _, terminated, _, info = e.step(np.zeros(2, np.float32))
        assert info["cost"] == 1.0 and info["visible_fraction"] < 1.0
        assert terminated and info["lost_view"]
    finally:
        e.close()


def test_registered_time_limit_truncates(env):
    env.reset(seed=0)
    for _ in range(MAX_EPISODE_STEPS):
        _, _, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
        assert not terminated
    assert truncated


@pytest.mark.parametrize("env_id", ["fovgym/FovNav-v2", "fovgym/FovNav-v1", FOVNAV_ID])
def test_wrapped_env_runs_without_warnings(env_id):
    # v0 and v1 get Gymnasium's one "out of date" notice (a newer version is registered), nothing else
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if not env_id.endswith("-v2"):
            warnings.filterwarnings("ignore", message=rf".*{env_id} is out of date.*upgrading to version `v2`",
                                    category=DeprecationWarning)
        e = gym.make(env_id, scenario="paper_sim", render_mode="rgb_array")
        try:
            e.reset(seed=0)
            e.step(e.action_space.sample())
            e.render()
        finally:
            e.close()


def test_tracker_field_is_close_to_best_view(env):
    """The interpolated best-view field loses at most a few px of margin against best_view."""
    from fovgym.geometry.camera import margins, project
    from fovgym.geometry.visibility import best_view

    inner = env.unwrapped
    sc = inner.scenario
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = sc.workspace
    xy = np.column_stack([rng.uniform(xmin, xmax, 40), rng.uniform(ymin, ymax, 40)])
    centres = np.column_stack([xy, np.full(len(xy), sc.camera.mount_height)])
    best = best_view(sc.camera, sc.feature_points(), centres)
    for (x, y), centre, m_best in zip(xy, centres, best.margin):
        if m_best < 20.0:        # near or inside RNA the best view is ill-conditioned
            continue
        pan, tilt = inner.tracker.target(np.array([x, y, inner.scenario.camera.mount_height]))
        m = margins(sc.camera, project(sc.camera, sc.feature_points(), centre, pan, tilt)).smallest()
        assert m >= m_best - 10.0, (x, y, m, m_best)


# ---------------------------------------------------------------------------- variants
def test_pan_tilt_actions_drive_the_head():
    e = make_id(FOVNAV_PANTILT_ID)
    try:
        inner = e.unwrapped
        assert e.action_space.shape == (4,) and inner.tracker is None
        e.reset(seed=0)
        before = inner.world.state()
        e.step(np.array([0.0, 0.0, 0.5, -0.5], np.float32))
        after = inner.world.state()
        rate = inner.config.action.max_pan_rate
        dt = 1.0 / inner.config.world.control_hz
        assert after.pan_joint - before.pan_joint == pytest.approx(0.5 * rate * dt, rel=0.1)
        assert after.tilt_joint < before.tilt_joint
    finally:
        e.close()


def test_pan_tilt_action_section_scales_the_head():
    e = make_id(FOVNAV_PANTILT_ID, action={"max_pan_rate": 1.0, "max_tilt_rate": 0.5})
    try:
        assert e.unwrapped.world.config.max_pan_rate == 1.0
        assert e.unwrapped.world.config.max_tilt_rate == 0.5
    finally:
        e.close()


def test_random_layouts_change_but_the_space_does_not():
    e = make_id(FOVNAV_RANDOM_ID)
    try:
        space = e.observation_space
        layouts, goals = set(), set()
        for seed in range(6):
            obs, info = e.reset(seed=seed)
            assert space.contains(obs)
            layouts.add(e.unwrapped.scenario.content_hash())
            goals.add(tuple(np.round(info["goal"], 6)))
        assert len(layouts) >= 2 and len(goals) == 6
        assert e.observation_space == space
        settings = e.unwrapped.config.layout
        assert e.unwrapped.scenario.workspace == settings.workspace
    finally:
        e.close()


def test_scenario_random_on_fovnav_v0():
    e = gym.make(FOVNAV_ID, scenario="random", config={"layout": {"pool_size": 2, "n_markers": [1, 1]},
                                                       "rna": {"method": "analytic"}})
    try:
        _, info = e.reset(seed=1)
        assert len(e.unwrapped.scenario.markers) == 1 and e.unwrapped.region.method == "analytic"
        assert set(INFO_KEYS) <= set(info)
    finally:
        e.close()


def test_random_layout_workspace_sets_the_bounds():
    e = make_id(FOVNAV_RANDOM_ID, layout={"pool_size": 2, "workspace": [-2.0, -2.0, 2.0, 2.0],
                                          "min_start_goal_distance": 1.5})
    try:
        reach = np.hypot(4.0, 4.0) + 1.0
        assert e.observation_space["state"].high[0] == pytest.approx(reach)
        with pytest.raises(fovgym.ScenarioError, match="layout"):
            e.reset(options={"config": {"layout": {"workspace": [-3, -3, 3, 3]}}})
        e.reset(seed=0, options={"config": {"layout": {"cross_share": 1.0}}})
    finally:
        e.close()


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("env_id, config, key", [
    (FOVNAV_ID, {"action": {"max_pan_rate": 1.0}}, "action"),
    (FOVNAV_ID, {"layout": {"pool_size": 2}}, "layout"),
    (FOVNAV_PANTILT_ID, {"layout": {}}, "layout"),
    (FOVNAV_RANDOM_ID, {"action": {}}, "action"),
])
def test_section_for_another_env_id_is_named(env_id, config, key):
    kwargs = {} if env_id == FOVNAV_RANDOM_ID else {"scenario": "paper_sim"}
    with pytest.raises(fovgym.ScenarioError) as err:
        gym.make(env_id, config=config, **kwargs)
    assert err.value.key == key and env_id in str(err.value)


@pytest.mark.parametrize("config, path", [
    ({"layout": {"pool_sise": 3}}, "layout.pool_sise"),
    ({"layout": {"n_markers": [0, 2]}}, "layout.n_markers[0]"),      # the element at fault
    ({"layout": {"camera": {"h_fov": -1}}}, "layout.camera.h_fov"),
    ({"observation": {"image_width": 4}}, "observation.image_width"),
])
def test_bad_layout_and_image_settings_are_named(config, path):
    with pytest.raises(fovgym.ScenarioError) as err:
        gym.make(FOVNAV_RANDOM_ID, config=config)
    assert err.value.key == path and FOVNAV_RANDOM_ID in str(err.value)


@pytest.mark.parametrize("scenario, key", [
    ({"name": "x"}, "camera"),
    ("no_such_scenario", ""),
])
def test_bad_scenario_fails_naming_the_key(scenario, key):
    with pytest.raises(fovgym.ScenarioError) as err:
        gym.make(FOVNAV_ID, scenario=scenario)
    assert err.value.key == key
    assert "shipped" in str(err.value) if not key else "missing required key" in str(err.value)


def test_bad_marker_in_scenario_is_named():
    d = fovgym.load_scenario("paper_sim").to_dict()
    d["markers"][0]["size"] = -1.0
    with pytest.raises(fovgym.ScenarioError, match=r"markers\[0\]\.size"):
        gym.make(FOVNAV_PANTILT_ID, scenario=d)


def test_random_env_rejects_a_fixed_scenario():
    with pytest.raises(fovgym.ScenarioError, match="scenario") as err:
        gym.make(FOVNAV_RANDOM_ID, scenario="paper_sim")
    assert FOVNAV_RANDOM_ID in str(err.value)


def test_bad_action_shape_is_named(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.unwrapped.step(np.zeros(3, np.float32))


def test_step_before_reset_on_random_layouts_says_reset():
    e = make_id(FOVNAV_RANDOM_ID)
    try:
        with pytest.raises(RuntimeError, match="reset"):
            e.unwrapped.step(np.zeros(2, np.float32))
    finally:
        e.close()


# ---------------------------------------------------------------------------- rendering
def _colour_share(img: np.ndarray, colour: tuple[int, int, int], tol: int = 12) -> float:
    return float(np.all(np.abs(img.astype(int) - colour) <= tol, axis=-1).mean())


def test_render_frame_shows_camera_and_map(env):
    from fovgym.envs import topdown_map
    from fovgym.envs.fovnav import CAMERA_VIEW_PX

    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([0.5, 0.0], np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    camera, world_map = frame[:, :CAMERA_VIEW_PX], frame[:, CAMERA_VIEW_PX:]
    assert camera.std() > 10                                   # floor, sky and markers
    assert (camera.max(axis=-1) < 60).mean() > 0.001           # black marker pattern in view
    assert _colour_share(world_map, topdown_map.RNA_FILL) > 0.05   # paper_sim's RNA is large
    assert _colour_share(world_map, topdown_map.ROBOT, 4) > 0.0005
    assert _colour_share(world_map, topdown_map.GOAL, 4) > 0.0002
    assert _colour_share(world_map, topdown_map.MARKER, 4) > 0.0002


def test_human_render_mode_needs_a_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="display"):
        gym.make(FOVNAV_ID, render_mode="human")


def test_human_render_mode_opens_the_pybullet_gui(display):
    e = gym.make(FOVNAV_ID, render_mode="human", config={"rna": {"resolution": 0.1}})
    try:
        assert e.unwrapped.world.connection.value == "gui"
        e.reset(seed=0)
        e.step(e.action_space.sample())
        assert e.render() is None
    finally:
        e.close()


# ---------------------------------------------------------------------------- hot-path helpers
def test_fast_raster_matches_the_exact_raster():
    from fovgym.envs.raster import EgoRaster
    from fovgym.geometry.rna import exact_rna, raster_offsets

    region = exact_rna(fovgym.load_scenario("paper_sim"), resolution=0.05)
    offsets = raster_offsets(32, 0.1)
    fast = EgoRaster(region, offsets)
    rng = np.random.default_rng(0)
    out = np.empty(32 * 32, np.float32)
    differ = []
    for _ in range(300):
        x, y, yaw = rng.uniform(-2.0, 6.0), rng.uniform(-4.0, 6.0), rng.uniform(-7.0, 7.0)
        exact = region.raster(x, y, yaw, offsets).reshape(-1)
        differ.append(np.mean(fast(x, y, yaw, out) != exact))
    assert np.mean(differ) < 0.005 and np.max(differ) < 0.03
    far = fast(100.0, 100.0, 0.0, out)                          # outside the grid: exact fallback
    np.testing.assert_array_equal(far, region.raster(100.0, 100.0, 0.0, offsets).reshape(-1))


def test_view_probe_matches_camera_project():
    from fovgym.envs.view import ViewProbe
    from fovgym.geometry.camera import in_image, margins, project

    sc = fovgym.load_scenario("three_markers")
    points, cam = sc.feature_points(), sc.camera
    probe = ViewProbe(cam, points)
    rng = np.random.default_rng(1)
    for k in range(300):
        centre = np.array([rng.uniform(-4, 4), rng.uniform(-4, 4), cam.mount_height])
        pan, tilt = rng.uniform(-np.pi, np.pi), rng.uniform(-1.2, 1.2)
        seen = None if k % 3 == 0 else rng.random(len(points)) < (0.0 if k % 3 == 1 and k % 7 == 0 else 0.6)
        m, vis = probe(centre, pan, tilt, seen)
        uv = project(cam, points, centre, pan, tilt)
        np.testing.assert_allclose(m, np.array(margins(cam, uv, over=seen), dtype=float), rtol=1e-12, atol=1e-6)
        expected = in_image(cam, uv) if seen is None else in_image(cam, uv) & seen
        np.testing.assert_array_equal(vis, expected)


def test_fast_lookup_matches_region_lookup():
    from fovgym.envs.raster import EgoRaster
    from fovgym.geometry.rna import exact_rna, raster_offsets

    region = exact_rna(fovgym.load_scenario("paper_sim"), resolution=0.05)
    fast = EgoRaster(region, raster_offsets(8, 0.1))
    rng = np.random.default_rng(2)
    for x, y in np.column_stack([rng.uniform(-5, 9, 300), rng.uniform(-7, 9, 300)]):
        inside, sdf, direction = region.lookup(x, y)
        assert fast.lookup(x, y) == (inside, sdf, float(direction[0]), float(direction[1]))


def test_readme_env_example_runs():
    import re

    text = (REPO / "README.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "gym.make" in b]
    assert blocks, "the README's quick start must show gym.make"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["frame"].dtype == np.uint8 and namespace["obs"]["image"].shape == (64, 64, 3)


def test_bench_env_reports_a_note_without_panda_gym(monkeypatch):
    from fovgym.bench import BENCHMARKS
    from fovgym.bench import env as bench_env

    assert "env" in BENCHMARKS
    monkeypatch.setattr(bench_env, "_panda_steps_per_second", lambda: None)
    monkeypatch.setattr(bench_env, "_vec_steps_per_second", lambda: 1.0)
    monkeypatch.setattr(bench_env, "_mb_per_env", lambda: 2.0)
    monkeypatch.setattr(bench_env, "env_steps_per_second", lambda make, steps=8, repeats=1, seed=0: 100.0)
    rows = dict(bench_env.run())
    assert "panda-gym not installed" in rows["PandaReach-v3"]
    assert rows["memory per FovNav-v0 env (RSS growth, target <= 250 MB)"] == "2.0 MB"


def test_random_render_shows_the_current_goal():
    from fovgym.envs import topdown_map
    from fovgym.envs.fovnav import CAMERA_VIEW_PX

    e = make_id(FOVNAV_RANDOM_ID, layout={"pool_size": 1})
    try:
        for seed in (0, 1):
            e.reset(seed=seed)
            inner = e.unwrapped
            world_map = e.render()[:, CAMERA_VIEW_PX:]
            col, row = inner._painter.to_px(*inner.scenario.goal)
            assert tuple(world_map[int(row), int(col)]) == topdown_map.GOAL
    finally:
        e.close()


def test_non_finite_actions_are_rejected_with_the_argument_name(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: expected finite"):
        env.step(np.array([np.nan, 0.0], np.float32))


def test_record_video_writes_an_episode(tmp_path):
    """gymnasium's RecordVideo (moviepy, in the train extra) records the rgb_array render."""
    env = gym.wrappers.RecordVideo(gym.make(FOVNAV_ID, render_mode="rgb_array", max_episode_steps=5,
                                            config={"rna": {"resolution": 0.1}}),
                                   str(tmp_path), episode_trigger=lambda i: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.action_space.sample())
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000
