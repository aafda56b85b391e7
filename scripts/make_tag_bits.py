"""Write ``fovgym/sim/assets/apriltag_36h11.npz``: the bits of every AprilTag 36h11 tag, from OpenCV.

The PyBullet world draws the v2 ids' marker squares as AprilTag 36h11 tags
(:mod:`fovgym.sim.tags`). The core install does not need OpenCV, so the tags' bit patterns
are shipped as a small data file that this script makes once from OpenCV's own dictionary
(``cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)`` and
``cv2.aruco.generateImageMarker``; no tag code is written by hand).

The file holds ``bits``: (587, 6, 6) uint8, 1 = white, the inner 6x6 data cells of each
tag id in image orientation (row 0 at the top, column 0 at the left of the tag as OpenCV
draws it; the tag's black border of one cell is not stored), and ``opencv_version``.

Run (needs the ``[vision]`` extra)::

    python scripts/make_tag_bits.py            # writes the file
    python scripts/make_tag_bits.py --check    # fails unless the file matches OpenCV
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "fovgym" / "sim" / "assets" / "apriltag_36h11.npz"
CELLS = 8          # 6 data cells + a one-cell black border on each side


def tag_bits_from_opencv() -> tuple[np.ndarray, str]:
    """(N, 6, 6) uint8 bits (1 = white) of every tag of OpenCV's 36h11 dictionary, and OpenCV's version."""
    import cv2

    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    count = dictionary.bytesList.shape[0]
    bits = np.zeros((count, CELLS - 2, CELLS - 2), dtype=np.uint8)
    for tag_id in range(count):
        image = cv2.aruco.generateImageMarker(dictionary, tag_id, CELLS, borderBits=1)   # one px per cell
        if image[0].any() or image[-1].any() or image[:, 0].any() or image[:, -1].any():
            raise RuntimeError(f"tag {tag_id}: OpenCV drew no black border")
        bits[tag_id] = image[1:-1, 1:-1] > 127
    return bits, cv2.__version__


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare the shipped file with OpenCV's tags")
    args = parser.parse_args(argv)
    bits, version = tag_bits_from_opencv()
    if args.check:
        shipped = np.load(OUT)["bits"]
        same = shipped.shape == bits.shape and bool((shipped == bits).all())
        print(f"{OUT}: {'matches' if same else 'DIFFERS FROM'} OpenCV {version} ({len(bits)} tags)")
        return 0 if same else 1
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT, bits=bits, opencv_version=np.array(version))
    print(f"wrote {OUT}: {len(bits)} tags of 36h11 from OpenCV {version} ({OUT.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
