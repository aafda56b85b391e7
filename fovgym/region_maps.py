"""Figures: top-view RNA maps (like the paper's Fig. 8(a)). matplotlib, Agg backend."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import zlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402

from fovgym.atomic_files import atomic_write  # noqa: E402
from fovgym.rna.region import RNARegion  # noqa: E402
from fovgym.scenario import Scenario  # noqa: E402

REGION_STYLE = {
    "rnh": dict(color="tab:blue", label="RNH"),
    "rnv": dict(color="tab:orange", label="RNV"),
    "rna": dict(color="black", label="RNA"),
}


KNOWN_COLOURS = {"straight": "tab:gray", "straight line": "tab:gray", "rna_planner": "magenta",
                 "ppo:ppo_random": "tab:purple", "ppo:ppo_random_no_rna": "tab:brown"}
"""Colours of the policies every figure shows."""
PATH_COLOURS = ("tab:cyan", "tab:olive", "tab:orange", "tab:green", "tab:red", "tab:blue", "gold", "teal",
                "navy", "tab:pink")
"""Colours of other policies (none of them a known one's), picked by a hash of the label."""


def policy_colour(label: str, taken: "set[str] | frozenset[str]" = frozenset()) -> str:
    """The colour of policy ``label`` in every figure (fixed per name, not per position):
    known names have their own; others a hashed one from PATH_COLOURS, moved on to the next
    when a figure already uses it (``taken``)."""
    if label in KNOWN_COLOURS:
        return KNOWN_COLOURS[label]
    start = zlib.crc32(label.encode()) % len(PATH_COLOURS)
    for k in range(len(PATH_COLOURS)):
        colour = PATH_COLOURS[(start + k) % len(PATH_COLOURS)]
        if colour not in taken:
            return colour
    return PATH_COLOURS[start]


def _colours(labels) -> dict[str, str]:
    """One distinct colour per label of a figure (known ones first, so they keep theirs)."""
    out: dict[str, str] = {}
    for label in sorted(labels, key=lambda name: name not in KNOWN_COLOURS):
        out[label] = policy_colour(label, set(out.values()))
    return out


def view_limits(scenario: Scenario, pad: float = 0.2) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax), m: the workspace grown to show every marker (markers often
    stand just outside it) with ``pad`` around them."""
    xmin, ymin, xmax, ymax = scenario.workspace
    for marker in scenario.markers:
        c = marker.corners()
        xmin, ymin = min(xmin, c[:, 0].min() - pad), min(ymin, c[:, 1].min() - pad)
        xmax, ymax = max(xmax, c[:, 0].max() + pad), max(ymax, c[:, 1].max() + pad)
    return xmin, ymin, xmax, ymax


def _frame(ax, scenario: Scenario) -> None:
    """Axis limits (workspace and markers), equal aspect, the workspace drawn as a thin box."""
    xmin, ymin, xmax, ymax = view_limits(scenario)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    wx0, wy0, wx1, wy1 = scenario.workspace
    ax.plot([wx0, wx1, wx1, wx0, wx0], [wy0, wy0, wy1, wy1, wy0], color="0.3", lw=0.8, ls=":")


def _rings(geom: shapely.Geometry):
    for poly in shapely.get_parts(geom):
        if isinstance(poly, shapely.Polygon) and not poly.is_empty:
            yield np.asarray(poly.exterior.coords)
            for hole in poly.interiors:
                yield np.asarray(hole.coords)


def draw_scene(ax, scenario: Scenario) -> None:
    """Markers (top view, thick blue segments with their feature points), start, goal."""
    for k, marker in enumerate(scenario.markers):
        corners = marker.corners()
        ax.plot(corners[[0, 1, 2, 3, 0], 0], corners[[0, 1, 2, 3, 0], 1], color="navy", lw=3,
                solid_capstyle="butt", label="markers" if k == 0 else None)
    pts = scenario.feature_points()
    ax.plot(pts[:, 0], pts[:, 1], "o", color="red", ms=3, label="feature points")
    for obstacle in scenario.obstacles:
        fp = obstacle.footprint()
        ax.fill(fp[:, 0], fp[:, 1], color="0.4", alpha=0.8)
    ax.plot(*scenario.start[:2], marker="*", color="green", ms=14, ls="", label="start")
    ax.plot(*scenario.goal, marker="*", color="crimson", ms=14, ls="", label="goal")


def rna_map(scenario: Scenario, exact: RNARegion, analytic: RNARegion | None, path: Path,
            paths: dict[str, np.ndarray] | None = None) -> Path:
    """Write the top-view map: margin field (colour), exact regions (filled), analytic
    outlines (dashed), markers, start, goal and optional trajectories {label: (K, 2)}."""
    fig, ax = plt.subplots(figsize=(7.5, 8.0), dpi=110)
    if exact.margin_grid is not None:
        xs, ys, value = exact.margin_grid
        limit = max(float(np.abs(value).max()), 1.0)
        mesh = ax.pcolormesh(xs, ys, value, cmap="RdYlGn", shading="auto",
                             norm=TwoSlopeNorm(vcenter=0.0, vmin=-limit, vmax=limit))
        fig.colorbar(mesh, ax=ax, shrink=0.7, label="best-view smallest margin (px)")
    for name in ("rnh", "rnv", "rna"):
        style = REGION_STYLE[name]
        for k, ring in enumerate(_rings(getattr(exact, name))):
            ax.plot(ring[:, 0], ring[:, 1], color=style["color"], lw=1.8,
                    label=f"exact {style['label']}" if k == 0 else None)
        if analytic is not None:
            for k, ring in enumerate(_rings(getattr(analytic, name))):
                ax.plot(ring[:, 0], ring[:, 1], color=style["color"], lw=1.3, ls="--",
                        label=f"analytic {style['label']}" if k == 0 else None)
    colours = _colours(paths or {})
    for label, xy in (paths or {}).items():
        ax.plot(xy[:, 0], xy[:, 1], lw=2, color=colours[label], label=label)
    draw_scene(ax, scenario)
    _frame(ax, scenario)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{scenario.name}: RNA on the plane z = {scenario.camera.mount_height:g} m")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=4, fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)


def layouts_figure(panels: Sequence[tuple[Scenario, RNARegion, Mapping[str, np.ndarray]]], path: Path,
                   title: str = "", columns: int = 3) -> Path:
    """Small multiples, one panel per layout: its RNA (grey), markers, start, goal and each
    policy's trajectory {label: (K, 2) world xy, m}, one colour per label across panels."""
    if not panels:
        raise ValueError("panels: expected at least one (scenario, region, paths) panel")
    labels = list(dict.fromkeys(label for _, _, paths in panels for label in paths))
    colours = _colours(labels)
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.6 * columns, 3.6 * rows + 0.8), dpi=100, squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax, (scenario, region, paths) in zip(axes.flat, panels):
        for ring in _rings(region.rna):
            ax.fill(ring[:, 0], ring[:, 1], color="0.75", lw=0)
        draw_scene(ax, scenario)
        for label, xy in paths.items():
            ax.plot(xy[:, 0], xy[:, 1], lw=1.6, color=colours[label])
        _frame(ax, scenario)
        ax.set_title(scenario.name, fontsize=8)
        ax.tick_params(labelsize=7)
    handles = [plt.Line2D([], [], color=colours[label], lw=2) for label in labels]
    handles += [plt.Rectangle((0, 0), 1, 1, color="0.75"),
                plt.Line2D([], [], marker="*", color="green", ms=10, ls=""),
                plt.Line2D([], [], marker="*", color="crimson", ms=10, ls="")]
    fig.legend(handles, labels + ["RNA", "start", "goal"], loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save_figure(fig, path)


def save_figure(fig, path: Path) -> Path:
    """Save ``fig`` to ``path`` as PNG (atomically: never half-written) and close it."""
    try:
        return atomic_write(path, lambda fh: fig.savefig(fh, format="png"))
    finally:
        plt.close(fig)
