"""AprilTag 36h11 bit patterns, from the data file ``fovgym/sim/assets/apriltag_36h11.npz``.

The file is made once from OpenCV by ``scripts/make_tag_bits.py`` (OpenCV's
``DICT_APRILTAG_36h11`` through ``cv2.aruco.generateImageMarker``), so drawing a tag needs
numpy only: the core install has no OpenCV. A tag is 8 x 8 cells: a black border of one
cell around 6 x 6 data cells; its outer corners are the corners of the marker square.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from fovgym.geometry.scenario import TAG_FAMILY_SIZE

TAG_FAMILY = "36h11"
TAG_CELLS = 8
"""Cells along a tag's side: 6 data cells and a one-cell black border on each side."""
BITS_FILE = Path(__file__).resolve().parent / "assets" / "apriltag_36h11.npz"


@lru_cache(maxsize=1)
def _all_bits() -> np.ndarray:
    with np.load(BITS_FILE) as data:
        bits = np.array(data["bits"], dtype=bool)
    if bits.shape != (TAG_FAMILY_SIZE, TAG_CELLS - 2, TAG_CELLS - 2):
        raise RuntimeError(f"{BITS_FILE}: expected bits of shape ({TAG_FAMILY_SIZE}, 6, 6), got {bits.shape}; "
                           "regenerate it with scripts/make_tag_bits.py")
    bits.setflags(write=False)
    return bits


def tag_cells(tag_id: int) -> np.ndarray:
    """(8, 8) bool, True = white: the cells of tag ``tag_id`` with its black border, in image
    orientation (row 0 the tag's top edge, column 0 its left edge, as OpenCV draws it).

    Raises:
        ValueError: for an id outside [0, 587).
    """
    if isinstance(tag_id, bool) or not isinstance(tag_id, (int, np.integer)) or not 0 <= tag_id < TAG_FAMILY_SIZE:
        raise ValueError(f"tag_id: expected an integer in [0, {TAG_FAMILY_SIZE - 1}], got {tag_id!r}")
    cells = np.zeros((TAG_CELLS, TAG_CELLS), dtype=bool)
    cells[1:-1, 1:-1] = _all_bits()[int(tag_id)]
    return cells
