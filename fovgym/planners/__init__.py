"""Planners: shortest paths around RNA, a unicycle path follower and the pan-tilt tracker.

The geometric core (no Gymnasium): :func:`plan_path` / :func:`plan` (visibility graph, :mod:`fovgym.control.paths`),
:class:`PurePursuit` (follower) and :class:`PanTiltTracker` (head). The env adapters
:class:`RNAPlanner` and :class:`StraightLinePlanner` (:mod:`fovgym.planners.env_planners`)
build on these and turn them into env policies: ``planner.act(obs) -> action``.
"""

from fovgym.control.follower import PurePursuit, PursuitConfig
from fovgym.control.paths import FreeSpace, NoPathError, PathConfig, PathPlan, path_length, plan, plan_path
from fovgym.control.tracking import PanTiltTracker
from fovgym.core.deprecation import renamed
from fovgym.planners.env_planners import (
                                    PLANNERS,
                                    EnvPlanner,
                                    RNAPlanner,
                                    RNAPlannerConfig,
                                    StraightLinePlanner,
                                    make_planner,
                                    marker_footprint,
                                    with_behind_markers,
                                    with_marker_obstacles,
)

__all__ = ["EnvPlanner", "FreeSpace", "NoPathError", "PLANNERS", "PanTiltTracker", "PathPlan", "PathConfig",
           "PurePursuit", "PursuitConfig", "RNAPlanner", "RNAPlannerConfig", "StraightLinePlanner",
           "make_planner", "marker_footprint", "path_length", "plan", "plan_path", "with_behind_markers",
           "with_marker_obstacles"]

__getattr__ = renamed(__name__, {'RNAPlannerSettings': 'RNAPlannerConfig', 'PursuitSettings': 'PursuitConfig',
                                 'PathSettings': 'PathConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
