"""The robots of a fovgym env as the shield sees them: their states, the motion model, the
camera and the layout tables (best-view field, feature points, detectability), read from a
PyBullet env (one robot) or the native batched env (N robots). The one place that reads
the envs' internals."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from fovgym.envs.contact import RobotFootprint
from fovgym.envs.head import AgentHead, ResidualHead, TrackerHead, layout_field
from fovgym.envs.layout_bank import LayoutBank
from fovgym.envs.vector import FovNavVectorEnv
from fovgym.geometry.detection import VisibilityModel
from fovgym.geometry.rna.hidden import detectability_grid
from fovgym.shield.heads import AgentHeadRule, HeadRule, ResidualHeadRule
from fovgym.shield.rollout import RobotStates, ViewModel
from fovgym.shield.settings import ShieldConfig
from fovgym.sim.motion import MotionConfig

if TYPE_CHECKING:
    from fovgym.sim.config import WorldConfig

HEAD_RULES: dict[type, type[HeadRule]] = {TrackerHead: HeadRule, AgentHead: AgentHeadRule,
                                          ResidualHead: ResidualHeadRule}
"""The shield's rule for each head control of :mod:`fovgym.envs.head` (exact types)."""


def head_rule(kind: type) -> HeadRule:
    """The :class:`HeadRule` of an env's head-control class."""
    try:
        return HEAD_RULES[kind]()
    except KeyError:
        raise TypeError(f"env: the shield knows the head controls {[k.__name__ for k in HEAD_RULES]}, "
                        f"got {kind.__name__}") from None


def motion_of(env: Any) -> MotionConfig:
    """The motion model of a fovgym env (PyBullet or batched): from its world config."""
    return MotionConfig.from_world_config(env.unwrapped.config.world_config())


def is_batched(env: Any) -> bool:
    return isinstance(getattr(env, "unwrapped", env), FovNavVectorEnv)


def require_fovgym_env(env: Any) -> None:
    """Raise TypeError unless ``env`` is a fovgym PyBullet env (possibly wrapped)."""
    for attr in ("world", "region", "config"):
        if not (hasattr(type(env.unwrapped), attr) or attr in vars(env.unwrapped)):
            raise TypeError(f"env: expected a fovgym env (with .{attr}), got {type(env.unwrapped).__name__}")


class EnvReader:
    """Reads one env's robots for the shield: :meth:`read` gives the view model, the
    states and the head rule. For a PyBullet env it keeps a one-slot
    :class:`fovgym.envs.layout_bank.LayoutBank` of the current layout (the same field and
    detectability grid the env's tracker and camera model use), rebuilt when the layout
    changes; a batched env's own bank is read directly. The margins come from ``settings``."""

    def __init__(self, env: Any, settings: ShieldConfig) -> None:
        self.env = env
        self.settings = settings
        self._key: tuple | None = None
        self._bank: LayoutBank | None = None
        self._motion: MotionConfig | None = None
        self._robot: tuple[WorldConfig, RobotFootprint] | None = None
        if is_batched(env):
            return
        require_fovgym_env(env)

    def read(self) -> tuple[ViewModel, RobotStates, HeadRule]:
        inner = self.env.unwrapped
        if isinstance(inner, FovNavVectorEnv):
            model = self._model(inner._motion, inner.camera, inner._bank, inner._camera_model,
                                inner.config.world_config(), inner._workspace)
            states = RobotStates(inner._x, inner._y, inner._yaw, inner._v, inner._omega, inner._pan_joint,
                                 inner._tilt, inner._slot)
            return model, states, head_rule(inner._head_kind)
        return self._read_single(inner)

    def _read_single(self, u: Any) -> tuple[ViewModel, RobotStates, HeadRule]:
        scenario = u.scenario
        world = u.config.world_config()
        camera_model = u.config.visibility.model is VisibilityModel.CAMERA
        key = (scenario.content_hash(), world, camera_model)
        if key != self._key:
            pooled = u._layouts.pooled
            field = layout_field(scenario, u.random_layout, pooled)
            detect = detectability_grid(scenario, use_cache=pooled) if camera_model else None
            bank = LayoutBank(1, np.zeros((1, 1, 2)), world, points=len(scenario.feature_points()))
            bank.slot_for(scenario, u.region, field, lambda: np.ones(1, dtype=bool), detect)
            self._bank, self._motion, self._key = bank, MotionConfig.from_world_config(world), key
        st = u.world.state()
        states = RobotStates(*(np.array([value], dtype=np.float64) for value in
                               (st.x, st.y, st.yaw, st.v, st.omega, st.pan_joint, st.tilt_joint)),
                             slot=np.zeros(1, dtype=np.int64))
        return (self._model(self._motion, u.scenario.camera, self._bank, camera_model, world, u._workspace),
                states, head_rule(type(u._head)))

    def _model(self, motion: MotionConfig, camera: Any, bank: LayoutBank, camera_model: bool,
               world: "WorldConfig", workspace: Any) -> ViewModel:
        """The view model of one env: its tables and the shield's margins; the robot's
        footprint is rebuilt when the world settings change."""
        s = self.settings
        if self._robot is None or self._robot[0] != world:
            self._robot = (world, RobotFootprint.of(world))
        return ViewModel(motion, camera, bank, camera_model, s.position_margin, s.angle_margin, self._robot[1],
                         tuple(float(w) for w in workspace), s.clearance)
