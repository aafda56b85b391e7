"""The documented default config of FovNav and its checked merging.

The config is one nested dict; every key has a default (see :func:`default_config`).
``gym.make("fovgym/FovNav-v0", config={...})`` and ``reset(options={"config": {...}})``
override parts of it. Reading goes through :class:`fovgym.core.schema.Section`, so an unknown
or misspelled key raises :class:`fovgym.core.errors.EnvConfigError` (a ScenarioError) naming its key path and the
allowed keys, and a wrong type or out-of-range value names what is allowed.

Default config (units in brackets)::

    observation:
      rna: both                  # "raster" | "sdf" | "both" | "none" (ablation without RNA)
      raster_cells: 32           # cells per side of the egocentric RNA raster
      raster_cell_size: 0.1      # [m] side of one raster cell
      image: false               # add the camera image obs["image"], uint8 (H, W, 3)
      image_width: 64            # [px] width W of the image observation
      image_height: 64           # [px] height H of the image observation
    visibility:
      model: fov                 # v0 ids: "fov", the paper's model (a point is in view when it
                                 # projects inside the image); v1 ids: "camera" (it must also be
                                 # detectable: in front of its plate within the view angle, not
                                 # hidden by a box or another plate; fovgym.geometry.detection)
    rna:
      method: exact              # "exact" | "analytic" (the paper's construction) | "conservative"
      resolution: 0.05           # [m] grid step of the exact region
    reward:                      # weights >= 0; the sign of each term is fixed
      progress: 10.0             # + per metre of distance to the goal gained
      out_of_view: 1.0           # - times the fraction of feature points outside the image
      low_margin: 0.2            # - times (threshold - smallest margin) / threshold, in [0, 1]
      margin_threshold_px: 50.0  # [px] smallest margin below which low_margin starts
      in_rna: 0.5                # - per step with the robot inside RNA
      time: 0.01                 # - per step
      success: 10.0              # + once, on reaching the goal
      collision: 10.0            # - once, on a collision or on leaving the workspace
    termination:
      max_consecutive_out_of_view: 0   # end after k steps in a row with a point out of view; 0 = off
    world:
      physics_hz: 60             # [Hz]
      control_hz: 10             # [Hz] one env step lasts 1/control_hz s
    reset:
      start_xy_noise: 0.1        # [m] uniform noise on the scenario's start x and y
      start_yaw_noise: 0.2       # [rad] uniform noise on the start heading

Only in ``fovgym/FovNavPanTilt-v0`` (the agent drives the head)::

    action:
      max_pan_rate: 2.0          # [rad/s] pan joint rate of action[2] = +-1
      max_tilt_rate: 2.0         # [rad/s] tilt joint rate of action[3] = +-1
      head: agent                # "agent": action[2:] are the head's rates; "residual": they
                                 # are added to the best-view tracker's (zero = the tracker)

Only with random layouts (``fovgym/FovNavRandom-v*``, or ``scenario="random"``)::

    layout: {...}                # fovgym.layouts.LayoutConfig keys (LayoutConfig.from_dict);
                                 # the env's default sets pool_size: 32, resolution: 0.1;
                                 # the env's exact region uses rna.resolution (0.1 m here),
                                 # not layout.resolution. FovNavRandom-v1 also sets
                                 # n_obstacles: [0, 3], obstacle_size: [0.2, 0.8],
                                 # boundary_offset: [-0.5, 0.3] (plates may stand inside the
                                 # workspace), plate_clearance: 0.45

A section given to an env that does not use it (``action`` for FovNav-v0, ``layout`` for
a fixed scenario) raises :class:`fovgym.ScenarioError` naming the key and the env id.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from enum import Enum
from typing import Any, Mapping

from fovgym.core.errors import EnvConfigError
from fovgym.core.schema import Section, option, read_dataclass
from fovgym.geometry.detection import V2_DETECTION, VisibilityModel
from fovgym.layouts import CameraRangesConfig, LayoutConfig
from fovgym.sim.config import WorldConfig

SOURCE = "FovNav config"
"""Source name used in the error messages of config problems (the env uses
``"<env id> config"``)."""

RANDOM_LAYOUT_DEFAULTS = {"pool_size": 32, "resolution": 0.1}
"""LayoutConfig overrides of the env's default layout section: a pool of 32 layouts
whose regions and best-view fields are computed once (about 1-3 s each) and cached.
Each layout kept in memory costs ~3.5 MB (mostly the region's 2.5 cm distance grid), so
32 keep a random env within the 250 MB per env budget; raise ``pool_size`` for more
variety at that memory cost, or set it to null for fresh (uncached) layouts."""
RANDOM_LAYOUT_V1_DEFAULTS = {**RANDOM_LAYOUT_DEFAULTS, "n_obstacles": (0, 3), "obstacle_size": (0.2, 0.8),
                             "boundary_offset": (-0.5, 0.3), "plate_clearance": 0.45}
"""FovNavRandom-v1's layouts: 0-3 box obstacles (sides 0.2-0.8 m), and markers up to 0.5 m
inside the workspace (their plates are obstacles; start and goal keep 0.45 m from plates
and boxes). Under the camera model everything behind a plate and in a box's shadow is
region: with markers up to 1 m inside and boxes up to 1.2 m (the v0 plate recipe's depth)
the region covered a median 45% of the workspace, up to 95%, and 2 of 32 pool layouts left
no start-goal pair at all; these settings give a median 35% and at most 68%."""


RANDOM_LAYOUT_V2_DEFAULTS = {
    "pool_size": 64, "resolution": 0.1, "cameras": CameraRangesConfig(), "marker_points": (4, 5, 9),
    "inclination": (math.radians(45.0), math.radians(135.0)), "boundary_offset": (-0.8, 0.3),
    "plate_clearance": 0.45, "n_obstacles": (0, 6), "obstacle_kinds": ("box", "wall", "pillar"),
    "obstacle_size": (0.2, 0.8), "obstacle_height": (0.15, 2.0), "check_path": True, "detection": V2_DETECTION,
}
"""FovNavRandom-v2's layouts: a camera each (h_fov 0.6-1.3 rad, three aspects, three image
widths, mount heights 0.3-0.6 m, tilt limits; :class:`fovgym.layouts.CameraRangesConfig`),
1-3 markers of 4, 5 or 9 points on one side, leaning 45-135 degrees, from 0.8 m inside the
workspace to 0.3 m outside, 0-6 obstacles (boxes 0.15-2 m high, walls with a gap, pillars),
and a start and goal the RNA planner joins (``check_path``); a pool of 64 layouts."""


class RnaObservation(str, Enum):
    """Which RNA channels the observation carries."""

    RASTER = "raster"
    SDF = "sdf"
    BOTH = "both"
    NONE = "none"

    @property
    def raster(self) -> bool:
        return self in (RnaObservation.RASTER, RnaObservation.BOTH)

    @property
    def sdf(self) -> bool:
        return self in (RnaObservation.SDF, RnaObservation.BOTH)


class RegionMethod(str, Enum):
    """How the RNA shown to the agent is computed."""

    EXACT = "exact"
    ANALYTIC = "analytic"
    CONSERVATIVE = "conservative"


@dataclass(frozen=True)
class ScanConfig:
    """The planar range scan ``obs["scan"]`` (:mod:`fovgym.geometry.ranging`): ``beams``
    rays from the robot's reference point, beam k at yaw + 2 pi k / beams, at ``height``
    above the ground, distances to the first box, plate or workspace edge capped at
    ``max_range``."""

    beams: int = option(32, "rays, beam k at yaw + 2 pi k / beams (0 ahead, counter-clockwise)", lo=4, hi=720)
    max_range: float = option(3.0, "m, the range of a beam that hits nothing nearer", lo=0.1, hi=50.0)
    height: float = option(0.1, "m, above the ground: below every box the chassis can touch (the chassis "
                           "spans 0.04-0.16 m)", lo=0.01, lo_open=False, hi=1.0)


def _read_scan(sec: Section, key: str, default: "ScanConfig | None") -> "ScanConfig | None":
    """``scan``: false or null (no scan), true (the defaults), or a mapping of its keys."""
    raw = sec.raw(key, default)
    if raw is None or raw is False:
        return None
    if raw is True:
        return ScanConfig()
    if isinstance(raw, ScanConfig):
        return raw
    if not isinstance(raw, Mapping):
        raise sec.fail(key, f"expected false, true or a mapping of beams, max_range, height, got {raw!r}")
    base = default if isinstance(default, ScanConfig) else ScanConfig()
    return read_dataclass(Section(raw, sec.source, sec.key_path(key), sec.error), base)


@dataclass(frozen=True)
class ObservationConfig:
    """Observation channels (fixed at construction: they define the observation space)."""

    rna: RnaObservation = option(RnaObservation.BOTH, "RNA channels: raster, sdf, both or none")
    raster_cells: int = option(32, "cells per side of the egocentric RNA raster", lo=2, hi=256)
    raster_cell_size: float = option(0.1, "m, side of one raster cell", lo=0.0, lo_open=True, hi=5.0)
    image: bool = option(False, "add the camera image obs['image'], uint8 (H, W, 3)")
    image_width: int = option(64, "px, width of the image observation", lo=8, hi=1024)
    image_height: int = option(64, "px, height of the image observation", lo=8, hi=1024)
    scan: ScanConfig | None = option(None, "the range scan obs['scan']: false, true or {beams, max_range, "
                                     "height}", reader=_read_scan)
    camera: bool = option(False, "add obs['camera']: the camera's apertures, mount height and tilt limits")


@dataclass(frozen=True)
class VisibilityConfig:
    """What "in view" means (the v0 ids default to the paper's model, the v1 and v2 ids to the
    camera model, whose detector limits are each scenario's ``detection:`` section, and on
    random layouts ``layout.detection``)."""

    model: VisibilityModel = option(VisibilityModel.FOV, "fov (in the image) or camera (also detectable)")


@dataclass(frozen=True)
class RegionConfig:
    """Which RNA region the env uses for observations, the in_rna reward and the map."""

    method: RegionMethod = option(RegionMethod.EXACT, "exact, analytic or conservative")
    resolution: float = option(0.05, "m, grid step of the exact region", lo=0.01, hi=1.0)


@dataclass(frozen=True)
class RewardConfig:
    """Reward weights (>= 0); each term's sign is fixed (see the module doc)."""

    progress: float = option(10.0, "per metre gained towards the goal", lo=0.0)
    out_of_view: float = option(1.0, "times the fraction of points out of view", lo=0.0)
    low_margin: float = option(0.2, "times the normalised margin shortfall", lo=0.0)
    margin_threshold_px: float = option(50.0, "px, margin below which low_margin applies",
                                      lo=0.0, lo_open=True)
    in_rna: float = option(0.5, "per step inside RNA", lo=0.0)
    time: float = option(0.01, "per step", lo=0.0)
    success: float = option(10.0, "once on success", lo=0.0)
    collision: float = option(10.0, "once on collision or leaving the workspace", lo=0.0)


@dataclass(frozen=True)
class TerminationConfig:
    """Optional extra termination conditions."""

    max_consecutive_out_of_view: int = option(0, "steps in a row with a point out of view; 0 = off", lo=0)


@dataclass(frozen=True)
class RatesConfig:
    """Simulation rates.

    physics_hz defaults to 60, not PyBullet's usual 240, for speed: one 0.1 s control step
    of the world costs ~150 us at 60 Hz with the 20 solver iterations the robot needs there
    (docs/motion_model.md) against ~400 us at 240 Hz, and the world step is the largest part
    of an env step. The PyBullet robot stays within 2 cm of the batched motion model over 200
    steps at 60 Hz (0.2 cm at 240 Hz). Set 240 where accuracy matters more than speed.
    """

    physics_hz: int = option(60, "Hz, physics rate (a multiple of control_hz)", lo=1, hi=2000)
    control_hz: int = option(10, "Hz, env step rate", lo=1, hi=1000)


class HeadMode(str, Enum):
    """How the head actions of FovNavPanTilt-v* act (:mod:`fovgym.envs.head`)."""

    AGENT = "agent"
    """action[2:] are the head's joint rates."""
    RESIDUAL = "residual"
    """action[2:] are added to the best-view tracker's rates (zero: the tracker)."""


@dataclass(frozen=True)
class ActionConfig:
    """Scaling of the head actions of FovNavPanTilt-v* (also the head's joint speed limits)."""

    max_pan_rate: float = option(2.0, "rad/s, pan joint rate of action[2] = +-1", lo=0.0, lo_open=True, hi=20.0)
    max_tilt_rate: float = option(2.0, "rad/s, tilt joint rate of action[3] = +-1", lo=0.0, lo_open=True, hi=20.0)
    head: HeadMode = option(HeadMode.AGENT, "agent: the head actions are its rates; residual: they are added "
                            "to the tracker's")


@dataclass(frozen=True)
class ResetConfig:
    """Randomisation of the start pose (drawn from the env's ``np_random``)."""

    start_xy_noise: float = option(0.1, "m, uniform noise on the start x and y", lo=0.0, hi=2.0)
    start_yaw_noise: float = option(0.2, "rad, uniform noise on the start heading", lo=0.0, hi=3.15)


@dataclass(frozen=True)
class FovNavConfig:
    """The whole FovNav config; build it with :func:`parse_config`."""

    observation: ObservationConfig = field(default_factory=ObservationConfig)
    visibility: VisibilityConfig = field(default_factory=VisibilityConfig)
    rna: RegionConfig = field(default_factory=RegionConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    world: RatesConfig = field(default_factory=RatesConfig)
    reset: ResetConfig = field(default_factory=ResetConfig)
    action: ActionConfig | None = None
    """Head action scaling; set only for envs whose agent drives the head."""
    layout: LayoutConfig | None = None
    """Random layout settings; set only for envs with random layouts."""

    def world_config(self) -> WorldConfig:
        """The :class:`WorldConfig` of these settings (other robot limits at their defaults)."""
        head = {} if self.action is None else {"max_pan_rate": self.action.max_pan_rate,
                                               "max_tilt_rate": self.action.max_tilt_rate}
        return WorldConfig(physics_hz=self.world.physics_hz, control_hz=self.world.control_hz, **head)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested dict (enums as their strings); ``parse_config`` accepts it back."""
        out: dict[str, dict[str, Any]] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if isinstance(value, LayoutConfig):
                out[f.name] = value.to_dict()
            else:
                out[f.name] = {k: (v.value if isinstance(v, Enum) else v) for k, v in asdict(value).items()}
        return out


@dataclass(frozen=True)
class EnvVariant:
    """What one env id uses beyond the common sections.

    Attributes:
        env_id: the Gymnasium id, for error messages.
        head_actions: the agent drives the head (the ``action`` section applies).
        random_layout: layouts are drawn each reset (the ``layout`` section applies).
        version: the id's version: 0 the paper's visibility model, 1 the camera model (and,
            for random layouts, boxes and plates inside the workspace).
    """

    env_id: str = "fovgym/FovNav-v0"
    head_actions: bool = False
    random_layout: bool = False
    version: int = 0

    @property
    def source(self) -> str:
        return f"{self.env_id} config"


_SECTION_OWNERS = {
    "action": "fovgym/FovNavPanTilt-v* (the agent drives the pan-tilt head)",
    "layout": "fovgym/FovNavRandom-v* or scenario='random' (random layouts)",
}


VARIANTS: dict[str, EnvVariant] = {
    "fovgym/FovNav-v0": EnvVariant("fovgym/FovNav-v0"),
    "fovgym/FovNavPanTilt-v0": EnvVariant("fovgym/FovNavPanTilt-v0", head_actions=True),
    "fovgym/FovNavRandom-v0": EnvVariant("fovgym/FovNavRandom-v0", random_layout=True),
    "fovgym/FovNav-v1": EnvVariant("fovgym/FovNav-v1", version=1),
    "fovgym/FovNavPanTilt-v1": EnvVariant("fovgym/FovNavPanTilt-v1", head_actions=True, version=1),
    "fovgym/FovNavRandom-v1": EnvVariant("fovgym/FovNavRandom-v1", random_layout=True, version=1),
    "fovgym/FovNav-v2": EnvVariant("fovgym/FovNav-v2", version=2),
    "fovgym/FovNavPanTilt-v2": EnvVariant("fovgym/FovNavPanTilt-v2", head_actions=True, version=2),
    "fovgym/FovNavRandom-v2": EnvVariant("fovgym/FovNavRandom-v2", random_layout=True, version=2),
}
"""The config variant of each registered env id."""


def variant_of(env: "str | EnvVariant") -> EnvVariant:
    """The :class:`EnvVariant` of a registered env id (a variant is returned as it is).

    Raises:
        ScenarioError: for an id that is not one of fovgym's, naming the ids.
    """
    if isinstance(env, EnvVariant):
        return env
    if env not in VARIANTS:
        raise EnvConfigError(SOURCE, "env_id", f"expected one of {', '.join(VARIANTS)}, got {env!r}")
    return VARIANTS[env]


def config_for(env_id: str, scenario: Any = None, overrides: Mapping[str, Any] | None = None) -> FovNavConfig:
    """The checked config ``gym.make(env_id, scenario=scenario, config=overrides)`` would use
    (``scenario="random"`` gives the other ids random layouts as well)."""
    base = variant_of(env_id)
    random_layout = base.random_layout or (isinstance(scenario, str) and scenario == "random")
    return parse_config(overrides, variant=replace(base, random_layout=random_layout))


@dataclass(frozen=True)
class VersionDefaults:
    """What an env version sets beyond the common defaults: the visibility model, the
    observation channels and the random family's layout section."""

    visibility: VisibilityConfig
    observation: ObservationConfig
    layout: Mapping[str, Any]


VERSIONS: dict[int, VersionDefaults] = {
    0: VersionDefaults(VisibilityConfig(), ObservationConfig(), RANDOM_LAYOUT_DEFAULTS),
    1: VersionDefaults(VisibilityConfig(model=VisibilityModel.CAMERA), ObservationConfig(), RANDOM_LAYOUT_V1_DEFAULTS),
    2: VersionDefaults(VisibilityConfig(model=VisibilityModel.CAMERA),
                       ObservationConfig(scan=ScanConfig(), camera=True), RANDOM_LAYOUT_V2_DEFAULTS),
}
"""The defaults of each env version (the ids' Version History says what each changed)."""


def base_config(variant: "str | EnvVariant" = EnvVariant()) -> FovNavConfig:
    """The documented defaults of an env id (or of a variant)."""
    variant = variant_of(variant)
    version = VERSIONS[variant.version]
    config = FovNavConfig(observation=version.observation, visibility=version.visibility)
    if variant.head_actions:
        config = replace(config, action=ActionConfig())
    if variant.random_layout:
        config = replace(config, layout=LayoutConfig(**version.layout),
                         rna=replace(config.rna, resolution=version.layout["resolution"]))
    return config


def default_config(env_id: "str | EnvVariant" = "fovgym/FovNav-v0") -> dict[str, dict[str, Any]]:
    """The documented default config of an env id (``"fovgym/FovNav-v0"``, ...) as a fresh
    nested dict: ``default_config("fovgym/FovNavRandom-v0")["layout"]["pool_size"]``."""
    variant = variant_of(env_id)
    return base_config(variant).to_dict()


# ---------------------------------------------------------------------------- reading
def _read_layout(root: Section, base: LayoutConfig) -> LayoutConfig:
    """``base`` with the ``layout`` overrides of ``root`` merged in (camera keys merged too);
    LayoutConfig.from_dict rejects unknown keys, naming ``layout.<key>``."""
    raw = root.raw("layout", {})
    if not isinstance(raw, Mapping):
        raise root.fail("layout", f"expected a mapping of LayoutConfig keys, got {type(raw).__name__}")
    merged = base.to_dict()
    for key, value in raw.items():
        if key == "camera" and isinstance(value, Mapping):
            merged["camera"] = {**merged["camera"], **value}
        else:
            merged[key] = value
    return LayoutConfig.from_dict(merged, root.source, "layout", error=root.error)


def parse_config(overrides: Mapping[str, Any] | None = None, base: FovNavConfig | None = None,
                 source: str | None = None, variant: EnvVariant = EnvVariant()) -> FovNavConfig:
    """``base`` (default: the documented defaults of ``variant``) with ``overrides`` merged in.

    Args:
        overrides: nested dict of config keys (all optional).
        base: the config to merge into.
        source: name used in error messages (default ``"<env id> config"``).
        variant: which env id the config is for: the ``action`` section belongs to envs
            whose agent drives the head, ``layout`` to random layouts.

    Raises:
        ScenarioError: for an unknown key (naming its path and the allowed keys), a
            section meant for another env id (naming the key and this env id), a wrong
            type or a value out of range.
    """
    source = source if source is not None else variant.source
    base = base if base is not None else base_config(variant)
    root = Section({} if overrides is None else overrides, source, error=EnvConfigError)
    for key, owner in _SECTION_OWNERS.items():
        if key in root.data and getattr(base, key) is None:
            raise EnvConfigError(source, key, f"not a setting of {variant.env_id}"
                                f"{' with a fixed scenario' if key == 'layout' else ''}; "
                                f"the {key!r} section is for {owner}")
    parts: dict[str, Any] = {}
    for f in fields(base):
        current = getattr(base, f.name)
        if current is None:
            parts[f.name] = None
        elif isinstance(current, LayoutConfig):
            parts[f.name] = _read_layout(root, current)
        else:
            parts[f.name] = read_dataclass(root.section(f.name, {}), current)
    root.done()
    config = FovNavConfig(**parts)
    try:
        config.world_config()
    except ValueError as err:
        raise EnvConfigError(source, "world", str(err).replace("WorldConfig.", "world.")) from None
    return config


def config_docs() -> dict[str, dict[str, str]]:
    """One-line doc of every key, by section (for help texts)."""
    docs = {f.name: {g.name: g.metadata.get("doc", "") for g in fields(f.default_factory())}
            for f in fields(FovNavConfig) if f.default_factory is not MISSING}
    docs["action"] = {g.name: g.metadata.get("doc", "") for g in fields(ActionConfig)}
    return docs
