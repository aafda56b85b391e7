"""Control on the ground plane: shortest paths around RNA and obstacles
(:mod:`fovgym.control.paths`), the pan-tilt tracker (:mod:`fovgym.control.tracking`) and the
pure-pursuit path follower (:mod:`fovgym.control.follower`). No PyBullet, no Gymnasium.
"""
