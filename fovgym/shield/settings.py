"""Settings of the RNA shield and how its decisions are labelled."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from fovgym.core.deprecation import renamed
from fovgym.core.errors import ConfigError
from fovgym.core.schema import Section, option, read_dataclass

LEVEL_PASSED, LEVEL_REPLACED, LEVEL_BEST_EFFORT = 0, 1, 2
"""How an action was chosen: the policy's passed; replaced by the closest candidate whose
plan is safe; no candidate's plan was safe (the state had left the safe set, e.g. an unsafe
start), so the one with the largest worst margin was taken."""


@dataclass(frozen=True)
class ShieldConfig:
    """Tuning of the RNA shield (see :mod:`fovgym.shield`)."""

    angle_margin: float = option(0.015, "every point this far inside the image on every predicted step, as an "
                                 "angle, rad (px: times the focal length and the edge stretch, "
                                 ":func:`fovgym.shield.rollout.margin_px`); covers the motion model's error "
                                 "against PyBullet", lo=0.0)
    position_margin: float = option(0.03, "camera model: every point detectable also from positions this far "
                                    "off the predicted one, m (0: at the predicted position only)", lo=0.0)
    clearance: float = option(0.02, "in the predicted steps every obstacle the robot can hit (boxes, low plates) "
                              "is grown and the workspace shrunk by this on each side, m; covers the contact "
                              "model's difference from PyBullet's shapes", lo=0.0)
    backup_steps: int = option(6, "control steps of the backup (brake, tracker head) checked after each "
                               "action; at least the braking time + 1", lo=1)
    v_levels: int = option(5, "candidate forward speeds in [-1, 1]", lo=2)
    omega_levels: int = option(7, "candidate yaw rates in [-1, 1]", lo=2)
    omega_weight: float = option(0.5, "weight of the yaw-rate change in 'closest' (v has 1): below 1 the shield "
                                 "turns rather than brakes", lo=0.0)
    penalty: float = option(0.0, "reward subtracted on a step the shield replaced the action (training)", lo=0.0)

    @classmethod
    def read(cls, values: "Mapping[str, Any] | ShieldConfig | None", source: str = "shield") -> "ShieldConfig":
        """Settings from a mapping (every key checked, :func:`fovgym.core.schema.read_dataclass`)."""
        if isinstance(values, ShieldConfig):
            return values
        if values is not None and not isinstance(values, Mapping):
            raise ConfigError(source, "", f"expected a mapping of shield settings, got {type(values).__name__}")
        return read_dataclass(Section(dict(values or {}), source, error=ConfigError), cls())

__getattr__ = renamed(__name__, {'ShieldSettings': 'ShieldConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
