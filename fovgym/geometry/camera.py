"""Pinhole pan-tilt camera: projection of world points and pixel margins (pure numpy).

Frames (docs/scenarios.md, "Frames and units"): world z up; pan psi = world yaw of the optical axis; tilt tau =
elevation of the optical axis (positive up), no roll. Camera frame: Z forward, X right,
Y down. u = cx + fx X/Z, v = cy + fy Y/Z in px, u from the left edge, v from the top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from fovgym.core.deprecation import renamed


@dataclass(frozen=True)
class CameraConfig:
    """Pinhole pan-tilt camera.

    Attributes:
        h_fov: full horizontal aperture theta, rad, in (0, pi).
        v_fov: full vertical aperture phi, rad, in (0, pi).
        width, height: image size, px.
        mount_height: optical centre above the ground h_c, m.
        tilt_limits: (min, max) elevation of the optical axis, rad, within [-pi/2, pi/2].
        planning_fov: optional (theta, phi) used for planning (RNA) instead of the real
            apertures; smaller values add tolerance, as in the paper's experiment.
    """

    h_fov: float
    v_fov: float
    width: int
    height: int
    mount_height: float
    tilt_limits: tuple[float, float] = (-math.pi / 2, math.pi / 2)
    planning_fov: tuple[float, float] | None = None

    @property
    def fx(self) -> float:
        return (self.width / 2) / math.tan(self.h_fov / 2)

    @property
    def fy(self) -> float:
        return (self.height / 2) / math.tan(self.v_fov / 2)

    @property
    def cx(self) -> float:
        return self.width / 2

    @property
    def cy(self) -> float:
        return self.height / 2

    def for_planning(self) -> "CameraConfig":
        """This camera with the planning apertures (itself when none are set)."""
        if self.planning_fov is None:
            return self
        return replace(self, h_fov=self.planning_fov[0], v_fov=self.planning_fov[1], planning_fov=None)


@dataclass(frozen=True)
class CameraBatch:
    """The intrinsics of M cameras, one per pose of a batched projection: each attribute (M,)
    (px). :func:`project`, :func:`margins` and :func:`in_image` take it where they take a
    :class:`CameraConfig`, with poses (M, ...) (the batched env of a camera family)."""

    fx: np.ndarray
    fy: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    width: np.ndarray
    height: np.ndarray

    @classmethod
    def of(cls, cameras: "list[CameraConfig] | tuple[CameraConfig, ...]") -> "CameraBatch":
        return cls(*(np.array([getattr(c, k) for c in cameras], dtype=np.float64)
                     for k in ("fx", "fy", "cx", "cy", "width", "height")))

    def take(self, index: np.ndarray) -> "CameraBatch":
        """The cameras at ``index`` (an integer array)."""
        return CameraBatch(*(getattr(self, k)[index] for k in ("fx", "fy", "cx", "cy", "width", "height")))


def _per_pose(value: "float | np.ndarray") -> "float | np.ndarray":
    """A camera's value as it broadcasts over the points of each pose: a scalar as it is,
    a batch's (M,) as (M, 1)."""
    return value[:, None] if isinstance(value, np.ndarray) else value


BEHIND_PX = -1.0e6
"""Pixel coordinate given to points behind (or on) the camera plane: margins become
very negative instead of NaN or inf."""
VERY_NEGATIVE_PX = -1.0e6
"""Floor of reported smallest margins, px: best_view's margin where no tilt can put every
point in front of the camera (re-exported by :mod:`fovgym.geometry.visibility`)."""

_MIN_DEPTH = 1e-9


class Margins(NamedTuple):
    """Pixel distances of the extreme points to the image edges (px); >= 0 means inside."""

    left: np.ndarray
    right: np.ndarray
    top: np.ndarray
    bottom: np.ndarray

    def smallest(self) -> np.ndarray:
        return np.minimum(np.minimum(self.left, self.right), np.minimum(self.top, self.bottom))


def camera_axes(pan: np.ndarray | float, tilt: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-frame unit vectors (X right, Y down, Z forward) of the camera, shape (..., 3)."""
    pan = np.asarray(pan, dtype=np.float64)
    tilt = np.asarray(tilt, dtype=np.float64)
    cp, sp, ct, st = np.cos(pan), np.sin(pan), np.cos(tilt), np.sin(tilt)
    zero = np.zeros(np.broadcast(pan, tilt).shape)
    forward = np.stack([ct * cp, ct * sp, st + zero], axis=-1)
    right = np.stack([sp + zero, -cp + zero, zero], axis=-1)
    down = np.stack([st * cp, st * sp, -ct + zero], axis=-1)
    return right, down, forward


def to_camera_frame(points: np.ndarray, centre: np.ndarray, pan, tilt) -> np.ndarray:
    """Points (N, 3) in the camera frame (X, Y, Z) for one or many poses.

    ``centre`` is (3,) or (M, 3); ``pan``/``tilt`` scalars or (M,). Returns (N, 3) or (M, N, 3).
    """
    points = np.asarray(points, dtype=np.float64)
    centre = np.asarray(centre, dtype=np.float64)
    right, down, forward = camera_axes(pan, tilt)
    rel = points - centre[..., None, :]                       # (..., N, 3)
    rot = np.stack([right, down, forward], axis=-2)            # (..., 3, 3) rows = axes
    return np.einsum("...nk,...jk->...nj", rel, rot)


def project(camera: "CameraConfig | CameraBatch", points: np.ndarray, centre: np.ndarray, pan, tilt) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points (N, 3) seen from optical centre ``centre``.

    Vectorised over poses too: with ``centre`` (M, 3) and ``pan``/``tilt`` (M,) the result
    is (M, N, 2) (points (M, N, 3) give each pose its own; a :class:`CameraBatch` each pose
    its own camera). Points with depth Z <= 0 get ``BEHIND_PX`` in both coordinates.
    """
    cam = to_camera_frame(points, centre, pan, tilt)
    depth = cam[..., 2]
    front = depth > _MIN_DEPTH
    safe = np.where(front, depth, 1.0)
    fx, fy, cx, cy = (_per_pose(getattr(camera, k)) for k in ("fx", "fy", "cx", "cy"))
    u = np.where(front, cx + fx * cam[..., 0] / safe, BEHIND_PX)
    v = np.where(front, cy + fy * cam[..., 1] / safe, BEHIND_PX)
    return np.stack([u, v], axis=-1)


def margins(camera: "CameraConfig | CameraBatch", uv: np.ndarray, over: np.ndarray | None = None) -> Margins:
    """The paper's pixel distances: left = min u, right = W - max u, top = min v,
    bottom = H - max v, over the points of ``uv`` (..., N, 2). A point behind the camera
    (``BEHIND_PX``) makes all four margins very negative (about -1e6 px).

    ``over`` (..., N) bool, optional: only those points count (the camera model takes the
    margins over the detectable points); where none is left, all four are ``BEHIND_PX``."""
    uv = np.asarray(uv, dtype=np.float64)
    if uv.ndim < 2 or uv.shape[-1] != 2 or uv.shape[-2] == 0:
        raise ValueError(f"uv: expected (..., N, 2) pixel coordinates with N >= 1, got shape {uv.shape}")
    u, v = uv[..., 0], uv[..., 1]
    # Behind points carry the exact sentinel in both coordinates; a point in front that is
    # merely far off to the left must still count in max u (right = W - max u).
    behind = (u == BEHIND_PX) & (v == BEHIND_PX)
    u_hi, v_hi = np.where(behind, -BEHIND_PX, u), np.where(behind, -BEHIND_PX, v)
    if over is None:
        return Margins(left=u.min(axis=-1), right=camera.width - u_hi.max(axis=-1),
                       top=v.min(axis=-1), bottom=camera.height - v_hi.max(axis=-1))
    over = np.broadcast_to(np.asarray(over, dtype=bool), u.shape)
    some = over.any(axis=-1)
    left = np.where(over, u, np.inf).min(axis=-1)
    right = camera.width - np.where(over, u_hi, -np.inf).max(axis=-1)
    top = np.where(over, v, np.inf).min(axis=-1)
    bottom = camera.height - np.where(over, v_hi, -np.inf).max(axis=-1)
    return Margins(*(np.where(some, m, BEHIND_PX) for m in (left, right, top, bottom)))


def in_image(camera: "CameraConfig | CameraBatch", uv: np.ndarray) -> np.ndarray:
    """(..., N) bool: the points of ``uv`` (..., N, 2) that project inside the image."""
    u, v = uv[..., 0], uv[..., 1]
    return (u >= 0) & (u <= _per_pose(camera.width)) & (v >= 0) & (v <= _per_pose(camera.height))


def visible_fraction(camera: CameraConfig, uv: np.ndarray) -> np.ndarray:
    """Share of the points of ``uv`` (..., N, 2) that lie inside the image."""
    return in_image(camera, uv).mean(axis=-1)

__getattr__ = renamed(__name__, {'CameraSpec': 'CameraConfig'})
"""The 0.1 names, with a warning (:mod:`fovgym.core.deprecation`)."""
