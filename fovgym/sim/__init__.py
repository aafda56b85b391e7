"""PyBullet world of fovgym: robot URDF, markers, obstacles, camera images (no Gymnasium here)."""

from fovgym.sim.config import WorldConfig
from fovgym.sim.world import Connection, RobotState, World, connected_clients

__all__ = ["Connection", "RobotState", "World", "WorldConfig", "connected_clients"]
