"""OpenCV as the detector: AprilTag 36h11 detection, the tags' poses from PnP, their errors.

This module needs OpenCV, the optional extra ``[vision]`` (``pip install 'fovgym[vision]'``,
``opencv-python-headless>=4.8``); it imports it on first use and raises an ImportError that
says so when it is missing. It writes no detector and no PnP of its own:

- :func:`detect_tags` runs ``cv2.aruco.ArucoDetector`` with ``DICT_APRILTAG_36h11`` and
  OpenCV's default detector parameters except the corner refinement,
  ``CORNER_REFINE_APRILTAG`` (the AprilTag library's edge refinement). Measured on 72 views
  of the shipped scenarios (98 tags): the largest corner error per tag has median 0.96 px
  and maximum 1.45 px with it, against median 0.83 px but 3 tags beyond 2 px (up to 6.8 px)
  with ``CORNER_REFINE_SUBPIX`` (the same without refinement): there the lit quiet zone,
  darker than the white sky behind it, joined the tag's contour and a corner went to the
  plate's corner. It costs ~8 ms per frame of these cameras against ~2 ms;
- :func:`estimate_pose` runs ``cv2.solvePnP(..., flags=cv2.SOLVEPNP_IPPE_SQUARE)``;
- :func:`corner_errors` and :func:`pose_error` compare both with the ground truth:
  the corners projected by :func:`fovgym.geometry.camera.project` and the pose of the marker
  in the camera frame (:func:`true_tag_pose`).

Frames and units. Pixels: fovgym's convention (:mod:`fovgym.geometry.camera`: u from the
left edge, v from the top, pixel column ``col`` spans u in [col, col + 1)), which is the
convention of the corners from OpenCV's AprilTag refinement (:data:`OPENCV_PIXEL_OFFSET`).
Camera frame: X right, Y down, Z forward (the same in fovgym and OpenCV). Tag frame:
origin at the marker's centre, x = the marker's u axis (right, seen from the front), y = w
(up), z = the normal n (out of the front face), m; the tag's corners in the order OpenCV
returns them, top-left, top-right, bottom-right, bottom-left, are (-s/2, s/2), (s/2, s/2),
(s/2, -s/2), (-s/2, -s/2) for the side s = ``Marker.size`` (the tag's outer black border).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from fovgym.geometry.camera import CameraConfig, camera_axes, project

if TYPE_CHECKING:
    from fovgym.geometry.scenario import Marker, Scenario

VISION_HINT = ("fovgym.sim.detector needs OpenCV: install the [vision] extra, pip install 'fovgym[vision]' "
               "(opencv-python-headless>=4.8)")
OPENCV_PIXEL_OFFSET = 0.0
"""px added to the corners OpenCV returns to get fovgym's pixel convention (pixel ``col`` spans
[col, col + 1)). OpenCV's contour corners (no refinement, ``CORNER_REFINE_SUBPIX``) put pixel
centres at integers: measured against the projection on 12 renders, they sit (-0.48, -0.51)
px off on average, and need +0.5. The AprilTag refinement used here returns them in fovgym's
convention already: (+0.08, +0.01) px on average, spread 0.30 / 0.25 px; so nothing is added."""
TAG_ORDER = (3, 2, 1, 0)
"""``Marker.corners()`` (bottom-left, bottom-right, top-right, top-left in the u, w axes)
taken in this order gives the tag's corners as OpenCV returns them (TL, TR, BR, BL)."""


def cv2_module() -> Any:
    """OpenCV's ``cv2`` module; ImportError naming the ``[vision]`` extra when it is missing."""
    try:
        import cv2
    except ImportError as exc:
        raise ImportError(VISION_HINT) from exc
    if not hasattr(cv2, "aruco") or not hasattr(cv2.aruco, "ArucoDetector"):
        raise ImportError(f"{VISION_HINT}; the installed OpenCV {cv2.__version__} has no cv2.aruco.ArucoDetector")
    return cv2


@lru_cache(maxsize=1)
def _detector() -> Any:
    cv2 = cv2_module()
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_APRILTAG
    return cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11), params)


@dataclass(frozen=True)
class TagDetection:
    """One tag found in an image.

    Attributes:
        tag_id: its AprilTag 36h11 id.
        corners: (4, 2) float64 pixel coordinates (u, v), fovgym's convention, of its outer
            corners: top-left, top-right, bottom-right, bottom-left of the tag.
    """

    tag_id: int
    corners: np.ndarray


def detect_tags(image: np.ndarray) -> list[TagDetection]:
    """The AprilTag 36h11 tags OpenCV finds in ``image``, sorted by id.

    Args:
        image: (H, W, 3) uint8 RGB (as :meth:`fovgym.sim.World.render_camera` and
            ``FovNavEnv.camera_image()`` return it) or (H, W) uint8 grey.

    Raises:
        ValueError: for another shape or dtype; ImportError without OpenCV.
    """
    cv2 = cv2_module()
    arr = np.asarray(image)
    if arr.dtype != np.uint8 or not (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] == 3)):
        raise ValueError(f"image: expected an (H, W, 3) RGB or (H, W) grey uint8 array, got {arr.dtype} {arr.shape}")
    grey = cv2.cvtColor(np.ascontiguousarray(arr), cv2.COLOR_RGB2GRAY) if arr.ndim == 3 else arr
    corners, ids, _ = _detector().detectMarkers(grey)
    if ids is None:
        return []
    found = [TagDetection(int(i), np.asarray(c, dtype=np.float64).reshape(4, 2) + OPENCV_PIXEL_OFFSET)
             for i, c in zip(ids.reshape(-1), corners)]
    return sorted(found, key=lambda d: d.tag_id)


def detect_markers(image: np.ndarray, scenario: "Scenario") -> dict[int, TagDetection]:
    """The scenario's markers OpenCV finds in ``image``: marker index -> its detection (the
    tag ids of ``scenario.tag_ids()``; tags of other ids are left out)."""
    index = {tag: i for i, tag in enumerate(scenario.tag_ids())}
    return {index[d.tag_id]: d for d in detect_tags(image) if d.tag_id in index}


@dataclass(frozen=True)
class TagPose:
    """A tag's pose in the camera frame: ``camera_point = rotation @ tag_point + translation``.

    Attributes:
        rotation: (3, 3) rotation from the tag frame to the camera frame.
        translation: (3,) the tag's centre in the camera frame, m.
    """

    rotation: np.ndarray
    translation: np.ndarray

    @property
    def distance(self) -> float:
        """Distance of the tag's centre from the optical centre, m."""
        return float(np.linalg.norm(self.translation))

    @property
    def view_angle(self) -> float:
        """Angle between the tag's normal and the direction from its centre to the camera, rad."""
        normal = self.rotation[:, 2]
        return float(math.acos(np.clip(-normal @ self.translation / max(self.distance, 1e-12), -1.0, 1.0)))


def tag_object_points(tag_size: float) -> np.ndarray:
    """(4, 3) the tag's corners TL, TR, BR, BL in the tag frame, m (``SOLVEPNP_IPPE_SQUARE``'s order)."""
    h = tag_size / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def camera_matrix(camera: CameraConfig) -> np.ndarray:
    """(3, 3) pinhole intrinsics of ``camera`` (px, fovgym's pixel convention)."""
    return np.array([[camera.fx, 0.0, camera.cx], [0.0, camera.fy, camera.cy], [0.0, 0.0, 1.0]])


def estimate_pose(corners: np.ndarray, camera: CameraConfig, tag_size: float) -> TagPose:
    """The tag's pose in the camera frame from its four corners, by OpenCV's square-tag PnP
    (``cv2.solvePnP`` with ``SOLVEPNP_IPPE_SQUARE``, no lens distortion).

    Args:
        corners: (4, 2) px, top-left, top-right, bottom-right, bottom-left (as
            :attr:`TagDetection.corners`), fovgym's pixel convention.
        camera: the camera at the image's resolution (``World.camera_at(width)``, or the
            scenario's camera for full-resolution images).
        tag_size: the side of the tag's outer black border, m (``Marker.size``).

    Raises:
        ValueError: for corners not (4, 2) finite, a non-positive ``tag_size``, or when
            OpenCV finds no solution.
    """
    cv2 = cv2_module()
    pts = np.asarray(corners, dtype=np.float64)
    if pts.shape != (4, 2) or not np.isfinite(pts).all():
        raise ValueError(f"corners: expected (4, 2) finite pixel coordinates, got shape {pts.shape}")
    if not (isinstance(tag_size, (int, float)) and math.isfinite(tag_size) and tag_size > 0):
        raise ValueError(f"tag_size: expected a positive number (m), got {tag_size!r}")
    ok, rvec, tvec = cv2.solvePnP(tag_object_points(float(tag_size)), pts, camera_matrix(camera), None,
                                  flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not ok:
        raise ValueError(f"corners: cv2.solvePnP found no pose for {pts.tolist()}")
    rotation, _ = cv2.Rodrigues(rvec)
    return TagPose(rotation=np.asarray(rotation, dtype=np.float64), translation=np.asarray(tvec, dtype=np.float64)
                   .reshape(3))


def true_tag_pose(marker: "Marker", centre: np.ndarray, pan: float, tilt: float) -> TagPose:
    """The marker's true pose in the camera frame of the optical centre ``centre`` (3,), world
    m, looking at world yaw ``pan`` and elevation ``tilt``, rad (no roll; as ``RobotState``)."""
    right, down, forward = camera_axes(pan, tilt)
    world_to_camera = np.stack([right, down, forward])
    u, w = marker.axes()
    rotation = world_to_camera @ np.column_stack([u, w, marker.normal])
    return TagPose(rotation=rotation, translation=world_to_camera @ (marker.center - np.asarray(centre, float)))


def projected_corners(marker: "Marker", camera: CameraConfig, centre: np.ndarray, pan: float,
                      tilt: float) -> np.ndarray:
    """(4, 2) px: the marker's tag corners TL, TR, BR, BL by :func:`fovgym.geometry.camera.project`."""
    return project(camera, marker.corners()[list(TAG_ORDER)], np.asarray(centre, float), pan, tilt)


def corner_errors(corners: np.ndarray, marker: "Marker", camera: CameraConfig, centre: np.ndarray,
                  pan: float, tilt: float) -> np.ndarray:
    """(4,) px: distance of each detected corner (TL, TR, BR, BL) from its projection."""
    truth = projected_corners(marker, camera, centre, pan, tilt)
    return np.linalg.norm(np.asarray(corners, dtype=np.float64) - truth, axis=1)


def pose_error(estimate: TagPose, truth: TagPose) -> tuple[float, float]:
    """(translation error, m; rotation error, rad): the distance between the two tag centres
    and the angle of the rotation ``estimate.rotation @ truth.rotation.T``."""
    dt = float(np.linalg.norm(estimate.translation - truth.translation))
    rel = estimate.rotation @ truth.rotation.T
    return dt, float(math.acos(np.clip((np.trace(rel) - 1.0) / 2.0, -1.0, 1.0)))
