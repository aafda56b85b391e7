"""fovgym: field-of-view-constrained navigation for a mobile robot with a pan-tilt camera.

Public entry points: :func:`load_scenario`, :class:`ScenarioError`, the geometry in
:mod:`fovgym.camera`, :mod:`fovgym.visibility` and :mod:`fovgym.rna`.
"""

from fovgym.errors import ScenarioError
from fovgym.scenario import CameraSpec, Marker, Obstacle, Scenario, load_scenario, shipped_scenarios

__version__ = "0.1.0"

__all__ = ["CameraSpec", "Marker", "Obstacle", "Scenario", "ScenarioError", "load_scenario",
           "shipped_scenarios", "__version__"]

from fovgym.envs import register_envs  # noqa: E402  (registers the fovgym/FovNav* ids with Gymnasium)

register_envs()
