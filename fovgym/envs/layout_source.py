"""Where an env's layouts come from: one scenario, or a random layout each reset.

A :class:`LayoutSource` gives the workspace and camera that fix the observation space and,
per reset, the layout (scenario and RNA region) of the episode. ``fovgym/FovNav-v0`` and
``FovNavPanTilt-v0`` use :class:`FixedLayout` (``scenario="random"`` switches them to
:class:`RandomLayouts`), ``fovgym/FovNavRandom-v0`` uses :class:`RandomLayouts`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from fovgym.core.angles import wrap_angle
from fovgym.core.progress import task
from fovgym.envs.config import FovNavConfig, RegionMethod, ResetConfig
from fovgym.geometry.detection import VisibilityModel
from fovgym.geometry.rna import RNARegion, analytic_rna, conservative_rna, exact_rna
from fovgym.geometry.rna.hidden import detectability_grid
from fovgym.geometry.scenario import CameraConfig, Scenario, load_scenario, warn_if_infeasible
from fovgym.layouts import random_scenario

RANDOM = "random"
"""The ``scenario`` argument that asks for random layouts."""
START_TRIES = 20
"""Start draws tried before the scenario's own start is used."""


def load_fixed_scenario(scenario: "str | Mapping | Scenario", model: VisibilityModel) -> Scenario:
    """An env's one scenario, loaded with :func:`fovgym.load_scenario`; under the camera
    model its start and goal are also checked for undetectable points (a warning, see
    :func:`fovgym.geometry.scenario.warn_if_infeasible`)."""
    if model is VisibilityModel.FOV:
        return load_scenario(scenario)
    loaded = load_scenario(scenario, warn_infeasible=False)
    warn_if_infeasible(loaded, model)
    return loaded


def draw_start(rng: np.random.Generator, scenario: Scenario, noise: ResetConfig,
               workspace: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """The episode's start (x m, y m, yaw rad): the scenario's start plus uniform noise, inside
    the workspace and outside every obstacle (after START_TRIES misses: the start itself).
    Draws from ``rng`` in a fixed order (xy, then yaw, per try), so the PyBullet env and the
    batched env start sub-env i alike."""
    x0, y0, yaw0 = scenario.start
    xmin, ymin, xmax, ymax = workspace
    for _ in range(START_TRIES):
        dx, dy = rng.uniform(-noise.start_xy_noise, noise.start_xy_noise, size=2)
        dyaw = rng.uniform(-noise.start_yaw_noise, noise.start_yaw_noise)
        x, y = x0 + float(dx), y0 + float(dy)
        if xmin <= x <= xmax and ymin <= y <= ymax and not any(o.contains((x, y)) for o in scenario.obstacles):
            return x, y, float(wrap_angle(yaw0 + float(dyaw)))
    return x0, y0, yaw0


@dataclass(frozen=True)
class RegionFn:
    """Scenario -> RNARegion by config; hashable by value, so the layout pool caches by it."""

    method: RegionMethod
    resolution: float
    use_cache: bool = True
    model: VisibilityModel = VisibilityModel.FOV

    def __call__(self, scenario: Scenario) -> RNARegion:
        return REGION_BUILDERS[self.method](scenario, self.resolution, self.use_cache, self.model)

    @classmethod
    def of(cls, config: FovNavConfig, use_cache: bool = True) -> "RegionFn":
        """The region an env with ``config`` uses (its method, resolution and visibility model)."""
        return cls(config.rna.method, config.rna.resolution, use_cache, config.visibility.model)


REGION_BUILDERS: dict[RegionMethod, Callable[[Scenario, float, bool, VisibilityModel], RNARegion]] = {
    RegionMethod.EXACT: lambda sc, resolution, use_cache, model: exact_rna(sc, resolution=resolution,
                                                                           use_cache=use_cache, model=model),
    RegionMethod.ANALYTIC: lambda sc, resolution, use_cache, model: analytic_rna(sc, model=model),
    RegionMethod.CONSERVATIVE: lambda sc, resolution, use_cache, model: conservative_rna(sc, model=model),
}
"""How each ``rna.method`` builds the region (resolution and caching apply to the exact one;
the visibility model to all three)."""


class LayoutSource:
    """Base: the layout part of an env."""

    random = False
    """True when each reset draws a new layout."""

    @property
    def workspace(self) -> tuple[float, float, float, float]:
        raise NotImplementedError

    @property
    def camera(self) -> CameraConfig:
        raise NotImplementedError

    @property
    def pooled(self) -> bool:
        """Whether layouts come back (so their regions and fields are worth caching)."""
        return True

    @property
    def max_points(self) -> int:
        """The most feature points a layout of this source has (the length of ``info["visible"]``)."""
        raise NotImplementedError

    def region_fn(self, config: FovNavConfig) -> RegionFn:
        return RegionFn.of(config, use_cache=self.pooled)

    def first(self, config: FovNavConfig) -> tuple[Scenario, RNARegion] | None:
        """The layout known at construction (None: the first comes with the first reset)."""
        return None

    def draw(self, rng: np.random.Generator, config: FovNavConfig) -> tuple[Scenario, RNARegion] | None:
        """The layout of a new episode, or None to keep the current one."""
        raise NotImplementedError


class FixedLayout(LayoutSource):
    """One scenario for every episode."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario

    @property
    def workspace(self) -> tuple[float, float, float, float]:
        return self.scenario.workspace

    @property
    def camera(self) -> CameraConfig:
        return self.scenario.camera

    @property
    def max_points(self) -> int:
        return len(self.scenario.feature_points())

    def first(self, config: FovNavConfig) -> tuple[Scenario, RNARegion]:
        return self.scenario, self.region_fn(config)(self.scenario)

    def draw(self, rng: np.random.Generator, config: FovNavConfig) -> None:
        return None


class RandomLayouts(LayoutSource):
    """A random layout each reset (:func:`fovgym.layouts.random_scenario`, the config's
    ``layout`` section: from a pool of ``pool_size`` layouts, or fresh with ``null``)."""

    random = True

    def __init__(self, config: FovNavConfig) -> None:
        self._layout = config.layout

    @property
    def workspace(self) -> tuple[float, float, float, float]:
        return self._layout.workspace

    @property
    def camera(self) -> CameraConfig:
        """The family's camera, or its widest one when each layout has its own (it bounds the spaces)."""
        return self._layout.space_camera

    @property
    def pooled(self) -> bool:
        return self._layout.pool_size is not None

    @property
    def max_points(self) -> int:
        return self._layout.max_points

    def draw(self, rng: np.random.Generator, config: FovNavConfig) -> tuple[Scenario, RNARegion]:
        self._layout = config.layout          # reset options may change the generator (not its workspace)
        return random_scenario(rng, config.layout, self.region_fn(config))


def prepare_layout(config: FovNavConfig, index: int) -> int:
    """Compute (and store in the disk caches) pool layout ``index``'s region, detectability
    grid (camera model) and tracker field, as :func:`prepare_pool` does for each; returns
    ``index``."""
    from fovgym.envs.head import layout_field
    from fovgym.layouts import layout_scenario, pool_layout

    settings = config.layout
    scenario = layout_scenario(settings, pool_layout(settings, index), f"random-pool{settings.pool_seed}-{index}")
    RegionFn.of(config)(scenario)
    if config.visibility.model is VisibilityModel.CAMERA:
        detectability_grid(scenario)
    layout_field(scenario, random_layout=True, pooled=True)
    return index


def _prepare_job(job: tuple[FovNavConfig, int]) -> int:
    """prepare_layout of one (config, index) job: what the pool's worker processes map over."""
    return prepare_layout(*job)


def prepare_pool(config: FovNavConfig, workers: int = 1, progress: bool = True) -> int:
    """Build every layout of a random-layout pool up front (regions and best-view fields into
    the disk cache), so that training does not compute them in the middle of rollouts.

    Args:
        config: an env config with a ``layout`` section and a ``pool_size``.
        workers: processes (``spawn``) computing layouts in parallel; 1 computes them here.
        progress: show a progress line (:mod:`fovgym.core.progress`; ``FOVGYM_PROGRESS=0`` also silences it).

    Returns:
        The number of layouts in the pool (0 when the config has no pool).
    """
    if config.layout is None or config.layout.pool_size is None:
        return 0
    jobs = [(config, i) for i in range(config.layout.pool_size)]
    with task(f"layout pool of {len(jobs)} layouts (RNA regions and view fields into the disk cache)",
              total=len(jobs), unit="layouts", show=progress) as bar:
        if workers > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor
            with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
                for _ in pool.map(_prepare_job, jobs, chunksize=4):
                    bar.advance()
        else:
            for job in jobs:
                prepare_layout(*job)
                bar.advance()
    return len(jobs)
