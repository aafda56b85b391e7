"""A picture of the FovNavRandom-v2 family: 16 sampled layouts (their camera-model RNA, boxes,
walls, pillars, plates, start and goal) and the family's spread over more samples.

    python scripts/v2_family_figure.py --out docs/layouts_v2.png --json docs/layouts_v2.json

The layouts are the env's own: ``gym.make("fovgym/FovNavRandom-v2", config={"layout":
{"pool_size": null}})`` reset with seeds 0, 1, ... (fresh layouts, as a user's env draws them).
Each panel's title gives its camera (h_fov, image size, mount height) and counts. The JSON
holds the spread over ``--samples`` layouts (cameras, markers, points, obstacles, RNA area).
"""

from __future__ import annotations

import argparse
import statistics
from collections import Counter
from pathlib import Path

import gymnasium as gym

import fovgym  # noqa: F401  (registers the ids)
from fovgym.core.atomic_files import write_json_atomic
from fovgym.figures.region_maps import layouts_figure


def sample(samples: int) -> list[tuple]:
    """(seed, scenario, region) of the first ``samples`` seeds' layouts."""
    env = gym.make("fovgym/FovNavRandom-v2", config={"layout": {"pool_size": None}})
    out = []
    try:
        for seed in range(samples):
            env.reset(seed=seed)
            out.append((seed, env.unwrapped.scenario, env.unwrapped.region))
    finally:
        env.close()
    return out


def spread(layouts: list[tuple]) -> dict:
    """The family's spread over the sampled layouts."""
    cams = [sc.camera for _, sc, _ in layouts]
    kinds = Counter()
    for _, sc, _ in layouts:
        for o in sc.obstacles:
            low, big = min(o.size), max(o.size)
            kinds["wall part" if low <= 0.11 else "pillar" if big <= 0.31 and o.height >= 1.0 else "box"] += 1
    return {
        "samples": len(layouts),
        "h_fov_rad": [round(min(c.h_fov for c in cams), 3), round(max(c.h_fov for c in cams), 3)],
        "distinct_h_fov": len({round(c.h_fov, 6) for c in cams}),
        "image_sizes": sorted(Counter(f"{c.width}x{c.height}" for c in cams).items()),
        "mount_height_m": [round(min(c.mount_height for c in cams), 3), round(max(c.mount_height for c in cams), 3)],
        "markers": sorted(Counter(len(sc.markers) for _, sc, _ in layouts).items()),
        "points_per_marker": sorted(Counter(int(m.points) for _, sc, _ in layouts for m in sc.markers).items()),
        "boxes_per_layout": sorted(Counter(len(sc.obstacles) for _, sc, _ in layouts).items()),
        "obstacle_parts": dict(kinds),
        "rna_area_m2_median": round(statistics.median(r.rna.area for _, _, r in layouts), 2),
        "rna_area_m2_max": round(max(r.rna.area for _, _, r in layouts), 2),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=64, help="layouts for the spread (the figure shows the first 16)")
    p.add_argument("--out", type=Path, default=Path("docs/layouts_v2.png"))
    p.add_argument("--json", type=Path, default=Path("docs/layouts_v2.json"))
    args = p.parse_args()
    layouts = sample(max(args.samples, 16))
    panels = []
    for seed, sc, region in layouts[:16]:
        c = sc.camera
        panels.append((sc, region, {}, f"seed {seed}: h_fov {c.h_fov:.2f} rad, {c.width}x{c.height} px,\n"
                                       f"mount {c.mount_height:.2f} m, {len(sc.markers)} markers, "
                                       f"{len(sc.obstacles)} boxes"))
    layouts_figure(panels, args.out, columns=4, region_label="camera-model RNA",
                   title="FovNavRandom-v2: 16 sampled layouts (seeds 0-15, fresh layouts) with their camera-model "
                         "RNA; a wall is two thin boxes in line")
    write_json_atomic(args.json, {"command": "python scripts/v2_family_figure.py", **spread(layouts)})
    print(f"wrote {args.out} and {args.json}")
    print({k: v for k, v in spread(layouts).items()})


if __name__ == "__main__":
    main()
