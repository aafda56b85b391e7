"""Figures and videos: region maps (:mod:`fovgym.figures.region_maps`) and GIFs
(:mod:`fovgym.figures.video`), written with matplotlib and Pillow.
"""
