"""The exact region: closed-form cases, agreement with best_view, caching, grid queries."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

import fovgym
from fovgym.core import cache
from fovgym.geometry.rna import exact
from fovgym.geometry.rna.exact import exact_rna
from fovgym.geometry.rna.region import raster_offsets
from fovgym.geometry.visibility import best_view

THETA, PHI, SIZE, HEIGHT = 1.0, 0.8, 0.6, 0.5


def single_marker(points: int = 5, distance: float = 0.0, name: str = "single") -> fovgym.Scenario:
    """One vertical marker at camera height on the plane x = distance, facing +x."""
    return fovgym.load_scenario({
        "name": name,
        "camera": {"h_fov": THETA, "v_fov": PHI, "width": 400, "height": 300, "mount_height": HEIGHT},
        "markers": [{"center": [distance, 0.0, HEIGHT], "normal": [1, 0, 0], "size": SIZE, "points": points}],
        "start": [distance + 2.5, -1.5, 0.0], "goal": [distance + 2.5, 1.5],
        "workspace": [distance + 0.01, -1.5, distance + 3.0, 1.5],
    })


@pytest.fixture(scope="module")
def single_region():
    return exact_rna(single_marker(), resolution=0.02)


def test_rnh_of_one_vertical_marker_is_the_inscribed_angle_disc_segment(single_region):
    # The chord (0, +-s/2) subtends more than theta inside the disc of radius
    # r = s / (2 sin theta) centred d = s / (2 tan theta) in front of it.
    r = SIZE / (2 * math.sin(THETA))
    d = SIZE / (2 * math.tan(THETA))
    expected = math.pi * r ** 2 - r ** 2 * THETA + d * SIZE / 2     # disc minus the segment behind x = 0
    region = single_region.rnh
    assert region.area == pytest.approx(expected, rel=0.02)
    disc = shapely.Point(d, 0.0).buffer(r, 256)
    assert region.symmetric_difference(disc.intersection(shapely.box(0.01, -1.5, 3, 1.5))).area < 0.02 * expected


def test_rnv_on_the_normal_line_ends_where_the_height_subtends_phi(single_region):
    end = SIZE / (2 * math.tan(PHI / 2))
    inside = single_region.rnv.contains(shapely.Point(end - 0.03, 0.0))
    outside = single_region.rnv.contains(shapely.Point(end + 0.03, 0.0))
    assert inside and not outside


def test_markers_far_away_give_an_empty_region():
    region = exact_rna(single_marker(distance=0.0, name="far").__class__(
        **{**single_marker().__dict__, "workspace": (6.0, -1.5, 9.0, 1.5),
           "start": (7.0, 0.0, 0.0), "goal": (8.0, 0.0)}), resolution=0.1)
    assert region.rna.is_empty and region.rnh.is_empty and region.rnv.is_empty


def test_inside_is_infeasible_and_outside_is_feasible(single_region):
    sc = single_marker()
    pts = sc.feature_points()
    for xy, feasible in [((0.2, 0.0), False), ((2.5, 1.0), True)]:
        bv = best_view(sc.camera, pts, np.array([xy[0], xy[1], HEIGHT]))
        assert bool(bv.feasible[0]) is feasible
        assert bool(single_region.contains(np.array([xy]))[0]) is (not feasible)


def test_contains_agrees_with_best_view_away_from_the_boundary():
    sc = fovgym.load_scenario("paper_sim")
    res = 0.05
    region = exact_rna(sc, resolution=res)
    rng = np.random.default_rng(3)
    boundary = region.rna.boundary
    # points scattered around the boundary, within 0.5 m of it
    seeds = shapely.get_coordinates(boundary.segmentize(0.05))
    xy = seeds[rng.integers(len(seeds), size=3000)] + rng.normal(0, 0.2, size=(3000, 2))
    ws = sc.workspace
    xy = xy[(xy[:, 0] > ws[0]) & (xy[:, 0] < ws[2]) & (xy[:, 1] > ws[1]) & (xy[:, 1] < ws[3])]
    far = shapely.distance(boundary, shapely.points(xy)) > res / 2
    xy = xy[far]
    centres = np.column_stack([xy, np.full(len(xy), sc.camera.mount_height)])
    feasible = best_view(sc.camera, sc.feature_points(), centres).feasible
    agree = np.mean(region.contains(xy) == ~feasible)
    assert len(xy) > 1000
    assert agree >= 0.99, agree


def test_coupling_makes_rna_at_least_the_union(single_region):
    union = single_region.rnh.union(single_region.rnv)
    assert union.difference(single_region.rna).area < 1e-3
    assert single_region.rna.is_valid


def test_cache_hit_miss_and_corrupt_file(tmp_path, monkeypatch):
    monkeypatch.setenv("FOVGYM_CACHE", str(tmp_path))
    monkeypatch.setattr(exact, "_MEMORY", {})
    sc = single_marker(name="cached")
    first = exact_rna(sc, resolution=0.1)
    assert "compute_s" in first.timings
    files = list((tmp_path / "rna").glob("*.npz"))
    assert len(files) == 1
    exact._MEMORY.clear()
    second = exact_rna(sc, resolution=0.1)                   # from disk
    assert "cached_s" in second.timings
    assert second.rna.equals(first.rna)
    exact._MEMORY.clear()
    other = exact_rna(sc, resolution=0.12)                   # a different key: a miss
    assert "compute_s" in other.timings
    files[0].write_bytes(b"PK\x03\x04 this is not a valid archive")
    exact._MEMORY.clear()
    again = exact_rna(sc, resolution=0.1)                    # corrupt: recomputed, not trusted
    assert "compute_s" in again.timings and again.rna.equals(first.rna)
    assert cache.load("rna", files[0].stem) is not None      # and rewritten whole


def test_cache_rejects_a_file_with_a_wrong_checksum(tmp_path, monkeypatch):
    monkeypatch.setenv("FOVGYM_CACHE", str(tmp_path))
    cache.store("demo", "k", {"a": np.arange(5)})
    path = tmp_path / "demo" / "k.npz"
    with np.load(path) as data:
        arrays = dict(data)
    arrays["a"] = np.arange(6)
    np.savez(path, **arrays)
    assert cache.load("demo", "k") is None


def test_grid_queries_agree_with_the_shapely_geometry(single_region):
    region = single_region
    rng = np.random.default_rng(0)
    xy = np.column_stack([rng.uniform(0.0, 3.0, 4000), rng.uniform(-1.5, 1.5, 4000)])
    exact_inside = region.contains(xy)
    grid = region.grid
    rows, cols, valid = grid.cell_index(xy)
    grid_inside = grid.inside[rows, cols] & valid
    dist = np.abs(region.signed_distance(xy))
    cell = grid.resolution
    away = dist > cell * 0.75
    assert np.array_equal(grid_inside[away], exact_inside[away])
    sdf_err = np.abs(grid.sdf[rows, cols] - region.signed_distance(xy))
    assert np.max(sdf_err) < 1.5 * cell
    inside, sd, direction = region.lookup(2.5, 0.0)
    assert not inside and sd > 0 and direction[0] < -0.9      # the region lies towards -x


def test_egocentric_raster_is_heading_aligned(single_region):
    offsets = raster_offsets(32, 0.1)
    facing = single_region.raster(1.5, 0.0, math.pi, offsets)         # looking at the marker
    away = single_region.raster(1.5, 0.0, 0.0, offsets)
    assert facing[:16].sum() > 0 and facing[16:].sum() == 0           # ahead = top rows
    # turning around mirrors the raster (up to cells cut by the grid at the edges)
    assert np.mean(away != facing[::-1, ::-1]) < 0.02


def test_bad_resolution_is_rejected():
    with pytest.raises(ValueError, match="resolution"):
        exact_rna(single_marker(), resolution=0)


def _store_many(folder: str, seed: int) -> None:
    import os

    os.environ["FOVGYM_CACHE"] = folder
    rng = np.random.default_rng(seed)
    for _ in range(40):
        cache.store("race", "same-key", {"a": rng.random(20000)})


def test_two_processes_racing_on_one_key_leave_a_valid_entry(tmp_path, monkeypatch):
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_store_many, args=(str(tmp_path), seed)) for seed in (1, 2)]
    for p in procs:
        p.start()
    monkeypatch.setenv("FOVGYM_CACHE", str(tmp_path))
    seen = 0
    while any(p.is_alive() for p in procs):
        if (tmp_path / "race" / "same-key.npz").exists():
            entry = cache.load("race", "same-key")        # never torn: whole or absent
            assert entry is not None and entry["a"].shape == (20000,)
            seen += 1
    for p in procs:
        p.join()
        assert p.exitcode == 0
    assert cache.load("race", "same-key") is not None
    assert not list((tmp_path / "race").glob("*.tmp"))


def test_infeasibility_proof_never_contradicts_best_view():
    # exact_rna skips best_view where _certainly_infeasible proves a node infeasible:
    # best_view must then find no view in either camera of each region
    from fovgym.layouts import LayoutConfig, draw_layout, layout_scenario

    rng = np.random.default_rng(11)
    settings = LayoutConfig()
    scenarios = [fovgym.load_scenario("paper_sim"), single_marker()]
    scenarios += [layout_scenario(settings, draw_layout(rng, settings)) for _ in range(2)]
    proven = 0
    for sc in scenarios:
        for cam in exact.constraint_cameras(sc.camera.for_planning()).values():
            ws = sc.workspace
            centres = np.column_stack([rng.uniform(ws[0], ws[2], 600), rng.uniform(ws[1], ws[3], 600),
                                       np.full(600, cam.mount_height)])
            infeasible = exact._certainly_infeasible(cam, sc.feature_points(), centres)
            proven += int(infeasible.sum())
            if infeasible.any():
                assert not best_view(cam, sc.feature_points(), centres[infeasible]).feasible.any()
    assert proven > 200          # the proof is exercised


def test_exact_nodes_cover_every_sign_change(single_region):
    # only nodes next to a sign change place the zero contour: they must all be exact
    region = exact.margin_field(single_marker().camera, single_marker().feature_points(),
                                *exact.grid_axes(single_marker().workspace, 0.05))
    negative = region.value < 0
    from scipy import ndimage
    block = np.ones((3, 3), bool)
    change = (negative & ndimage.binary_dilation(~negative, structure=block)) | \
             (~negative & ndimage.binary_dilation(negative, structure=block))
    assert change.any()
    assert np.all(region.exact[change] | ~region.refined[change])
