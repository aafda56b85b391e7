"""The conservative analytic RNA (issue 15): it holds the exact region on the shipped
scenarios and on seeded random layouts, every point it leaves out really sees every
feature point, and the RNA planner planning with it keeps all points in view."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import shapely
from support import REPO

import fovgym  # noqa: F401  (registers the envs)
from fovgym.geometry.camera import project
from fovgym.geometry.rna import analytic_rna, exact_rna
from fovgym.geometry.rna.conservative import aimed_view, certified, conservative_rna, lipschitz_px_per_rad
from fovgym.geometry.rna.fidelity import fidelity
from fovgym.geometry.scenario import load_scenario, shipped_scenarios
from fovgym.geometry.visibility import best_view
from fovgym.layouts import LayoutConfig, layout_scenario, pool_layout, random_scenario
from fovgym.planners import RNAPlanner

SEEDED_LAYOUTS = range(8)
"""Pool layouts (default LayoutConfig, pool seed 0) checked here; the study covers 200+."""


@pytest.fixture(scope="module", params=shipped_scenarios())
def shipped(request):
    sc = load_scenario(request.param)
    return sc, exact_rna(sc, resolution=0.05), conservative_rna(sc)


@pytest.fixture(scope="module", params=list(SEEDED_LAYOUTS), ids=lambda i: f"pool{i}")
def seeded(request):
    settings = LayoutConfig()
    sc = layout_scenario(settings, pool_layout(settings, request.param), f"pool-{request.param}")
    return sc, exact_rna(sc, resolution=0.1), conservative_rna(sc)


def _check_cover(sc, exact, cons):
    f = fidelity(cons, exact, sc)
    assert f.coverage >= 0.999, f"{sc.name}: covers {100 * f.coverage:.3f}% of the exact RNA in front"
    # and of the whole exact region (behind the markers too): the certificate is two-sided
    whole = shapely.difference(exact.rna, cons.rna).area
    assert whole <= 1e-3 * max(exact.rna.area, 1e-9), f"{sc.name}: misses {whole:.4f} m^2 of the exact RNA"
    return f


def test_covers_the_exact_region_on_the_shipped_scenarios(shipped):
    sc, exact, cons = shipped
    f = _check_cover(sc, exact, cons)
    assert cons.method == "conservative"
    print(f"{sc.name}: coverage {100 * f.coverage:.3f}%, area ratio {f.ratio:.2f}")
    assert f.ratio <= 1.8, f"{sc.name}: area ratio {f.ratio:.2f} (docs/rna_study.md reports the measured ones)"


def test_covers_the_exact_region_on_seeded_random_layouts(seeded):
    sc, exact, cons = seeded
    _check_cover(sc, exact, cons)


@pytest.mark.parametrize("name", ["tilted_acute", "tilted_obtuse"])
def test_the_paper_region_alone_does_not_cover(name):
    """The reason for the conservative region: on the inclined markers the paper's one
    misses exact RNA area in front of the markers (on the others it is within 0.3%)."""
    sc = load_scenario(name)
    assert fidelity(analytic_rna(sc), exact_rna(sc, resolution=0.05), sc).coverage < 0.99


def test_points_left_out_see_every_feature_point(shipped):
    """The certificate's claim checked directly: best_view keeps every point in view at
    random optical centres outside the conservative region (tolerance: best_view's
    search is within 0.5 px of the optimum)."""
    sc, _, cons = shipped
    rng = np.random.default_rng(15)
    xmin, ymin, xmax, ymax = sc.workspace
    xy = np.column_stack([rng.uniform(xmin, xmax, 3000), rng.uniform(ymin, ymax, 3000)])
    xy = xy[~cons.contains(xy)][:400]
    cam = sc.camera.for_planning()
    view = best_view(cam, sc.feature_points(), np.column_stack([xy, np.full(len(xy), cam.mount_height)]))
    assert view.margin.min() >= -0.5, f"{sc.name}: margin {view.margin.min():.2f} px at {xy[np.argmin(view.margin)]}"


def test_certificate_is_a_lower_bound_of_the_margin_in_the_cell():
    """The slack of a certified cell is a lower bound of the smallest margin of its
    centre's aimed view at any optical centre of the cell (sampled, corners included)."""
    sc = load_scenario("paper_sim")
    cam = sc.camera.for_planning()
    pts = sc.feature_points()
    rng = np.random.default_rng(3)
    centres = np.column_stack([rng.uniform(0.3, 5.0, 300), rng.uniform(-2.5, 2.5, 300)])
    half = 0.1                                          # half diagonal, m
    cert = certified(cam, pts, centres, half)
    ok, slack, pan, tilt = cert.ok, cert.slack, cert.pan, cert.tilt
    assert 20 < ok.sum() < len(ok) - 20
    side = half / np.sqrt(2)
    corners = np.array([[-1, -1], [-1, 1], [1, -1], [1, 1]]) * side
    tight = []
    for k in np.nonzero(ok)[0]:
        offs = np.vstack([corners, rng.uniform(-side, side, (40, 2))])
        moved = np.column_stack([centres[k] + offs, np.full(len(offs), cam.mount_height)])
        uv = project(cam, pts, moved, np.full(len(offs), pan[k]), np.full(len(offs), tilt[k]))
        m = np.minimum(np.minimum(uv[..., 0], cam.width - uv[..., 0]),
                       np.minimum(uv[..., 1], cam.height - uv[..., 1])).min(axis=1)
        assert m.min() >= slack[k] - 1e-6, f"cell {k}: margin {m.min():.3f} below the bound {slack[k]:.3f}"
        tight.append(m.min() - slack[k])
    # the bound is not vacuous: within ~1.5 L * turn of the sampled margins
    assert np.median(tight) < 0.5 * lipschitz_px_per_rad(cam) * half / 2.0


def test_aimed_view_matches_camera_projection():
    sc = load_scenario("three_markers")
    cam = sc.camera.for_planning()
    pts = sc.feature_points()
    rng = np.random.default_rng(1)
    c = np.column_stack([rng.uniform(-3, 3, (40, 2)), np.full(40, cam.mount_height)])
    pan, tilt, per_point = aimed_view(cam, pts, c)
    uv = project(cam, pts, c, pan, tilt)
    ref = np.minimum(np.minimum(uv[..., 0], cam.width - uv[..., 0]), np.minimum(uv[..., 1], cam.height - uv[..., 1]))
    front = per_point > -1e5
    assert np.allclose(per_point[front], ref[front], atol=1e-6)


def test_conservative_rna_is_its_own_function_and_bad_input():
    sc = load_scenario("paper_sim")
    region = conservative_rna(sc)
    assert region.method == "conservative"
    assert region.contains(np.array([[2.0, 0.0]])).shape == (1,)
    assert np.isfinite(region.signed_distance(np.array([2.0, 0.0]))).all()
    assert not region.rnh.is_empty and region.timings["total"] > 0
    with pytest.raises(TypeError, match="conservative_rna"):      # the old switch says where to go
        analytic_rna(sc, conservative=True)
    with pytest.raises(ValueError, match="min_cell"):
        conservative_rna(sc, min_cell=0.0)
    with pytest.raises(ValueError, match="min_cell"):
        conservative_rna(sc, min_cell=2.0, top_cell=1.0)
    with pytest.raises(ValueError, match="top_cell"):
        conservative_rna(sc, top_cell=float("nan"))
    with pytest.raises(ValueError, match="with_paper"):
        conservative_rna(sc, with_paper=1)


def test_with_paper_holds_the_paper_region():
    sc = load_scenario("tilted_acute")
    both = conservative_rna(sc, with_paper=True)
    paper = analytic_rna(sc)
    assert shapely.difference(paper.rna, both.rna).area < 1e-9
    assert shapely.difference(conservative_rna(sc).rna, both.rna).area < 1e-9


def _episode(env, planner, seed):
    """(success, smallest margin over all steps px, smallest margin after the first step px)."""
    obs, info = env.reset(seed=seed)
    planner.reset()
    margins = []
    while True:
        obs, _, terminated, truncated, info = env.step(planner.act(obs))
        margins.append(float(np.min(info["margins"])))
        if terminated or truncated:
            return bool(info["is_success"]), min(margins), min(margins[1:], default=np.inf)


@pytest.mark.parametrize("scenario", shipped_scenarios())
def test_planner_with_conservative_region_keeps_every_point_in_view(scenario):
    env = gym.make("fovgym/FovNav-v0", scenario=scenario, config={"rna": {"method": "conservative"}})
    try:
        assert env.unwrapped.region.method == "conservative"
        planner = RNAPlanner(env.unwrapped)
        for seed in (0, 1):
            success, smallest, _ = _episode(env, planner, seed)
            assert success, f"{scenario} seed {seed}: the planner did not reach the goal"
            assert smallest > 0, f"{scenario} seed {seed}: a point left the image ({smallest:.1f} px)"
    finally:
        env.close()


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_planner_with_conservative_region_where_the_exact_one_keeps_points_in_view(seed):
    """On seeded random layouts whose start-goal line crosses RNA: wherever the planner on
    the exact region keeps every point in view, the planner on the conservative one does
    too. From the second step on: on the first the camera still slews from the start
    view, whatever the region (the study found 4 such first-step losses in 93 episodes)."""
    sc, _ = random_scenario(np.random.default_rng(seed), LayoutConfig(cross_share=1.0))
    results = {}
    for method in ("exact", "conservative"):
        env = gym.make("fovgym/FovNav-v0", scenario=sc.to_dict(),
                       config={"rna": {"method": method, "resolution": 0.1}})
        try:
            results[method] = _episode(env, RNAPlanner(env.unwrapped), 0)
        finally:
            env.close()
    assert results["conservative"][0], f"layout {seed}: the conservative planner did not reach the goal"
    if results["exact"][2] > 0:
        assert results["conservative"][2] > 0, (f"layout {seed}: smallest margin {results['conservative'][2]:.1f} px "
                                                f"with the conservative region, {results['exact'][2]:.1f} px exact")


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_study_script_runs(tmp_path):
    """The study's one command, shrunk: tables, JSON and no missed exact area."""
    import json
    import subprocess
    import sys

    script = str(REPO / "scripts" / "rna_study.py")
    run = subprocess.run([sys.executable, script, "--random", "1", "--perpendicular", "1", "--obtuse", "0",
                          "--narrow", "0", "--planner-layouts", "1", "--seeds", "1", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    data = json.loads((tmp_path / "rna_study.json").read_text())
    assert len(data["layouts"]) == len(fovgym.shipped_scenarios()) + 2          # + 1 random, 1 perpendicular
    assert all(r["conservative"]["coverage"] >= 0.999 for r in data["layouts"])
    assert "| perpendicular |" in (tmp_path / "rna_study.md").read_text()
    bad = subprocess.run([sys.executable, script, "--random", "-1", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "--random" in bad.stderr
