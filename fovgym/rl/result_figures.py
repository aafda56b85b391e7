"""Figures of an evaluation: trajectories over the RNA map and pixel margins over time.
Each policy keeps its colour in every figure (:func:`fovgym.region_maps.policy_colour`)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import gymnasium as gym
import numpy as np

from fovgym.rl.episode import Episode


MARGIN_NAMES = ("left", "right", "top", "bottom")


def trajectory_figure(scenario, episodes: Sequence[Episode], path: Path, resolution: float = 0.05) -> Path:
    """Every policy's trajectories (all seeds, one colour per policy) over the RNA map."""
    from fovgym.region_maps import rna_map
    from fovgym.rna import analytic_rna, exact_rna
    paths: dict[str, np.ndarray] = {}
    for label in dict.fromkeys(e.policy for e in episodes):
        parts = []
        for e in episodes:
            if e.policy == label and len(e.trajectory):
                parts.extend([e.trajectory, np.full((1, 2), np.nan)])   # NaN breaks the line
        if parts:
            paths[label] = np.vstack(parts)
    return rna_map(scenario, exact_rna(scenario, resolution=resolution), analytic_rna(scenario), path, paths=paths)


LAYOUT_PANELS = 6
"""Random layouts in ``trajectories_random.png``."""


def layouts_trajectory_figure(env: gym.Env, episodes: Sequence[Episode], seeds: Sequence[int], path: Path) -> Path:
    """Every policy's trajectory on random layouts, one small map each: the first
    :data:`LAYOUT_PANELS` seeds whose straight start-goal segment crosses RNA (the layouts
    where policies differ), then the other seeds in order if there are too few."""
    from fovgym.layouts import crosses
    from fovgym.region_maps import layouts_figure
    crossing, clear = [], []
    for seed in seeds:
        env.reset(seed=seed)                      # the seed's layout (start, goal, markers)
        sc, region = env.unwrapped.scenario, env.unwrapped.region
        meets = bool(crosses(region, np.array([sc.start[:2]]), np.array([sc.goal]))[0])
        (crossing if meets else clear).append((seed, sc, region))
        if len(crossing) == LAYOUT_PANELS:
            break
    chosen = (crossing + clear)[:LAYOUT_PANELS]
    panels = [(sc, region, {e.policy: e.trajectory for e in episodes if e.seed == seed and len(e.trajectory)})
              for seed, sc, region in chosen]
    names = ", ".join(str(seed) for seed, _, _ in chosen)
    return layouts_figure(panels, path, title=f"random layouts whose straight start-goal line crosses RNA "
                                                 f"(seeds {names}): trajectories")


def margins_figure(episodes: Sequence[Episode], path: Path, width: int, height: int, title: str = "") -> Path:
    """The four pixel margins over time, one panel per policy (like the paper's Fig. 8(c, d))."""
    import matplotlib.pyplot as plt

    from fovgym.region_maps import save_figure

    firsts = {}
    for e in episodes:
        firsts.setdefault(e.policy, e)
    n = max(len(firsts), 1)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.4 * n + 0.6), dpi=110, squeeze=False)
    for ax, (label, e) in zip(axes[:, 0], firsts.items()):
        for k, name in enumerate(MARGIN_NAMES):
            ax.plot(e.times, e.margins[:, k], lw=1.5, label=name)
        ax.axhline(0.0, color="black", lw=0.8)
        low = min(float(np.nanmin(e.margins)) if e.margins.size else 0.0, 0.0)
        ax.set_ylim(max(low, -max(width, height)) - 20, max(width, height) / 2 + 20)
        ax.set_ylabel("margin (px)")
        outcome = "reached the goal" if e.success else ("collided" if e.collision else "did not reach the goal")
        behind = f" ({e.behind_camera_steps} steps behind camera)" if e.behind_camera_steps else ""
        ax.set_title(f"{label} (seed {e.seed}): smallest {e.min_margin:.0f} px{behind}, "
                     f"{e.in_view_fraction:.0%} of steps all in view, {outcome}", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time (s)")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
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

    from fovgym.region_maps import save_figure
    from fovgym.rl.checkpoints import CHECKPOINTS, CONFIG_FILE

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), dpi=110)
    for (label, run), colour in zip(runs.items(), ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")):
        run = Path(run)
        rows = json.loads((run / "pick" / "pick.json").read_text())["rows"]
        start = (run / CONFIG_FILE).stat().st_mtime
        points = []
        for row in rows:
            manifest = run / CHECKPOINTS / f"step_{int(row['num_timesteps']):010d}.json"
            written = json.loads(manifest.read_text())["time"]
            points.append(((written - start) / 60.0, row["success_rate"], row["in_view_fraction"]))
        points.sort()
        minutes, success, in_view = (np.array(c) for c in zip(*points))
        axes[0].plot(minutes, 100 * success, "o-", color=colour, ms=3, label=label)
        axes[1].plot(minutes, 100 * in_view, "o-", color=colour, ms=3, label=label)
    axes[0].set_ylabel("validation success (%)")
    axes[1].set_ylabel("validation steps with every point in view (%)")
    for ax in axes:
        ax.set_xlabel("wall-clock time since the run started (min)")
        ax.grid(alpha=0.3)
    axes[1].set_ylim(90, 100.5)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return save_figure(fig, path)
