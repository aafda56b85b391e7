"""Marker and ground visuals: fiducial textures with coloured feature-point dots.

A marker is a thin plate whose front face lies in the marker plane (through
``Marker.center``, facing ``Marker.normal``). Around the square of side ``Marker.size`` lies
a white quiet zone of ``QUIET_ZONE * size`` per side. The square carries one of two
drawings (:class:`MarkerStyle`, chosen by the env version and passed to
:class:`fovgym.sim.World`):

- ``pattern`` (the v0 and v1 ids, unchanged since fovgym 0.1): a black-bordered 7x7 bit
  pattern that no detector decodes; every feature point on the plate is painted as a
  saturated red disc of radius ``DOT_RADIUS * size``, whole on the corners thanks to the
  quiet zone.
- ``apriltag`` (the v2 ids): the AprilTag 36h11 tag ``Scenario.tag_ids()[i]``
  (:mod:`fovgym.sim.tags`, OpenCV's bits), its outer corners the square's corners, so the
  ``points: 4/5/9`` feature points stay where they are. A red disc of radius
  ``DOT_RADIUS * size`` marks each feature point, but only over the tag's black texels:
  the white bits and the quiet zone stay white, so the tag's light/dark pattern (what a
  detector thresholds) is the tag's own. The corner discs are quarter discs inside the black
  border, the edge midpoints' (``points: 9``) half discs, the centre point's the parts that
  fall on black cells. ``tests/sim/test_tags.py`` checks that OpenCV decodes the tags and finds
  their corners within 1 px of the projection.

Feature points off the plate get a small red sphere instead.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass
from enum import Enum

import numpy as np

from fovgym.geometry.scenario import PLATE_QUIET_ZONE, PLATE_THICKNESS, Marker
from fovgym.sim.tags import TAG_CELLS, TAG_FAMILY, tag_cells

QUIET_ZONE = PLATE_QUIET_ZONE   # quiet-zone width per side, in units of the marker size
DOT_RADIUS = 0.05        # feature-point disc radius, in units of the marker size
THICKNESS = PLATE_THICKNESS     # m, plate thickness behind the marker plane
TEXTURE_PX = 512         # texture side, px
FACE_GRID = 8            # front face subdivided into FACE_GRID^2 quads (accurate texturing)
DOT_RGB = (255, 0, 0)
_WHITE_UV = (0.5 / TEXTURE_PX, 0.5 / TEXTURE_PX)   # a quiet-zone texel for the plate's edges


TEXTURE_VERSION = 1     # bump when the texture drawing changes (cache key)
TAG_TEXTURE_VERSION = 1  # the same for the AprilTag drawing (its own key, so v0/v1 textures stay)
TAG_WHITE = 255          # grey level of the tags' white cells and quiet zone (paper white; the pattern's is 235)


class MarkerStyle(str, Enum):
    """What a marker square shows: ``pattern`` (v0, v1: a made-up bit pattern) or
    ``apriltag`` (v2: an AprilTag 36h11 tag that OpenCV decodes)."""

    PATTERN = "pattern"
    APRILTAG = "apriltag"

    @classmethod
    def parse(cls, value: "str | MarkerStyle", name: str = "marker_style") -> "MarkerStyle":
        try:
            return cls(value)
        except ValueError:
            allowed = ", ".join(repr(c.value) for c in cls)
            raise ValueError(f"{name}: expected one of {allowed}, got {value!r}") from None


@dataclass(frozen=True)
class MarkerVisual:
    """Everything needed to build one marker body.

    Attributes:
        size: side of the fiducial square, m.
        half_side: half of the plate's side (square plus quiet zone), m.
        dots: (K, 2) plate coordinates (a along u, b along w), m, of the feature points
            on the front face (u, w from :meth:`Marker.axes`).
        off_plate: (J, 3) feature points not on the front face, world frame, m.
        orientation: (x, y, z, w) quaternion of the plate frame (x = u, y = w, z = n).
        seed: picks the bit pattern (``pattern`` style).
        style: the drawing of the square (:class:`MarkerStyle`).
        tag_id: the AprilTag 36h11 id (``apriltag`` style).
    """

    size: float
    half_side: float
    dots: np.ndarray
    off_plate: np.ndarray
    orientation: tuple[float, float, float, float]
    seed: int
    style: MarkerStyle = MarkerStyle.PATTERN
    tag_id: int = 0

    def texture_key(self) -> str:
        """A string that determines :meth:`texture` completely (for the file cache)."""
        dots = ",".join(f"{a:.6f}:{b:.6f}" for a, b in self.dots)
        if self.style is MarkerStyle.APRILTAG:
            return (f"marker-texture-apriltag{TAG_FAMILY} v{TAG_TEXTURE_VERSION} px={TEXTURE_PX} "
                    f"size={self.size!r} half={self.half_side!r} dot={DOT_RADIUS} rgb={DOT_RGB} "
                    f"white={TAG_WHITE} tag={self.tag_id} dots={dots}")
        return (f"marker-texture v{TEXTURE_VERSION} px={TEXTURE_PX} size={self.size!r} "
                f"half={self.half_side!r} dot={DOT_RADIUS} rgb={DOT_RGB} seed={self.seed} dots={dots}")

    def texture(self) -> np.ndarray:
        """(TEXTURE_PX, TEXTURE_PX, 3) uint8; row 0 is the plate's +w edge, column 0 its -u edge."""
        if self.style is MarkerStyle.APRILTAG:
            tex = _tag_texture(self.size, self.half_side, self.tag_id)
            black = tex[:, :, 0] < 128
            _paint_dots(tex, self.half_side, self.dots, DOT_RADIUS * self.size, where=black)
            return tex
        tex = _fiducial_texture(self.size, self.half_side, self.seed)
        _paint_dots(tex, self.half_side, self.dots, DOT_RADIUS * self.size)
        return tex


def marker_visual(marker: Marker, pattern_seed: int, style: "MarkerStyle | str" = MarkerStyle.PATTERN,
                  tag_id: int = 0) -> MarkerVisual:
    """Plate size, dots and orientation of ``marker``; ``pattern_seed`` picks the bits of the
    ``pattern`` style, ``tag_id`` the AprilTag 36h11 tag of the ``apriltag`` style."""
    u, w = marker.axes()
    n = marker.normal
    half = marker.plate_half_side
    pts = marker.feature_points()
    rel = pts - marker.center
    a, b, depth = rel @ u, rel @ w, rel @ n
    on = (np.abs(depth) < 2e-3) & (np.abs(a) <= half) & (np.abs(b) <= half)
    return MarkerVisual(size=float(marker.size), half_side=float(half), dots=np.column_stack([a[on], b[on]]),
                        off_plate=pts[~on], orientation=quaternion_from_matrix(np.column_stack([u, w, n])),
                        seed=int(pattern_seed), style=MarkerStyle.parse(style), tag_id=int(tag_id))


def _texel_coords(half: float) -> tuple[np.ndarray, np.ndarray]:
    """Plate coordinates (a along u, b along w), m, of the texel centres; arrays (N, N)."""
    centres = (np.arange(TEXTURE_PX) + 0.5) / TEXTURE_PX * 2 * half - half
    a = np.broadcast_to(centres[None, :], (TEXTURE_PX, TEXTURE_PX))
    b = np.broadcast_to(-centres[:, None], (TEXTURE_PX, TEXTURE_PX))
    return a, b


def _fiducial_texture(size: float, half: float, seed: int) -> np.ndarray:
    a, b = _texel_coords(half)
    cell = size / 7
    i = np.floor((a + size / 2) / cell).astype(int)
    j = np.floor((b + size / 2) / cell).astype(int)
    inside = (i >= 0) & (i < 7) & (j >= 0) & (j < 7)
    bits = np.random.default_rng(seed).integers(0, 2, size=(7, 7)).astype(bool)
    bits[0, :] = bits[-1, :] = bits[:, 0] = bits[:, -1] = False        # black border
    white = ~inside | bits[np.clip(i, 0, 6), np.clip(j, 0, 6)]
    tex = np.where(white, 235, 20).astype(np.uint8)
    return np.repeat(tex[:, :, None], 3, axis=2)


def _tag_texture(size: float, half: float, tag_id: int) -> np.ndarray:
    """The AprilTag ``tag_id`` on the square of side ``size`` (its outer corners the square's),
    white quiet zone around it; row 0 the +w edge, so the tag's top edge is the plate's +w side
    and its left edge the -u side (seen from the front, u points right and w up)."""
    a, b = _texel_coords(half)
    cell = size / TAG_CELLS
    col = np.floor((a + size / 2) / cell).astype(int)
    row = np.floor((size / 2 - b) / cell).astype(int)
    inside = (row >= 0) & (row < TAG_CELLS) & (col >= 0) & (col < TAG_CELLS)
    cells = tag_cells(tag_id)
    white = ~inside | cells[np.clip(row, 0, TAG_CELLS - 1), np.clip(col, 0, TAG_CELLS - 1)]
    tex = np.where(white, TAG_WHITE, 20).astype(np.uint8)
    return np.repeat(tex[:, :, None], 3, axis=2)


def _paint_dots(tex: np.ndarray, half: float, dots: np.ndarray, radius: float,
                where: np.ndarray | None = None) -> None:
    """Paint a DOT_RGB disc of ``radius`` m at each plate point ``dots`` (K, 2) m; with
    ``where`` ((N, N) bool) only over those texels."""
    ta, tb = _texel_coords(half)
    for a, b in dots:
        disc = (ta - a) ** 2 + (tb - b) ** 2 <= radius**2
        tex[disc if where is None else disc & where] = DOT_RGB


def plate_mesh(half: float) -> tuple[list, list, list, list]:
    """Vertices, triangle indices, uvs and normals of the plate in its own frame.

    The front face (z = 0, normal +z) spans the texture and is subdivided so the
    renderer's texture interpolation stays accurate; the back and the rim (z in
    [-THICKNESS, 0]) sample a quiet-zone texel.
    """
    verts: list[list[float]] = []
    uvs: list[list[float]] = []
    normals: list[list[float]] = []
    idx: list[int] = []
    g = FACE_GRID
    for r in range(g + 1):
        for c in range(g + 1):
            x = -half + 2 * half * c / g
            y = -half + 2 * half * r / g
            verts.append([x, y, 0.0])
            uvs.append([c / g, r / g])
            normals.append([0.0, 0.0, 1.0])
    for r in range(g):
        for c in range(g):
            k = r * (g + 1) + c
            idx += [k, k + 1, k + g + 2, k, k + g + 2, k + g + 1]
    t = THICKNESS
    quads = [  # (corners counter-clockwise seen from outside, outward normal)
        ([[-half, -half, -t], [-half, half, -t], [half, half, -t], [half, -half, -t]], [0, 0, -1]),
        ([[-half, -half, -t], [half, -half, -t], [half, -half, 0], [-half, -half, 0]], [0, -1, 0]),
        ([[half, half, -t], [-half, half, -t], [-half, half, 0], [half, half, 0]], [0, 1, 0]),
        ([[half, -half, -t], [half, half, -t], [half, half, 0], [half, -half, 0]], [1, 0, 0]),
        ([[-half, half, -t], [-half, -half, -t], [-half, -half, 0], [-half, half, 0]], [-1, 0, 0]),
    ]
    for corners, normal in quads:
        k = len(verts)
        verts += corners
        uvs += [list(_WHITE_UV)] * 4
        normals += [list(map(float, normal))] * 4
        idx += [k, k + 1, k + 2, k, k + 2, k + 3]
    return verts, idx, uvs, normals


def grid_texture(px: int = 64, line: int = 2) -> np.ndarray:
    """A light floor tile with a darker border, (px, px, 3) uint8."""
    tex = np.full((px, px, 3), 190, np.uint8)
    tex[:line] = tex[-line:] = 150
    tex[:, :line] = tex[:, -line:] = 150
    return tex


def ground_mesh(bounds: tuple[float, float, float, float], tile: float = 1.0) -> tuple[list, list, list, list]:
    """A tiled floor mesh at z = 0 over ``bounds`` (xmin, ymin, xmax, ymax), m; each tile maps the full texture."""
    xmin, ymin, xmax, ymax = bounds
    nx = max(1, math.ceil((xmax - xmin) / tile))
    ny = max(1, math.ceil((ymax - ymin) / tile))
    verts: list[list[float]] = []
    uvs: list[list[float]] = []
    idx: list[int] = []
    for i in range(nx):
        for j in range(ny):
            x0, y0 = xmin + i * tile, ymin + j * tile
            k = len(verts)
            verts += [[x0, y0, 0.0], [x0 + tile, y0, 0.0], [x0 + tile, y0 + tile, 0.0], [x0, y0 + tile, 0.0]]
            uvs += [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
            idx += [k, k + 1, k + 2, k, k + 2, k + 3]
    normals = [[0.0, 0.0, 1.0]] * len(verts)
    return verts, idx, uvs, normals


def obj_bytes(verts: list, idx: list, uvs: list, normals: list) -> bytes:
    """A Wavefront OBJ of one mesh (per-vertex uv and normal; triangles ``idx``, 0-based).

    Meshes go to PyBullet as files: ``createVisualShape(vertices=...)`` leaks about
    0.3 MB per call in pybullet 3.2.7 (measured over 100 connect/disconnect cycles).
    """
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in verts]
    lines += [f"vt {a!r} {b!r}" for a, b in uvs]
    lines += [f"vn {x!r} {y!r} {z!r}" for x, y, z in normals]
    for k in range(0, len(idx), 3):
        a, b, c = (i + 1 for i in idx[k:k + 3])
        lines.append(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")
    return ("\n".join(lines) + "\n").encode()


def quaternion_from_matrix(rot: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) unit quaternion of a 3x3 rotation matrix."""
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2 * math.sqrt(tr + 1)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    else:
        k = int(np.argmax(np.diag(m)))
        i, j = (k + 1) % 3, (k + 2) % 3
        s = 2 * math.sqrt(1 + m[k, k] - m[i, i] - m[j, j])
        v = [0.0, 0.0, 0.0]
        v[k] = s / 4
        v[i] = (m[i, k] + m[k, i]) / s
        v[j] = (m[j, k] + m[k, j]) / s
        q = (v[0], v[1], v[2], (m[j, i] - m[i, j]) / s)
    norm = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / norm) for c in q)  # type: ignore[return-value]


def png_bytes(rgb: np.ndarray) -> bytes:
    """Encode an (H, W, 3) uint8 image as PNG (8-bit RGB, no filtering)."""
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb: expected an (H, W, 3) uint8 array, got {rgb.dtype} {rgb.shape}")
    h, w, _ = rgb.shape
    rows = np.concatenate([np.zeros((h, 1), np.uint8), rgb.reshape(h, 3 * w)], axis=1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b""))
