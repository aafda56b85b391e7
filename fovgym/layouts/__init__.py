"""Random layouts for ``FovNavRandom-v*``: markers near the workspace boundary facing
inwards, optional obstacles, a camera per layout in the v2 family, and a start and goal
outside RNA that the RNA planner can join.

World frame as everywhere in fovgym: z up, ground z = 0, yaw from +x towards +y;
metres and radians. One call of :func:`random_scenario` draws, from the generator it is
given and nothing else,

1. the layout (:func:`draw_layout`): in a camera family (``cameras``, FovNavRandom-v2) its
   camera; 1-3 markers on one side of the workspace (or on any sides), their centres a
   little outside the boundary (or inside it), their normals pointing into the workspace
   with a random inclination alpha = acos(n_z); then, only when ``n_obstacles`` allows any,
   the obstacles (:func:`draw_obstacles`: boxes, walls with a gap, pillars), standing on the
   ground, ``obstacle_gap`` away from every plate and from each other;
2. the region, computed by ``region_fn(scenario)`` (the exact RNA by default);
3. the start pose and the goal (:func:`draw_start_goal`): outside RNA by a clearance,
   inside the workspace, far enough apart, and with the straight start-goal segment
   crossing RNA in a share ``cross_share`` of the calls. With obstacles (or
   ``check_path``), the RNA planner's graph (:func:`fovgym.control.paths.plan_path`) must
   find a path between them, around the region and every box and plate.

When the layout cannot give the pair asked for (say a crossing when RNA is empty), the
layout is redrawn; after ``max_layout_tries`` layouts a :class:`RuntimeError` names the
settings that make it impossible. Nothing loops without a bound.

With ``pool_size`` set, the layouts come from a pool of ``pool_size`` layouts: the
episode's generator picks an index and the layout is drawn from a generator seeded by
``(pool_seed, index)``, so the same few layouts (and their cached regions) come back, while
start and goal still vary per call.

Modules: :mod:`fovgym.layouts.config` (what to draw), :mod:`fovgym.layouts.draw` (one
layout), :mod:`fovgym.layouts.generator` (scenarios, start and goal, the pool).
"""

from fovgym.core.deprecation import renamed
from fovgym.layouts.config import DEFAULT_CAMERA, OBSTACLE_KINDS, SIDES, CameraRangesConfig, LayoutConfig
from fovgym.layouts.draw import Layout, draw_camera, draw_layout, draw_markers, draw_obstacles, marker_normal
from fovgym.layouts.generator import (
                                      crosses,
                                      distance_to_boxes,
                                      draw_start_goal,
                                      layout_scenario,
                                      path_exists,
                                      pool_layout,
                                      random_scenario,
)

__all__ = ["DEFAULT_CAMERA", "OBSTACLE_KINDS", "SIDES", "CameraRangesConfig", "Layout", "LayoutConfig", "crosses",
           "distance_to_boxes", "draw_camera", "draw_layout", "draw_markers", "draw_obstacles", "draw_start_goal",
           "layout_scenario", "marker_normal", "path_exists", "pool_layout", "random_scenario"]

__getattr__ = renamed(__name__, {"LayoutSettings": "LayoutConfig"})
"""The 0.1 name, with a warning (:mod:`fovgym.core.deprecation`)."""
