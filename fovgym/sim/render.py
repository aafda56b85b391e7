"""OpenGL matrices for PyBullet's renderer from the pinhole camera model.

PyBullet takes 4x4 matrices as 16 floats in column-major order. The camera link's frame
is x = optical axis, y = left, z = up (at zero roll); OpenGL's eye frame is x right,
y up, looking along -z.
"""

from __future__ import annotations

from dataclasses import replace

from fovgym.geometry.scenario import CameraConfig

NEAR = 0.01   # m
FAR = 100.0   # m


def camera_at_resolution(camera: CameraConfig, width: int, height: int | None = None) -> CameraConfig:
    """``camera`` with the image size (width, height), px; the apertures are unchanged,
    so fx, fy, cx, cy scale with the size. ``height=None`` keeps the aspect ratio."""
    if isinstance(width, bool) or not isinstance(width, int) or width < 1:
        raise ValueError(f"width: expected a positive int (px), got {width!r}")
    if height is None:
        height = max(1, round(width * camera.height / camera.width))
    elif isinstance(height, bool) or not isinstance(height, int) or height < 1:
        raise ValueError(f"height: expected a positive int (px) or None, got {height!r}")
    return replace(camera, width=width, height=height)


TINY_RENDERER_SHIFT = (-0.5, 0.5)
"""(du, dv) px added to the principal point for ER_TINY_RENDERER. It samples pixel
(col, row) at raster point (col, h - 1 - row) rather than at the pixel centre
(col + 0.5, row + 0.5) of the pixel convention (docs/scenarios.md) (pixel col spans u in [col, col + 1));
measured: without the shift, dots land (+0.5, -0.5) px off the pinhole projection."""


def projection_matrix(camera: CameraConfig, near: float = NEAR, far: float = FAR,
                      shift: tuple[float, float] = TINY_RENDERER_SHIFT) -> tuple[float, ...]:
    """Column-major OpenGL projection with exactly the pinhole intrinsics of ``camera``.

    Maps u = cx + fx X/Z, v = cy + fy Y/Z (camera frame X right, Y down, Z forward) to
    the image of size (width, height), u and v from the left and top edges, px.
    ``shift`` corrects the renderer's pixel-centre convention (see TINY_RENDERER_SHIFT).
    """
    w, h = camera.width, camera.height
    sx = 2.0 * camera.fx / w
    sy = 2.0 * camera.fy / h
    ox = 1.0 - 2.0 * (camera.cx + shift[0]) / w
    oy = 2.0 * (camera.cy + shift[1]) / h - 1.0
    a = -(far + near) / (far - near)
    b = -2.0 * far * near / (far - near)
    # rows of P: [sx 0 ox 0], [0 sy oy 0], [0 0 a b], [0 0 -1 0]; emitted column by column
    return (sx, 0.0, 0.0, 0.0,
            0.0, sy, 0.0, 0.0,
            ox, oy, a, -1.0,
            0.0, 0.0, b, 0.0)


def view_matrix(position, rotation) -> tuple[float, ...]:
    """Column-major OpenGL view matrix of a camera link.

    Args:
        position: (3,) optical centre, world frame, m.
        rotation: 3x3 row-major rotation (9 floats, as ``getMatrixFromQuaternion``) of
            the link frame (x forward, y left, z up) in the world.
    """
    m = rotation
    fwd = (m[0], m[3], m[6])
    left = (m[1], m[4], m[7])
    up = (m[2], m[5], m[8])
    right = (-left[0], -left[1], -left[2])
    back = (-fwd[0], -fwd[1], -fwd[2])
    px, py, pz = position
    rows = (right, up, back)
    t = [-(r[0] * px + r[1] * py + r[2] * pz) for r in rows]
    return (right[0], up[0], back[0], 0.0,
            right[1], up[1], back[1], 0.0,
            right[2], up[2], back[2], 0.0,
            t[0], t[1], t[2], 1.0)
