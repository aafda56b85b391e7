"""Best pan/tilt for a set of points: maximise the smallest pixel margin.

Method (exact up to the solver tolerances, no grid guess):

For a fixed pan psi, write each point's offset from the optical centre in the vertical
plane of the optical axis: forward f = h cos(beta - psi), lateral l = h sin(beta - psi),
height z, with h the horizontal distance and beta the point's azimuth. With
eta = atan2(z, f) (elevation in that plane) and R = hypot(f, z), the tilt tau gives

    u - cx = -fx * l / (R cos(eta - tau)),      v - cy = -fy * tan(eta - tau),

so the point's smallest margin is
``m(tau) = min(cx - fx q sec(eta - tau), cy - fy |tan(eta - tau)|)`` with ``q = |l| / R``.
Both terms are concave in tau wherever cos(eta - tau) > 0 (sec and ``|tan|`` are convex
there), hence ``min_i m_i(tau)`` is concave, and its maximum over the tilt limits is
solved exactly rather than by blind bisection: a bracket with the margin rising at one
end and falling at the other holds it (from a warm start between the tilts of
neighbouring pans, else a few halvings); the active terms at the two ends cross at the
maximum, found by Newton steps; and a certificate proves it (each term lies below its
tangent line, so the larger of the two crossing terms' values bounds the optimum:
certified to 1e-3 px). Where a third term is lower at the crossing, the bracket shrinks
to that point and the crossing is recomputed; answers still uncertified are bisected to
~1e-6 rad. A pan next to a solved one first tries that solution's two terms (or its tilt
limit): one evaluation when the certificate holds there too. The outer problem over the
pan is one-dimensional: a coarse scan of 20 pans over the whole circle (under a steep
tilt the pan acts almost like a roll of the image, so the best pan can lie far from the
points' azimuths), then around the best sample, and the best other local maximum of the
scan where there is one, a triple of pans one scan step apart is refined by evaluating
the two pans halfway to its ends and keeping the best inner one with its neighbours, down
to 1e-5 rad. The pan search is not a proof of global optimality; it is checked against a
dense brute-force search over the whole circle (:func:`fovgym.testing.brute_force.brute_force_margin`,
tests/geometry/test_visibility.py: within 0.5 px on 220 random cases).

The solve runs as one compiled loop per centre (:mod:`fovgym.geometry.view_kernel`, numba),
so a centre's answer does not depend on the batch it comes in. The reported margin comes
from :func:`fovgym.geometry.camera.project` at the returned pose. Speeds: ``fovgym bench
geometry`` and docs/results.md ("Geometry benchmarks").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fovgym.geometry.camera import VERY_NEGATIVE_PX, CameraConfig, margins, project
from fovgym.geometry.detection import detectable  # noqa: F401  (which points can be seen at all: fovgym.geometry.detection)

BEST_VIEW_VERSION = 4
"""Bump whenever best_view's answers change: the disk caches of what is computed from it
(exact regions, best-view fields) key on it, so older entries are recomputed, not reused.
2: float32 per-tilt passes and 10 scan halvings per pan-scan sample.
3: certified Newton polish of the tilt, pan refined by halving triples (no golden section).
4: the compiled solve (float64 throughout, two new pans per halving for every batch size,
tilts first tried from the neighbouring pan's certifying terms)."""


@dataclass
class BestView:
    """Per optical centre (arrays of length M): world pan psi and tilt tau (rad) of the
    best view, its smallest pixel margin (px) and ``feasible = margin >= 0``."""

    pan: np.ndarray
    tilt: np.ndarray
    margin: np.ndarray
    feasible: np.ndarray


def hull_vertices(points: np.ndarray) -> np.ndarray:
    """The points that are vertices of their convex hull (all of them if in doubt).

    Margins are ratios of linear functions of a point's coordinates (X/Z, Y/Z), so over a
    convex set their extremes sit at vertices: interior points, such as a marker's centre
    or the middle of its 3x3 grid, can never be the binding ones and are dropped.
    The last few answers are remembered (qhull costs ~0.2 ms, a one-centre call ~1 ms).
    """
    key = (points.shape, points.tobytes())
    hit = _HULLS.get(key)
    if hit is None:
        hit = np.array(_hull_vertices(points))          # a copy: the caller's array stays writable
        hit.setflags(write=False)
        if len(_HULLS) >= 16:
            _HULLS.pop(next(iter(_HULLS)))
        _HULLS[key] = hit
    return hit


_HULLS: dict[tuple, np.ndarray] = {}


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    if len(points) <= 4:
        return points
    centred = points - points.mean(axis=0)
    _, sing, vt = np.linalg.svd(centred, full_matrices=False)
    rank = int(np.sum(sing > 1e-9 * max(sing[0], 1e-300)))
    if rank <= 1:
        along = centred @ vt[0]
        return points[[int(np.argmin(along)), int(np.argmax(along))]]
    from scipy.spatial import ConvexHull, QhullError  # here: scipy.spatial costs ~0.4 s to import

    try:
        hull = ConvexHull(centred @ vt[:rank].T)
    except QhullError:
        return points
    return points[np.sort(hull.vertices)]


def best_view(camera: CameraConfig, points: np.ndarray, centres: np.ndarray) -> BestView:
    """Pan and tilt that maximise the smallest of the four pixel margins.

    Args:
        camera: the camera (apertures, image size, tilt limits; pan is unlimited).
        points: (N, 3) world feature points, m.
        centres: (M, 3) world optical centres, m (a single (3,) centre is accepted).

    Returns:
        :class:`BestView` with arrays of length M.
    """
    check_camera(camera)
    points = as_float_array(points, "points", "an (N, 3) array of world points")
    centres = as_float_array(centres, "centres", "an (M, 3) array of optical centres")
    if centres.ndim == 1:
        centres = centres[None, :]
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points: expected an (N, 3) array of world points, got shape {points.shape}")
    if centres.ndim != 2 or centres.shape[1] != 3:
        raise ValueError(f"centres: expected an (M, 3) array of optical centres, got shape {centres.shape}")
    if points.shape[0] == 0:
        raise ValueError("points: expected at least one feature point, got an empty array")
    for name, array in (("points", points), ("centres", centres)):
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name}: expected finite coordinates, got NaN or inf")
    m = centres.shape[0]
    if m == 0:
        empty = np.zeros(0)
        return BestView(empty, empty, empty, np.zeros(0, dtype=bool))
    from fovgym.geometry import view_kernel  # numba: imported on the first solve, not with fovgym

    hull = np.ascontiguousarray(hull_vertices(points))
    pan, tilt, solved = np.empty(m), np.empty(m), np.empty(m)
    view_kernel.best_views(hull, np.ascontiguousarray(centres),
                           np.array([camera.cx, camera.cy, camera.fx, camera.fy]),
                           np.array(camera.tilt_limits, dtype=np.float64), pan, tilt, solved)
    pan = np.arctan2(np.sin(pan), np.cos(pan))
    margin = _margin_at(camera, points, centres, pan, tilt)
    return BestView(pan=pan, tilt=tilt, margin=margin, feasible=margin >= 0.0)


def as_float_array(value, name: str, expected: str) -> np.ndarray:
    """``value`` as a float64 array, or a ValueError naming the argument ``name``.

    numpy's own messages for strings, ragged lists or complex numbers name no argument."""
    try:
        array = np.asarray(value)
        if np.iscomplexobj(array):
            raise ValueError("complex values")
        return array.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected {expected} of real numbers, got {type(value).__name__} "
                         f"that is not one ({exc})") from None


def check_camera(camera: object, name: str = "camera") -> None:
    """Raise ValueError unless ``camera`` is a usable :class:`CameraConfig`.

    CameraConfig itself is a plain dataclass (load_scenario validates the YAML); one built
    by hand with a zero aperture would otherwise fail deep inside the projection."""
    if not isinstance(camera, CameraConfig):
        raise ValueError(f"{name}: expected a fovgym.CameraConfig (e.g. load_scenario(...).camera), "
                         f"got {type(camera).__name__}")
    for key in ("h_fov", "v_fov"):
        fov = getattr(camera, key)
        if not (isinstance(fov, (int, float, np.integer, np.floating)) and 0.0 < fov < np.pi):
            raise ValueError(f"{name}.{key}: expected an aperture in (0, pi) rad, got {fov!r}")
    for key in ("width", "height"):
        size = getattr(camera, key)
        if not (isinstance(size, (int, np.integer)) and not isinstance(size, bool) and size >= 1):
            raise ValueError(f"{name}.{key}: expected an image size >= 1 px, got {size!r}")
    if not (np.isfinite(camera.fx) and np.isfinite(camera.fy)):
        raise ValueError(f"{name}: expected finite focal lengths, got fx={camera.fx}, fy={camera.fy} "
                         "(aperture too small)")
    lo, hi = camera.tilt_limits
    if not (np.isfinite(lo) and np.isfinite(hi) and -np.pi / 2 - 1e-9 <= lo <= hi <= np.pi / 2 + 1e-9):
        raise ValueError(f"{name}.tilt_limits: expected (min, max) with -pi/2 <= min <= max <= pi/2, "
                         f"got {camera.tilt_limits!r}")


def _margin_at(camera: CameraConfig, points: np.ndarray, centres: np.ndarray,
               pan: np.ndarray, tilt: np.ndarray) -> np.ndarray:
    """Smallest margin (px) from the projection itself, floored at VERY_NEGATIVE_PX."""
    uv = project(camera, points, centres, pan, tilt)
    return np.maximum(margins(camera, uv).smallest(), VERY_NEGATIVE_PX)
