"""Training curves of the agents of docs/agents.md from their run directories:
validation success over steps (eval/evaluations.npz) for every run, and PPO-Lagrangian's
multiplier and measured episode cost against its limit (TensorBoard lagrangian/*).

    python scripts/agents_figures.py --runs /work/runs-agents --out docs/agents_training.png
"""

from __future__ import annotations

import argparse
import glob
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fovgym.figures.region_maps import policy_colour, save_figure  # noqa: E402
from fovgym.rl.checkpoints import read_eval_log  # noqa: E402


def _scalars(run: Path, tag: str) -> tuple[np.ndarray, np.ndarray]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    files = sorted(glob.glob(str(run / "tb" / "*" / "events*")))
    steps, values = [], []
    for f in files:
        ea = EventAccumulator(f)
        ea.Reload()
        if tag in ea.Tags()["scalars"]:
            for e in ea.Scalars(tag):
                steps.append(e.step)
                values.append(e.value)
    return np.array(steps), np.array(values)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=Path, required=True, help="folder of run directories")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--lagrangian", default="ppo_lagrangian", help="run name of the PPO-Lagrangian run")
    args = p.parse_args()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5.2))
    for run in sorted(d for d in args.runs.iterdir() if (d / "eval" / "evaluations.npz").is_file()):
        ev = read_eval_log(run / "eval" / "evaluations.npz")
        if ev is None or "successes" not in ev:
            continue
        ax1.plot(ev["timesteps"], np.mean(ev["successes"], axis=1), marker="o", ms=3, label=run.name,
                 color=policy_colour(run.name))
    ax1.set_xlabel("env steps")
    ax1.set_ylabel("validation success (20 episodes, PyBullet)")
    ax1.set_ylim(-0.02, 1.02)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    ax1.set_title("validation success during training (seeds 20000-20019)", fontsize=10)
    lag = args.runs / args.lagrangian
    s, lam = _scalars(lag, "lagrangian/lambda")
    s2, cost = _scalars(lag, "lagrangian/episode_cost")
    _, limit = _scalars(lag, "lagrangian/cost_limit")
    if len(s):
        ax2.plot(s2, cost, color="tab:red", lw=1, label="episode cost J_c (steps out of view)")
        if len(limit):
            ax2.axhline(limit[-1], color="tab:red", ls="--", lw=1, label=f"cost limit {limit[-1]:g}")
        ax2.set_ylabel("episode cost")
        ax2.set_xlabel("env steps")
        tw = ax2.twinx()
        tw.plot(s, lam, color="tab:blue", lw=1.5, label="lambda")
        tw.set_ylabel("Lagrange multiplier", color="tab:blue")
        h1, l1 = ax2.get_legend_handles_labels()
        h2, l2 = tw.get_legend_handles_labels()
        ax2.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3,
                   frameon=False)
        ax2.set_title(f"PPO-Lagrangian ({lag.name}): multiplier and cost", fontsize=10)
        ax2.grid(alpha=0.3)
    fig.suptitle("Training of the agents of docs/agents.md: validation success of every run (left) and "
                 "PPO-Lagrangian's multiplier and episode cost (right)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
