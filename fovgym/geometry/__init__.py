"""The geometry of fovgym (numpy and shapely, the best-view solve compiled with numba in
:mod:`fovgym.geometry.view_kernel`; no PyBullet, no Gymnasium): the pinhole camera, the best
view, the detection model, scenarios and the regions (:mod:`fovgym.geometry.rna`).

World frame: z up, ground z = 0, yaw from +x towards +y; m, rad, px.
"""
