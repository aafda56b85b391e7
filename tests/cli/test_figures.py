"""Every figure-producing command, rendered and read back before it is saved: titles that say
what is drawn, axis labels with units, one seed per panel, legends outside the data, paths
that overlap both visible, margins on shared axes, and start, goal and points that stand
out on the margin field."""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.colors import to_rgb
from support import REPO

from fovgym.cli import main
from fovgym.figures import region_maps


class Drawn:
    """What a saved figure showed: its texts, each data panel and its legends' boxes."""

    def __init__(self, fig) -> None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        self.fig = fig
        self.suptitle = fig._suptitle.get_text() if fig._suptitle is not None else ""
        self.axes = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
        legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        self.legend_boxes = [legend.get_window_extent(renderer) for legend in legends]
        self.legend_texts = [t.get_text() for legend in legends for t in legend.get_texts()]
        self.axes_boxes = [ax.get_window_extent(renderer) for ax in self.axes]

    def titles(self) -> list[str]:
        return [ax.get_title() for ax in self.axes]

    def assert_labelled(self, x: str, y: str) -> None:
        for ax in self.axes:
            assert ax.get_ylabel() == y, ax.get_title()
        assert any(ax.get_xlabel() == x for ax in self.axes)

    def assert_legends_outside(self) -> None:
        assert self.legend_boxes, "no legend"
        for legend in self.legend_boxes:
            for box in self.axes_boxes:
                assert not legend.overlaps(box), "a legend covers a panel"


@pytest.fixture
def drawn(monkeypatch) -> dict[str, Drawn]:
    """{file name: Drawn} of every figure saved while the test runs."""
    seen: dict[str, Drawn] = {}
    save = region_maps.save_figure

    def record(fig, path):
        seen[Path(path).name] = Drawn(fig)
        return save(fig, path)
    monkeypatch.setattr(region_maps, "save_figure", record)
    monkeypatch.setenv("FOVGYM_PROGRESS", "0")
    return seen


def _marker(ax, label: str):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def _field_colour(ax, x: float, y: float) -> np.ndarray:
    """The margin field's colour at (x, y) as drawn (alpha over white)."""
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    xs, ys = mesh.get_coordinates()[0, :, 0], mesh.get_coordinates()[:, 0, 1]
    i = int(np.clip(np.searchsorted(ys, y) - 1, 0, mesh.get_array().shape[0] - 1))
    j = int(np.clip(np.searchsorted(xs, x) - 1, 0, mesh.get_array().shape[1] - 1))
    rgba = mesh.to_rgba(mesh.get_array()[i, j])
    alpha = mesh.get_alpha() if mesh.get_alpha() is not None else 1.0
    return alpha * np.array(rgba[:3]) + (1 - alpha) * np.ones(3)


def test_region_map_says_what_it_shows_and_its_markers_stand_out(tmp_path, drawn):
    assert main(["rna", "--scenario", "paper_sim", "--resolution", "0.1", "--out", str(tmp_path)]) == 0
    fig = drawn["rna_paper_sim.png"]
    (title,) = fig.titles()
    assert "paper_sim" in title and "exact (solid) and analytic (dashed)" in title and "z = 0.4 m" in title
    fig.assert_labelled("x (m)", "y (m)")
    fig.assert_legends_outside()
    ax = fig.axes[0]
    for label in ("start", "goal", "feature points"):
        line = _marker(ax, label)
        assert to_rgb(line.get_markeredgecolor()) == (0.0, 0.0, 0.0), label
        face = np.array(to_rgb(line.get_markerfacecolor()))
        for x, y in line.get_xydata():
            # not the colour of the field under it (the old start was green on green)
            assert np.linalg.norm(face - _field_colour(ax, x, y)) > 0.3, (label, x, y)


def test_demo_figures_name_their_seeds_and_keep_every_curve_visible(tmp_path, drawn):
    from fovgym.envs import DEFAULT_ENV_ID
    from fovgym.rl.policy import shipped_display_name
    from fovgym.rl.policy_specs import default_policies
    from fovgym.rl.summary import policy_cell

    assert main(["demo", "--out", str(tmp_path), "--resolution", "0.1", "--seeds", "10000-10001"]) == 0
    policies = default_policies(DEFAULT_ENV_ID)           # the planners and the shipped v2 policies
    labels = [p.removeprefix("shipped:") for p in policies]
    shown = [policy_cell(label, shipped_display_name(label)) for label in labels]
    paths = drawn["trajectories_paper_sim.png"]
    (title,) = paths.titles()
    assert f"paper_sim: trajectories of {len(policies)} policies, 2 seeds each (seeds 10000, 10001)" in title
    assert "fovgym/FovNav-v2, camera-model RNA" in title             # the model the demo measured with
    paths.assert_labelled("x (m)", "y (m)")
    paths.assert_legends_outside()
    assert set(shown) <= set(paths.legend_texts)
    assert {"obstacle boxes", "marker plates (top view)", "workspace edge"} & set(paths.legend_texts)
    # overlapping paths: each policy thinner than the one drawn before it, on top of it
    widths = {}
    for line in paths.axes[0].get_lines():
        if line.get_label() in shown:
            widths[line.get_label()] = (line.get_zorder(), line.get_linewidth())
    ordered = sorted(widths.values())
    assert len(ordered) == len(policies) and all(a[1] > b[1] for a, b in zip(ordered, ordered[1:]))

    margins = drawn["margins_paper_sim.png"]
    assert "pixel margins over time, first seed of each policy (10000)" in margins.suptitle
    assert len(margins.axes) == len(policies)
    for ax, title in zip(margins.axes, margins.titles()):
        assert re.findall(r"seed \d+", title) == ["seed 10000"], title
        assert ax.get_xlim() == margins.axes[0].get_xlim() and ax.get_ylim() == margins.axes[0].get_ylim()
        curves = [(line.get_color(), str(line.get_linestyle()), line.get_linewidth()) for line in ax.get_lines()[:4]]
        assert len(set(curves)) == 4 and len({c[2] for c in curves}) == 4      # four widths: none hidden
    margins.assert_labelled("time (s)", "margin (px)")
    margins.assert_legends_outside()
    assert {"left", "right", "top", "bottom"} <= set(margins.legend_texts)


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_random_layout_figure_titles_match_their_panels(tmp_path, drawn):
    policies = ["straight", "rna_planner", "shipped:ppo_random", "shielded:shipped:ppo_random"]
    assert main(["eval", *policies, "--env", "fovgym/FovNavRandom-v0", "--scenario", "random",
                 "--seeds", "10000-10007", "--env-config", "{layout: {pool_size: 4}}", "--out", str(tmp_path)]) == 0
    fig = drawn["trajectories_random.png"]
    titles = fig.titles()
    assert len(titles) == 6
    for title in titles:
        assert len(re.findall(r"seed (\d+)", title)) == 1, title
    crossing = sum("straight line crosses RNA" in t for t in titles)
    clear = sum("straight line stays clear of RNA" in t for t in titles)
    assert crossing + clear == 6
    assert "Trajectories on 6 of the random layouts of seeds 10000-10007" in fig.suptitle
    if crossing:
        assert f"{crossing} whose straight start-goal line crosses RNA" in fig.suptitle
    if clear:
        assert f"{clear} where it stays clear of RNA" in fig.suptitle
    else:
        assert "stays clear" not in fig.suptitle
    fig.assert_labelled("x (m)", "y (m)")
    fig.assert_legends_outside()
    # the shielded policy, dashed over the plain one; where they drove the same path, a note says so
    notes = [t.get_text() for ax in fig.axes for t in ax.texts]
    shield = json.loads((tmp_path / "summary.json").read_text())
    same = [e["seed"] for e in shield["episodes"] if e["policy"] == "ppo_random"]
    assert same and any("same path: shielded:ppo_random = ppo_random" in n for n in notes)
    styles = {line.get_color(): line.get_linestyle() for ax in fig.axes for line in ax.get_lines()}
    assert styles[region_maps.KNOWN_COLOURS["shielded:ppo_random"]] != "-"


def _load_script(name: str):
    spec = importlib.util.spec_from_file_location(f"script_{name}", REPO / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow  # CI keeps under 10 min; `python -m pytest -m slow` runs it
def test_study_profile_figure(tmp_path, drawn):
    # the hand-made study of the report's own tests
    spec = importlib.util.spec_from_file_location("report_tests", REPO / "tests" / "rl" / "test_intervals.py")
    report_tests = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report_tests)
    study_dir, _ = report_tests._study_dir(tmp_path / "study")
    assert main(["report", str(study_dir)]) == 0
    fig = drawn["profile.png"]
    assert "hand: performance profiles over paper_sim, test" in fig.suptitle
    assert fig.titles() == ["success", "success, all in view", "steps all in view", "SPL"]
    assert all(ax.get_xlabel().endswith("threshold (fraction)") for ax in fig.axes)
    assert fig.axes[0].get_ylabel() == "fraction of run-set scores > threshold"
    fig.assert_legends_outside()


def test_agents_training_figure(tmp_path, drawn, monkeypatch):
    from torch.utils.tensorboard import SummaryWriter
    runs = tmp_path / "runs"
    for name in ("ppo_shaped", "ppo_lagrangian"):
        (runs / name / "eval").mkdir(parents=True)
        np.savez(runs / name / "eval" / "evaluations.npz", timesteps=np.array([1000, 2000]),
                 results=np.zeros((2, 3)), ep_lengths=np.ones((2, 3)), successes=np.array([[0, 1, 0], [1, 1, 1]]))
    writer = SummaryWriter(str(runs / "ppo_lagrangian" / "tb" / "PPO_1"))
    for step in (1000, 2000):
        writer.add_scalar("lagrangian/lambda", step / 1000, step)
        writer.add_scalar("lagrangian/episode_cost", 3000 / step, step)
        writer.add_scalar("lagrangian/cost_limit", 1.0, step)
    writer.close()
    monkeypatch.setattr(sys, "argv", ["agents_figures.py", "--runs", str(runs), "--out", str(tmp_path / "a.png")])
    _load_script("agents_figures").main()
    fig = drawn["a.png"]
    assert "Training of the agents" in fig.suptitle and all(fig.titles()[:2])
    assert fig.axes[0].get_xlabel() == "env steps" and fig.axes[0].get_ylabel()
    fig.assert_legends_outside()
