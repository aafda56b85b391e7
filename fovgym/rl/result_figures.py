"""Figures of an evaluation: trajectories over the RNA map and pixel margins over time.
Each policy keeps its colour in every figure (:func:`fovgym.figures.region_maps.policy_colour`)."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import gymnasium as gym
import numpy as np

from fovgym.geometry.detection import VisibilityModel
from fovgym.rl.episode import Episode
from fovgym.rl.summary import policy_cell

MARGIN_NAMES = ("left", "right", "top", "bottom")
MARGIN_STYLES = (dict(color="#0072B2", lw=3.6, ls="-"), dict(color="#E69F00", lw=2.4, ls=(0, (5, 2))),
                 dict(color="#009E73", lw=1.8, ls="-"), dict(color="#CC79A7", lw=1.4, ls=(0, (1, 1.5))))
"""Left, right, top, bottom margin curves: each thinner than the one before and drawn on top
of it, dashed or dotted, so curves that coincide (left and right often do) all stay visible."""


def seed_text(seeds: Sequence[int]) -> str:
    """``10000-10004`` for a run of consecutive seeds, else ``1, 5, 9``."""
    seeds = list(seeds)
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


def _name(label: str, names: Mapping[str, str] | None) -> str:
    return policy_cell(label, (names or {}).get(label))


def model_words(env: gym.Env) -> str:
    """What a figure of ``env``'s evaluation shows as RNA: ``"<env id>, camera-model RNA"``
    (v1, v2) or ``"<env id>, FOV-only RNA (the paper's model)"`` (v0)."""
    env_id = env.spec.id if env.spec is not None else type(env.unwrapped).variant.env_id
    camera = env.unwrapped.config.visibility.model is VisibilityModel.CAMERA
    region = "camera-model RNA" if camera else "FOV-only RNA (the paper's model)"
    return f"{env_id}, {region}"


def trajectory_figure(env: gym.Env, episodes: Sequence[Episode], path: Path, resolution: float = 0.05,
                      names: Mapping[str, str] | None = None) -> Path:
    """Every policy's trajectories (all seeds, one style per policy) over the region of the
    visibility model ``env`` measured them with: under the camera model (v1, v2) the env's
    own region filled and the paper's FOV-only RNA dashed; under v0's FOV model the exact
    RNA solid and the paper's analytic one dashed. The title names the env id and the region;
    ``names`` {label: display name} for the legend."""
    from fovgym.figures.region_maps import model_map, rna_map
    from fovgym.geometry.rna import analytic_rna, exact_rna
    scenario = env.unwrapped.scenario
    paths: dict[str, list[np.ndarray]] = {}
    for e in episodes:
        if len(e.trajectory):
            paths.setdefault(e.policy, []).append(e.trajectory)
    seeds = list(dict.fromkeys(e.seed for e in episodes))
    head = (f"{scenario.name}: trajectories of {len(paths)} policies, {len(seeds)} seed{'s' if len(seeds) != 1 else ''}"
            f" each (seeds {seed_text(seeds)})")
    legend = {label: _name(label, names) for label in paths}
    if env.unwrapped.config.visibility.model is VisibilityModel.CAMERA:
        title = f"{head},\nover the {model_words(env)} (filled) and the FOV-only RNA (dashed)"
        return model_map(scenario, env.unwrapped.region, exact_rna(scenario, resolution=resolution), path, title,
                         paths=paths, names=legend)
    title = f"{head},\nover the {model_words(env)}: exact (solid) and analytic (dashed)"
    return rna_map(scenario, exact_rna(scenario, resolution=resolution), analytic_rna(scenario), path, paths=paths,
                   title=title, regions=("rna",), names=legend)


LAYOUT_PANELS = 6
"""Random layouts in ``trajectories_random.png``."""


def layouts_trajectory_figure(env: gym.Env, episodes: Sequence[Episode], seeds: Sequence[int], path: Path,
                              names: Mapping[str, str] | None = None) -> Path:
    """Every policy's trajectory on random layouts, one small map each: the first
    :data:`LAYOUT_PANELS` seeds whose straight start-goal segment crosses RNA (the layouts
    where policies differ), then the other seeds in order if there are too few; the title
    and each panel say which kind each panel is."""
    from fovgym.figures.region_maps import layouts_figure
    from fovgym.layouts import crosses
    crossing, clear = [], []
    for seed in seeds:
        env.reset(seed=seed)                      # the seed's layout (start, goal, markers)
        sc, region = env.unwrapped.scenario, env.unwrapped.region
        meets = bool(crosses(region, np.array([sc.start[:2]]), np.array([sc.goal]))[0])
        (crossing if meets else clear).append((seed, sc, region, meets))
        if len(crossing) == LAYOUT_PANELS:
            break
    chosen = (crossing + clear)[:LAYOUT_PANELS]
    panels = [(sc, region, {e.policy: e.trajectory for e in episodes if e.seed == seed and len(e.trajectory)},
               f"seed {seed}: straight line {'crosses RNA' if meets else 'stays clear of RNA'}\n(layout {sc.name})")
              for seed, sc, region, meets in chosen]
    n_cross = sum(meets for *_, meets in chosen)
    kinds = [f"{n_cross} whose straight start-goal line crosses RNA"] if n_cross else []
    if len(chosen) > n_cross:
        kinds.append(f"{len(chosen) - n_cross} where it stays clear of RNA (too few crossing seeds)")
    labels = dict.fromkeys(label for _, _, paths, _ in panels for label in paths)
    return layouts_figure(panels, path, names={label: _name(label, names) for label in labels},
                          title=f"Trajectories on {len(chosen)} of the random layouts of seeds {seed_text(seeds)} "
                                f"({model_words(env)}):\n{' and '.join(kinds)}",
                          region_label=model_words(env).split(", ", 1)[1])


def margins_figure(episodes: Sequence[Episode], path: Path, width: int, height: int,
                   names: Mapping[str, str] | None = None) -> Path:
    """The four pixel margins over time of each policy's first episode, one panel per
    policy on shared axes (like the paper's Fig. 8(c, d)); ``names`` {label: display name}."""
    import matplotlib.pyplot as plt

    from fovgym.figures.region_maps import save_figure

    firsts: dict[str, Episode] = {}
    for e in episodes:
        firsts.setdefault(e.policy, e)
    n = max(len(firsts), 1)
    fig, axes = plt.subplots(n, 1, figsize=(8.2, 2.1 * n + 1.2), dpi=110, squeeze=False, sharex=True, sharey=True,
                             layout="constrained")
    size = max(width, height)
    low = min([float(np.nanmin(e.margins)) for e in firsts.values() if e.margins.size] + [0.0])
    high = max([float(np.nanmax(e.margins)) for e in firsts.values() if e.margins.size] + [0.0])
    for ax, (label, e) in zip(axes[:, 0], firsts.items()):
        for name, style in zip(MARGIN_NAMES, MARGIN_STYLES):
            ax.plot(e.times, e.margins[:, MARGIN_NAMES.index(name)], label=name, **style)
        ax.axhline(0.0, color="black", lw=0.8)
        outcome = "goal reached" if e.success else ("collided" if e.collision else "goal not reached")
        behind = f" ({e.behind_camera_steps} steps behind camera)" if e.behind_camera_steps else ""
        ax.set_title(f"{_name(label, names)}, seed {e.seed}: smallest {e.min_margin:.0f} px{behind}, "
                     f"{e.in_view_fraction:.0%} of steps all in view, {outcome}", fontsize=8.5)
        ax.set_ylabel("margin (px)")
        ax.grid(alpha=0.3)
        ax.tick_params(labelbottom=True, labelsize=8)
    ax0 = axes[0, 0]
    ax0.set_ylim(max(low, -size) - 20, min(high, size) + 20)
    ax0.set_xlim(left=0.0)
    axes[-1, 0].set_xlabel("time (s)")
    seeds = seed_text(list(dict.fromkeys(e.seed for e in firsts.values())))
    scenario = next(iter(firsts.values())).scenario if firsts else ""
    fig.suptitle(f"{scenario}: pixel margins over time, first seed of each policy ({seeds}); "
                 f"below 0 px a feature point is outside the image", fontsize=9)
    handles, texts = ax0.get_legend_handles_labels()
    fig.legend(handles, texts, loc="outside lower center", ncol=4, fontsize=8, frameon=False, title="margin",
               title_fontsize=8)
    return save_figure(fig, path)


def training_time_figure(runs: dict[str, Path], path: Path, title: str = "") -> Path:
    """Validation success and steps in view against wall-clock time since each run started,
    one line per run {label: run directory}.

    Reads each run's ``pick/pick.json`` (every checkpoint evaluated on the same validation
    seeds, :mod:`fovgym.rl.pick`) and the checkpoints' manifests (their write time); a run's
    start is when its ``config.yaml`` was written (the first thing training does).
    """
    import json

    import matplotlib.pyplot as plt

    from fovgym.figures.region_maps import save_figure
    from fovgym.rl.runs import CONFIG_FILE, manifest_path

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), dpi=110)
    episodes = set()
    for (label, run), colour in zip(runs.items(), ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")):
        run = Path(run)
        rows = json.loads((run / "pick" / "pick.json").read_text())["rows"]
        episodes.update(int(row["episodes"]) for row in rows if "episodes" in row)
        start = (run / CONFIG_FILE).stat().st_mtime
        points = []
        for row in rows:
            manifest = manifest_path(run, int(row["num_timesteps"]))
            written = json.loads(manifest.read_text())["time"]
            points.append(((written - start) / 60.0, row["success_rate"], row["in_view_fraction"]))
        points.sort()
        minutes, success, in_view = (np.array(c) for c in zip(*points))
        axes[0].plot(minutes, 100 * success, "o-", color=colour, ms=3, label=label)
        axes[1].plot(minutes, 100 * in_view, "o-", color=colour, ms=3, label=label)
    axes[0].set_ylabel("validation success (%)")
    axes[1].set_ylabel("validation steps with every point in view (%)")
    axes[0].set_title("episodes that reach the goal", fontsize=9)
    axes[1].set_title("steps with every feature point in the image (axis from 90%)", fontsize=9)
    for ax in axes:
        ax.set_xlabel("wall-clock time since the run started (min)")
        ax.grid(alpha=0.3)
    axes[1].set_ylim(90, 100.5)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    count = f"the same {episodes.pop()} validation episodes" if len(episodes) == 1 else "the validation episodes"
    fig.suptitle(title or f"Every checkpoint of each run on {count}, against wall-clock time since the run started",
                 fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return save_figure(fig, path)
