"""fovgym: field-of-view-constrained navigation for a mobile robot with a pan-tilt camera.

Public entry points: :func:`load_scenario`, :class:`ScenarioError`, the geometry in
:mod:`fovgym.geometry` (:mod:`fovgym.geometry.camera`, :mod:`fovgym.geometry.visibility`,
:mod:`fovgym.geometry.rna`), the envs registered on import (:mod:`fovgym.envs`), the planners
(:mod:`fovgym.planners`), the RNA shield (:mod:`fovgym.shield`) and the RL library
(:mod:`fovgym.rl`). The folders are the layers (``docs/development.md``); the import paths
of fovgym 0.1 still work, with a warning (:mod:`fovgym._moved`).
"""

from fovgym import _moved

_moved.install()

from fovgym.core.errors import EnvConfigError, ScenarioError  # noqa: E402
from fovgym.geometry.scenario import CameraConfig, Marker, Obstacle, Scenario, load_scenario, shipped_scenarios  # noqa: E402

__version__ = "0.2.0"

__all__ = ["CameraConfig", "EnvConfigError", "Marker", "Obstacle", "Scenario", "ScenarioError", "load_scenario",
           "shipped_scenarios", "__version__"]

from fovgym.envs import register_envs  # noqa: E402  (registers the fovgym/FovNav* ids with Gymnasium)

register_envs()


def __getattr__(name: str):
    if name == "CameraSpec":           # renamed in 0.2 (fovgym.core.deprecation)
        import warnings
        warnings.warn("fovgym.CameraSpec is now fovgym.CameraConfig (fovgym 0.2); the old name goes in fovgym 0.3",
                      DeprecationWarning, stacklevel=2)
        return CameraConfig
    return _moved.old_attribute(name)
