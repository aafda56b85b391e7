"""Random layouts (fovgym.layouts): determinism, ranges, start/goal outside RNA, the
crossing share, the layout pool, bounded failure and checked settings."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import fovgym
from fovgym.geometry.rna import analytic_rna
from fovgym.layouts import LayoutConfig, crosses, draw_markers, random_scenario

DEFAULT = LayoutConfig()


def draw(seed: int, settings: LayoutConfig = DEFAULT, region_fn=analytic_rna):
    return random_scenario(np.random.default_rng(seed), settings, region_fn)


def crossing(scenario, region) -> bool:
    return bool(crosses(region, np.array([scenario.start[:2]]), np.array([scenario.goal]))[0])


def test_same_seed_same_scenario_and_different_seeds_differ():
    a, _ = draw(7)
    b, _ = draw(7)
    assert a.to_dict() == b.to_dict()
    others = [draw(seed)[0].to_dict() for seed in range(8, 12)]
    assert all(o != a.to_dict() for o in others)
    assert len({str(o["markers"]) for o in others}) == len(others)


def test_scenario_round_trips_through_the_loader():
    sc, _ = draw(3)
    assert fovgym.load_scenario(sc.to_dict()).to_dict() == sc.to_dict()


def test_markers_within_the_requested_ranges():
    s = DEFAULT
    xmin, ymin, xmax, ymax = s.workspace
    counts = set()
    for seed in range(40):
        sc, _ = draw(seed)
        counts.add(len(sc.markers))
        assert 1 <= len(sc.markers) <= 3
        centres = np.array([m.center for m in sc.markers])
        for m in sc.markers:
            assert s.marker_size[0] <= m.size <= s.marker_size[1]
            assert s.marker_height[0] <= m.center[2] <= s.marker_height[1]
            assert s.inclination[0] - 1e-9 <= m.inclination <= s.inclination[1] + 1e-9
            assert m.feature_points()[:, 2].min() >= 0.0
            x, y = m.center[:2]
            # on or just outside the boundary (within boundary_offset), not inside
            out = max(xmin - x, x - xmax, ymin - y, y - ymax)
            assert s.boundary_offset[0] - 1e-9 <= out <= s.boundary_offset[1] + 1e-9
            # the normal's horizontal part points into the workspace
            centre = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])
            assert np.dot(m.normal[:2], centre - m.center[:2]) > 0
        gaps = np.linalg.norm(centres[:, None] - centres[None], axis=-1)[np.triu_indices(len(centres), 1)]
        assert np.all(gaps >= s.min_marker_separation)
    assert counts == {1, 2, 3}


def test_draw_markers_respects_a_narrow_range():
    s = LayoutConfig(n_markers=(2, 2), marker_size=(0.3, 0.3), inclination=(math.pi / 2, math.pi / 2))
    for seed in range(10):
        markers = draw_markers(np.random.default_rng(seed), s)
        assert len(markers) == 2
        for m in markers:
            assert m["size"] == 0.3
            assert abs(m["normal"][2]) < 1e-12


def test_start_and_goal_outside_rna_with_clearance_inside_the_workspace():
    s = DEFAULT
    xmin, ymin, xmax, ymax = s.workspace
    for seed in range(30):
        sc, region = draw(seed)
        ends = np.array([sc.start[:2], sc.goal])
        assert np.all(region.signed_distance(ends) > s.clearance)
        assert not region.contains(ends).any()
        assert np.all(ends >= np.array([xmin, ymin]) + s.edge_margin)
        assert np.all(ends <= np.array([xmax, ymax]) - s.edge_margin)
        assert math.dist(sc.start[:2], sc.goal) >= s.min_start_goal_distance
        assert -math.pi <= sc.start[2] < math.pi


def test_exact_region_at_a_coarse_resolution(tmp_path, monkeypatch):
    from fovgym.geometry.rna import exact

    # a cache folder of its own: the session's is shared by the pytest-xdist workers, which
    # add files to it while this test counts
    monkeypatch.setenv("FOVGYM_CACHE", str(tmp_path))

    def files():
        return sorted(str(p) for p in Path(tmp_path).rglob("*.npz"))

    before = len(exact._MEMORY), files()
    s = LayoutConfig(resolution=0.25)
    sc, region = random_scenario(np.random.default_rng(1), s)
    assert region.method == "exact"
    assert region.workspace == sc.workspace
    assert np.all(region.signed_distance(np.array([sc.start[:2], sc.goal])) > s.clearance)
    # fresh layouts (no pool) stay out of the region caches, which would grow per episode
    assert (len(exact._MEMORY), files()) == before
    # with a pool the exact region is cached on disk and reused
    pooled = LayoutConfig(resolution=0.25, pool_size=1, pool_seed=99)
    random_scenario(np.random.default_rng(2), pooled)
    assert len(files()) == len(before[1]) + 1


def test_crossing_share_near_the_setting():
    n = 60
    hits = sum(crossing(*draw(seed)) for seed in range(n))
    # Binomial(60, 0.5): sd 3.9; the bound is about 3.5 sd wide
    assert 16 <= hits <= 44


@pytest.mark.parametrize("share", [0.0, 1.0])
def test_crossing_share_zero_and_one(share):
    s = LayoutConfig(cross_share=share)
    for seed in range(20):
        assert crossing(*draw(seed, s)) == bool(share)


def test_pool_maps_seeds_onto_at_most_pool_size_layouts():
    s = LayoutConfig(pool_size=3)
    layouts, pairs = set(), set()
    for seed in range(30):
        sc, _ = draw(seed, s)
        d = sc.to_dict()
        layouts.add(str(d["markers"]))
        pairs.add((tuple(d["start"]), tuple(d["goal"])))
    assert 1 < len(layouts) <= 3
    assert len(pairs) > 3        # start and goal still vary per episode
    # the same pool index gives the same region object (cached, not recomputed)
    calls = []

    def counting(sc):
        calls.append(sc.content_hash())
        return analytic_rna(sc)

    for seed in range(20):
        draw(seed, LayoutConfig(pool_size=2, pool_seed=5), counting)
    assert len(calls) <= 2
    # another pool seed gives other layouts
    other = {str(draw(seed, LayoutConfig(pool_size=3, pool_seed=1))[0].to_dict()["markers"])
             for seed in range(10)}
    assert other.isdisjoint(layouts)


def test_impossible_settings_raise_instead_of_hanging():
    with pytest.raises(fovgym.ScenarioError, match="min_start_goal_distance"):
        LayoutConfig(min_start_goal_distance=20.0)
    # valid on its face, but no point of the workspace is 20 m from RNA
    s = LayoutConfig(clearance=20.0, max_layout_tries=5)
    with pytest.raises(RuntimeError, match="clearance=20.0"):
        draw(0, s)
    # a crossing is asked for, but the markers are too small to make any RNA worth crossing
    tiny = LayoutConfig(cross_share=1.0, n_markers=(1, 1), marker_size=(0.01, 0.01),
                          marker_height=(0.4, 0.4), inclination=(math.pi / 2, math.pi / 2),
                          max_layout_tries=5)
    with pytest.raises(RuntimeError, match="cross_share=1.0"):
        draw(0, tiny)


def test_from_dict_reads_values_and_rejects_unknown_keys():
    s = LayoutConfig.from_dict({"n_markers": [2, 3], "cross_share": 0.25, "pool_size": 4,
                                  "camera": {"width": 320, "height": 240}}, "cfg.yaml")
    assert s.n_markers == (2, 3) and s.cross_share == 0.25 and s.pool_size == 4
    assert s.camera.width == 320 and s.camera.mount_height == DEFAULT.camera.mount_height
    assert LayoutConfig.from_dict(None) == DEFAULT
    assert LayoutConfig.from_dict(DEFAULT.to_dict()) == DEFAULT
    with pytest.raises(fovgym.ScenarioError, match="cross_shar") as info:
        LayoutConfig.from_dict({"cross_shar": 0.5}, "cfg.yaml", "layout")
    assert info.value.key == "layout.cross_shar" and info.value.source == "cfg.yaml"
    with pytest.raises(fovgym.ScenarioError, match="camera.fov"):
        LayoutConfig.from_dict({"camera": {"fov": 1.0}})
    with pytest.raises(fovgym.ScenarioError, match="cross_share"):
        LayoutConfig.from_dict({"cross_share": 1.5})
    with pytest.raises(fovgym.ScenarioError, match="n_markers"):
        LayoutConfig.from_dict({"n_markers": [1, 4]})
    with pytest.raises(fovgym.ScenarioError, match="sides"):
        LayoutConfig.from_dict({"sides": "left"})


def test_markers_inside_the_workspace_keep_start_and_goal_clear_of_their_plates():
    """boundary_offset < 0 puts plates inside the workspace (as paper_sim has them): start
    and goal then keep plate_clearance from every plate footprint (checked with shapely,
    independently of the numpy distance the generator uses)."""
    import shapely

    from fovgym.geometry.scenario import plate_footprint

    s = LayoutConfig(boundary_offset=(-1.0, 0.3), plate_clearance=0.45)
    xmin, ymin, xmax, ymax = s.workspace
    inside = 0
    for seed in range(30):
        sc, _ = draw(seed, s)
        for m in sc.markers:
            x, y = m.center[:2]
            inside += bool(xmin < x < xmax and ymin < y < ymax)
            plate = shapely.Polygon(plate_footprint(m).footprint())
            for point in (sc.start[:2], sc.goal):
                assert plate.distance(shapely.Point(point)) >= s.plate_clearance - 1e-9
    assert inside >= 10
    with pytest.raises(fovgym.ScenarioError, match=r"plate_clearance.*got 0\.0;"):
        LayoutConfig(boundary_offset=(-1.0, 0.3))
    with pytest.raises(fovgym.ScenarioError, match="plate_clearance"):
        LayoutConfig(plate_clearance=-0.1)
