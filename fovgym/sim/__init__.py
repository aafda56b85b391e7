"""PyBullet world of fovgym: robot URDF, markers, obstacles, camera images (no Gymnasium here).

``World``, ``RobotState`` and ``Connection`` load on first use, so that the pure parts
(``fovgym.sim.config``, ``fovgym.sim.robot``'s constants, used by :mod:`fovgym.sim.motion`)
import without PyBullet.
"""

from fovgym.sim.config import WorldConfig

__all__ = ["Connection", "RobotState", "World", "WorldConfig", "connected_clients"]
_LAZY = ("Connection", "RobotState", "World", "connected_clients")


def __getattr__(name: str):
    if name in _LAZY:
        from fovgym.sim import world
        return getattr(world, name)
    raise AttributeError(f"module 'fovgym.sim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
