"""The geometry of fovgym (pure numpy and shapely; no PyBullet, no Gymnasium): the pinhole
camera, the best view, the detection model, scenarios and the regions (:mod:`fovgym.geometry.rna`).

World frame: z up, ground z = 0, yaw from +x towards +y; m, rad, px.
"""
