"""How much the camera model adds to RNA on the random layout families.

    python scripts/camera_model_areas.py            # the 32-layout pools of both families

For FovNavRandom-v0 and FovNavRandom-v1 (their default layout settings), over the layouts of
their default 32-layout pool: the median and mean area (m^2) of the FOV-only RNA (the paper's
model) and of the camera-model RNA (where, in addition, some feature point is undetectable),
and the camera-model RNA's share of the workspace. Regions at the env's default resolution,
read from or written to the disk cache ($FOVGYM_CACHE).
"""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np
import shapely

from fovgym.envs.config import VARIANTS, base_config
from fovgym.envs.layout_source import RegionFn
from fovgym.geometry.detection import VisibilityModel
from fovgym.layouts import layout_scenario, pool_layout


def family_areas(env_id: str, layouts: int) -> dict:
    """Areas (m^2) of the FOV-only and the camera-model RNA over the first ``layouts`` pool layouts."""
    config = base_config(VARIANTS[env_id])
    settings = config.layout
    fov = RegionFn(config.rna.method, config.rna.resolution, True, VisibilityModel.FOV)
    camera = RegionFn(config.rna.method, config.rna.resolution, True, VisibilityModel.CAMERA)
    fov_area, camera_area = [], []
    for index in range(layouts):
        scenario = layout_scenario(settings, pool_layout(settings, index), f"pool-{index}")
        fov_area.append(fov(scenario).rna.area)
        camera_area.append(camera(scenario).rna.area)
    return {"env_id": env_id, "workspace": shapely.box(*settings.workspace).area,
            "fov": np.array(fov_area), "camera": np.array(camera_area)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=32, help="pool layouts per family (default 32)")
    args = parser.parse_args(argv)
    if args.layouts < 1:
        parser.error("--layouts: expected an integer >= 1")
    warnings.simplefilter("ignore")               # v0's out-of-date notice
    print("| family | layouts | FOV-only RNA m² (median / mean) | camera-model RNA m² (median / mean) "
          "| added m² (median) | camera-model share of the workspace (median) |")
    print("|---|---|---|---|---|---|")
    for env_id in ("fovgym/FovNavRandom-v0", "fovgym/FovNavRandom-v1"):
        a = family_areas(env_id, args.layouts)
        print(f"| {env_id} | {args.layouts} | {np.median(a['fov']):.2f} / {a['fov'].mean():.2f} "
              f"| {np.median(a['camera']):.2f} / {a['camera'].mean():.2f} | {np.median(a['camera'] - a['fov']):.2f} "
              f"| {np.median(a['camera']) / a['workspace']:.0%} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
