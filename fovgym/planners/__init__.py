"""Planners: shortest paths around RNA, a unicycle path follower and the pan-tilt tracker.

The geometric core (no Gymnasium): :func:`plan_path` / :func:`plan` (visibility graph),
:class:`PurePursuit` (follower) and :class:`PanTiltTracker` (head). The env adapters
``RNAPlanner`` and ``StraightLinePlanner`` build on these.
"""

from fovgym.planners.follower import PurePursuit, PursuitSettings
from fovgym.planners.path import FreeSpace, NoPathError, PathPlan, PathSettings, path_length, plan, plan_path
from fovgym.tracking import PanTiltTracker

__all__ = ["FreeSpace", "NoPathError", "PanTiltTracker", "PathPlan", "PathSettings", "PurePursuit",
           "PursuitSettings", "path_length", "plan", "plan_path"]
