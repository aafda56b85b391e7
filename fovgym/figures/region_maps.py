"""Figures: top-view RNA maps (like the paper's Fig. 8(a)). matplotlib, Agg backend."""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402

from fovgym.core.atomic_files import atomic_write  # noqa: E402
from fovgym.geometry.rna.region import RNARegion  # noqa: E402
from fovgym.geometry.scenario import Scenario  # noqa: E402

REGION_STYLE = {
    "rnh": dict(color="tab:blue", label="RNH"),
    "rnv": dict(color="tab:orange", label="RNV"),
    "rna": dict(color="black", label="RNA"),
}

FIELD_CMAP = "RdBu"
"""Colour map of the best-view margin field: red where no view keeps every point (negative
margin), blue where one does, white at 0; drawn pale so that what lies on it stands out."""
FIELD_ALPHA = 0.55
PLATE_STYLE = dict(color="navy", lw=3, solid_capstyle="butt")
BOX_STYLE = dict(color="#4A6FA5", alpha=0.9)
WORKSPACE_STYLE = dict(color="0.3", lw=0.8, ls=":")
"""The workspace edge: the robot must stay inside it."""
START_STYLE = dict(marker="o", mfc="#3CB371", mec="black", mew=1.4, ms=10, ls="")
GOAL_STYLE = dict(marker="*", mfc="gold", mec="black", mew=1.0, ms=17, ls="")
POINT_STYLE = dict(marker="o", mfc="yellow", mec="black", mew=0.6, ms=4.5, ls="")
"""Start, goal and feature points: filled shapes with black edges, visible on the pale
field, on the grey RNA and on the navy markers alike."""

KNOWN_COLOURS = {"straight": "0.35", "straight line": "0.35", "rna_planner": "#009E73",
                 "ppo_random": "#0072B2", "ppo_random_no_rna": "#D55E00", "shielded:ppo_random": "#56B4E9"}
"""Colours of the policies every figure shows (the planners and the shipped policies)."""
PATH_COLOURS = ("#CC79A7", "#E69F00", "black", "tab:olive", "tab:purple", "teal", "navy", "tab:brown",
                "tab:pink", "tab:cyan")
"""Colours of other policies (none of them a known one's), picked by a hash of the label."""
SAME_PATH_M = 0.01
"""Two trajectories closer than this at every step are drawn as identical, m."""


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


def path_styles(labels: Sequence[str]) -> dict[str, dict]:
    """Line styles of overlapping paths, in drawing order: each one thinner than the one
    drawn before it and on top of it, so a path hidden under another still shows as its
    border; shielded policies dashed. ``matplotlib`` keyword arguments per label."""
    colours = _colours(labels)
    widths = np.linspace(4.2, 1.4, max(len(labels), 2))
    return {label: dict(color=colours[label], lw=float(widths[k]), zorder=3 + 0.01 * k, solid_capstyle="round",
                        ls=(0, (4, 2)) if label.startswith("shielded:") else "-")
            for k, label in enumerate(labels)}


def same_paths(paths: Mapping[str, Sequence[np.ndarray]]) -> dict[str, str]:
    """{label: the earlier label whose trajectories it repeats}: every trajectory of the two
    has the same length and lies within SAME_PATH_M of the other's at every step."""
    def same(a: Sequence[np.ndarray], b: Sequence[np.ndarray]) -> bool:
        return len(a) == len(b) > 0 and all(
            x.shape == y.shape and float(np.max(np.hypot(*(x - y).T), initial=0.0)) < SAME_PATH_M for x, y in zip(a, b))
    labels = list(paths)
    out: dict[str, str] = {}
    for k, label in enumerate(labels):
        for earlier in labels[:k]:
            if earlier not in out and same(paths[label], paths[earlier]):
                out[label] = earlier
                break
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


def _frame(ax, scenario: Scenario, fontsize: float | None = None) -> None:
    """Axis limits (workspace and markers), equal aspect, the workspace drawn as a thin box,
    axis labels with units."""
    xmin, ymin, xmax, ymax = view_limits(scenario)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    wx0, wy0, wx1, wy1 = scenario.workspace
    ax.plot([wx0, wx1, wx1, wx0, wx0], [wy0, wy0, wy1, wy1, wy0], **WORKSPACE_STYLE, label="workspace edge")
    ax.set_xlabel("x (m)", fontsize=fontsize)
    ax.set_ylabel("y (m)", fontsize=fontsize)


def _rings(geom: shapely.Geometry):
    for poly in shapely.get_parts(geom):
        if isinstance(poly, shapely.Polygon) and not poly.is_empty:
            yield np.asarray(poly.exterior.coords)
            for hole in poly.interiors:
                yield np.asarray(hole.coords)


def draw_scene(ax, scenario: Scenario) -> None:
    """Markers (top view, thick navy segments with their feature points), obstacles, start
    and goal (:data:`START_STYLE`, :data:`GOAL_STYLE`), on top of everything else."""
    for k, marker in enumerate(scenario.markers):
        corners = marker.corners()
        ax.plot(corners[[0, 1, 2, 3, 0], 0], corners[[0, 1, 2, 3, 0], 1], **PLATE_STYLE, zorder=5,
                label="marker plates (top view)" if k == 0 else None)
    pts = scenario.feature_points()
    ax.plot(pts[:, 0], pts[:, 1], **POINT_STYLE, zorder=6, label="feature points")
    for k, obstacle in enumerate(scenario.obstacles):
        fp = obstacle.footprint()
        ax.fill(fp[:, 0], fp[:, 1], **BOX_STYLE, zorder=4, label="obstacle boxes" if k == 0 else None)
    ax.plot(*scenario.start[:2], **START_STYLE, zorder=7, label="start")
    ax.plot(*scenario.goal, **GOAL_STYLE, zorder=7, label="goal")


def _draw_paths(ax, paths: Mapping[str, Sequence[np.ndarray]], styles: Mapping[str, dict],
                names: Mapping[str, str]) -> dict[str, str]:
    """Each label's trajectories in its style, the legend entry once; returns same_paths."""
    repeats = same_paths(paths)
    for label, parts in paths.items():
        name = names.get(label, label)
        if label in repeats:
            name += f" (same path as {names.get(repeats[label], repeats[label])})"
        for k, xy in enumerate(parts):
            ax.plot(xy[:, 0], xy[:, 1], **styles[label], label=name if k == 0 else None)
    return repeats


def rna_map(scenario: Scenario, exact: RNARegion, analytic: RNARegion | None, path: Path,
            paths: Mapping[str, Sequence[np.ndarray]] | None = None, title: str | None = None,
            regions: Sequence[str] = ("rnh", "rnv", "rna"), names: Mapping[str, str] | None = None) -> Path:
    """Write the top-view map: margin field (colour), exact regions (solid), analytic
    outlines (dashed), markers, start, goal and optional trajectories {label: [(K, 2) world
    xy, m, ...]} in :func:`path_styles` (legend text ``names[label]``, default the label)."""
    paths = dict(paths or {})
    fig, ax = plt.subplots(figsize=(7.5, 8.4), dpi=110)
    if exact.margin_grid is not None:
        xs, ys, value = exact.margin_grid
        limit = max(float(np.abs(value).max()), 1.0)
        mesh = ax.pcolormesh(xs, ys, value, cmap=FIELD_CMAP, shading="auto", alpha=FIELD_ALPHA, zorder=0,
                             norm=TwoSlopeNorm(vcenter=0.0, vmin=-limit, vmax=limit))
        fig.colorbar(mesh, ax=ax, shrink=0.7, label="best-view smallest margin (px; < 0: a point out of view)")
    for name in regions:
        style = REGION_STYLE[name]
        for k, ring in enumerate(_rings(getattr(exact, name))):
            ax.plot(ring[:, 0], ring[:, 1], color=style["color"], lw=1.8, zorder=2,
                    label=f"exact {style['label']}" if k == 0 else None)
        if analytic is not None:
            for k, ring in enumerate(_rings(getattr(analytic, name))):
                ax.plot(ring[:, 0], ring[:, 1], color=style["color"], lw=1.3, ls="--", zorder=2,
                        label=f"analytic {style['label']}" if k == 0 else None)
    _draw_paths(ax, paths, path_styles(list(paths)), names or {})
    draw_scene(ax, scenario)
    _frame(ax, scenario)
    kinds = " and ".join(style["label"] for style in (REGION_STYLE[n] for n in regions))
    ax.set_title(title or f"{scenario.name}: exact (solid) and analytic (dashed) {kinds}\n"
                          f"on the plane z = {scenario.camera.mount_height:g} m (optical centre height)", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)


MODEL_RNA_STYLE = dict(facecolor="0.72", edgecolor="black", lw=1.2, alpha=0.85)
"""The region of the env's visibility model on a trajectory map (the camera model's for v1 and v2)."""


def model_map(scenario: Scenario, region: RNARegion, fov: RNARegion, path: Path, title: str,
              paths: Mapping[str, Sequence[np.ndarray]] | None = None, names: Mapping[str, str] | None = None,
              region_label: str = "camera-model RNA (the env's)") -> Path:
    """Top view of the region an env measures with (``region``, filled), the FOV-only RNA of
    the paper's model outlined dashed for comparison (``fov``), markers, obstacles, the
    workspace edge, start, goal and optional trajectories {label: [(K, 2) world xy, m]}."""
    paths = dict(paths or {})
    fig, ax = plt.subplots(figsize=(7.5, 8.4), dpi=110)
    _fill(ax, region.rna, MODEL_RNA_STYLE, region_label, zorder=1)
    for k, ring in enumerate(_rings(fov.rna)):
        ax.plot(ring[:, 0], ring[:, 1], color="#B22222", lw=1.3, ls="--", zorder=2,
                label="FOV-only RNA (the paper's model)" if k == 0 else None)
    _draw_paths(ax, paths, path_styles(list(paths)), names or {})
    draw_scene(ax, scenario)
    _frame(ax, scenario)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)


HIDDEN_STYLE = dict(facecolor="0.78", edgecolor="0.45", hatch="////", lw=0.6, alpha=0.8)
"""The camera model's hidden region: where some feature point is undetectable."""
FOV_RNA_STYLE = dict(facecolor="#E8A0A0", edgecolor="#B22222", lw=1.4, alpha=0.9)
"""The paper's (FOV-only) RNA drawn over it."""


def _fill(ax, geom: shapely.Geometry, style: Mapping, label: str, zorder: float) -> None:
    """Fill every polygon of ``geom`` (holes left open) with one legend entry."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    first = True
    for poly in shapely.get_parts(geom):
        if not isinstance(poly, shapely.Polygon) or poly.is_empty:
            continue
        rings = [np.asarray(poly.exterior.coords)] + [np.asarray(h.coords) for h in poly.interiors]
        verts = np.concatenate(rings)
        codes = np.concatenate([[MplPath.MOVETO] + [MplPath.LINETO] * (len(r) - 2) + [MplPath.CLOSEPOLY]
                                for r in rings])
        ax.add_patch(PathPatch(MplPath(verts, codes), zorder=zorder, label=label if first else None, **style))
        first = False


def camera_model_map(scenario: Scenario, fov: RNARegion, camera: RNARegion, path: Path,
                     paths: Mapping[str, Sequence[np.ndarray]] | None = None,
                     names: Mapping[str, str] | None = None) -> Path:
    """Top view of the camera model's RNA (FovNav-v1): the FOV-only RNA (the paper's model)
    and the positions from which some feature point is undetectable (behind its plate,
    beyond the view angle, too small, or in the shadow of a box or plate), with the markers,
    obstacles, start, goal and optional paths {label: [(K, 2) world xy, m, ...]}."""
    paths = dict(paths or {})
    fig, ax = plt.subplots(figsize=(7.5, 8.4), dpi=110)
    angle = np.degrees(scenario.detection.max_view_angle)
    _fill(ax, camera.hidden, HIDDEN_STYLE, f"some point undetectable (behind a plate, > {angle:.0f} deg "
                                           "off its normal, or in a shadow)", zorder=1)
    _fill(ax, fov.rna, FOV_RNA_STYLE, "RNA of the paper's model (no pan/tilt keeps every point in the image)",
          zorder=1.5)
    for ring in _rings(camera.rna):
        ax.plot(ring[:, 0], ring[:, 1], color="black", lw=1.2, zorder=2)
    ax.plot([], [], color="black", lw=1.2, label="camera-model RNA (their union)")
    _draw_paths(ax, paths, path_styles(list(paths)), names or {})
    draw_scene(ax, scenario)
    _frame(ax, scenario)
    ax.set_title(f"{scenario.name}: RNA under the camera model (FovNav-v1, v2) on the plane z = "
                 f"{scenario.camera.mount_height:g} m\nFOV-only RNA {fov.rna.area:.2f} m², camera-model RNA "
                 f"{camera.rna.area:.2f} m² (workspace {shapely.box(*scenario.workspace).area:.0f} m²)", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)


def layouts_figure(panels: Sequence[tuple[Scenario, RNARegion, Mapping[str, np.ndarray], str]], path: Path,
                   title: str = "", columns: int = 3, names: Mapping[str, str] | None = None,
                   region_label: str = "RNA") -> Path:
    """Small multiples, one panel per layout: its RNA (grey, ``region_label`` in the legend),
    obstacle boxes, marker plates, the workspace edge, start, goal and each policy's
    trajectory {label: (K, 2) world xy, m} in :func:`path_styles` (the same style per label
    across panels), under the panel's own title (its seed). A panel where two policies drove
    the same path says so."""
    if not panels:
        raise ValueError("panels: expected at least one (scenario, region, paths, title) panel")
    names = names or {}
    labels = list(dict.fromkeys(label for _, _, paths, _ in panels for label in paths))
    styles = path_styles(labels)
    rows = -(-len(panels) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.9 * columns, 4.1 * rows + 1.2), dpi=100, squeeze=False,
                             layout="constrained")
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax, (scenario, region, paths, subtitle) in zip(axes.flat, panels):
        for ring in _rings(region.rna):
            ax.fill(ring[:, 0], ring[:, 1], color="0.78", lw=0, zorder=1)
        repeats = same_paths({label: [xy] for label, xy in paths.items()})
        for label, xy in paths.items():
            ax.plot(xy[:, 0], xy[:, 1], **styles[label])
        draw_scene(ax, scenario)
        _frame(ax, scenario, fontsize=8)
        ax.set_title(subtitle, fontsize=8)
        ax.tick_params(labelsize=7)
        if repeats:
            ax.text(0.02, 0.02, "\n".join(f"same path: {a} = {b}" for a, b in repeats.items()),
                    transform=ax.transAxes, fontsize=6, va="bottom",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.6", alpha=0.85), zorder=8)
    handles = [plt.Line2D([], [], **{k: v for k, v in styles[label].items() if k != "zorder"}) for label in labels]
    handles += [plt.Rectangle((0, 0), 1, 1, color="0.78"), plt.Rectangle((0, 0), 1, 1, **BOX_STYLE),
                plt.Line2D([], [], **PLATE_STYLE), plt.Line2D([], [], **WORKSPACE_STYLE),
                plt.Line2D([], [], **START_STYLE), plt.Line2D([], [], **GOAL_STYLE), plt.Line2D([], [], **POINT_STYLE)]
    texts = [names.get(label, label) for label in labels] + [region_label, "obstacle boxes", "marker plates",
                                                             "workspace edge", "start", "goal", "feature points"]
    fig.legend(handles, texts, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)


def save_figure(fig, path: Path) -> Path:
    """Save ``fig`` to ``path`` as PNG (atomically: never half-written) and close it."""
    try:
        return atomic_write(path, lambda fh: fig.savefig(fh, format="png"))
    finally:
        plt.close(fig)
