"""Best pan/tilt for a set of points: maximise the smallest pixel margin (pure numpy).

Method (exact up to the bisection tolerances, no grid guess):

For a fixed pan psi, write each point's offset from the optical centre in the vertical
plane of the optical axis: forward f = h cos(beta - psi), lateral l = h sin(beta - psi),
height z, with h the horizontal distance and beta the point's azimuth. With
eta = atan2(z, f) (elevation in that plane) and R = hypot(f, z), the tilt tau gives

    u - cx = -fx * l / (R cos(eta - tau)),      v - cy = -fy * tan(eta - tau),

so the point's smallest margin is
``m(tau) = min(cx - fx q sec(eta - tau), cy - fy |tan(eta - tau)|)`` with q = |l| / R.
Both terms are concave in tau wherever cos(eta - tau) > 0 (sec and |tan| are convex
there), hence ``min_i m_i(tau)`` is concave and its maximum over the tilt limits is found
by bisection on the sign of a supergradient (19 halvings of the admissible interval,
or a warm-started bracket, down to ~1e-6 rad). The outer problem
over the pan is one-dimensional: a coarse scan of 20 pans over the whole circle
(under a steep tilt the pan acts almost like a roll of the image, so the best pan can
lie far from the points' azimuths), then golden-section refinement around the best
sample, each half of its bracket on its own (20 steps: 0.31 rad shrinks to ~2e-5 rad),
and likewise around the best other local maximum of the scan where there is one. The
pan search is not a proof of global optimality; it is checked against a dense
brute-force search (tests/geometry/test_visibility.py: within 0.5 px on 220 random cases, worst
gap seen in review runs 0.5 px only for hopeless views below -1000 px).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scipy.spatial import ConvexHull, QhullError

from fovgym.camera import margins, project
from fovgym.scenario import CameraSpec

VERY_NEGATIVE_PX = -1.0e6
"""Margin reported where no tilt can put every point in front of the camera."""
BEST_VIEW_VERSION = 2
"""Bump whenever best_view's answers change: the disk caches of what is computed from it
(exact regions, best-view fields) key on it, so older entries are recomputed, not reused.
2: float32 per-tilt passes and 10 scan halvings per pan-scan sample."""

_TILT_BISECTIONS = 19
_PAN_SCAN = 20
_SCAN_BISECTIONS = 10
_PAN_GOLDEN = 20
_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0
_EPS = 1e-12


@dataclass
class BestView:
    """Per optical centre (arrays of length M): world pan psi and tilt tau (rad) of the
    best view, its smallest pixel margin (px) and ``feasible = margin >= 0``."""

    pan: np.ndarray
    tilt: np.ndarray
    margin: np.ndarray
    feasible: np.ndarray


class _PointsFromCentres:
    """Point offsets from each optical centre, in cylindrical form (M, N arrays)."""

    def __init__(self, points: np.ndarray, centres: np.ndarray):
        rel = points[None, :, :] - centres[:, None, :]
        self.h = np.hypot(rel[..., 0], rel[..., 1])
        self.beta = np.arctan2(rel[..., 1], rel[..., 0])
        self.z = np.ascontiguousarray(rel[..., 2])

    def take(self, rows: np.ndarray) -> "_PointsFromCentres":
        """The same points seen from a subset of the centres."""
        sub = object.__new__(_PointsFromCentres)
        sub.h, sub.beta, sub.z = self.h[rows], self.beta[rows], self.z[rows]
        return sub

    def mean_azimuth(self) -> np.ndarray:
        """(M,) mean azimuth of the points seen from each centre, rad (0 if undefined)."""
        return np.arctan2(np.sin(self.beta).sum(axis=1), np.cos(self.beta).sum(axis=1))


class _TiltProblem:
    """For one pan per centre: the concave tilt problem max_tau min_i m_i(tau)."""

    def __init__(self, cam: CameraSpec, pts: _PointsFromCentres, pan: np.ndarray):
        delta = pts.beta - pan[:, None]
        self.forward = pts.h * np.cos(delta)
        self.abs_lateral = np.abs(pts.h * np.sin(delta))
        self.height = pts.z
        self.eta = np.arctan2(pts.z, self.forward)
        self.radius = np.hypot(self.forward, pts.z)
        # a point at the optical centre, or beside it at its height, can never be imaged
        self.abs_lateral = np.where(self.radius > _EPS, self.abs_lateral, 1e12)
        self.radius = np.maximum(self.radius, _EPS)
        self._row_start = np.arange(self.eta.shape[0]) * self.eta.shape[1]
        # float32 copies for the per-tilt passes: half the memory traffic; the tilt is
        # still bisected in float64 and the reported margin comes from camera.project
        self._forward32 = self.forward.astype(np.float32)
        self._height32 = self.height.astype(np.float32)
        self._lateral32 = self.abs_lateral.astype(np.float32)
        self._floor32 = (1e-12 * self.radius).astype(np.float32)
        self.eta_lo = self.eta.min(axis=1)
        self.eta_hi = self.eta.max(axis=1)
        self.cam = cam

    def value_and_rising(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Smallest margin (px) at tilt ``tau`` (M,) and whether it rises with tau (the
        sign of a supergradient: the active term's point lies above the axis).

        Uses q sec(eta - tau) = |l| / (f cos tau + z sin tau): no trigonometry on (M, N)."""
        cam = self.cam
        cos_tau, sin_tau = np.cos(tau)[:, None], np.sin(tau)[:, None]
        depth = self._forward32 * cos_tau.astype(np.float32)
        depth += self._height32 * sin_tau.astype(np.float32)
        np.maximum(depth, self._floor32, out=depth)
        sec_q = np.divide(self._lateral32, depth, out=depth)
        worst = np.argmax(sec_q, axis=1)
        worst += self._row_start                                   # flat index of each row's worst point
        h_min = cam.cx - cam.fx * sec_q.ravel()[worst].astype(np.float64)
        f_w = self.forward.ravel()[worst]
        z_w = self.height.ravel()[worst]
        h_rising = z_w * cos_tau[:, 0] - f_w * sin_tau[:, 0] > 0     # worst point above the axis
        up = self.eta_hi - tau                                     # > 0: a point above the axis
        down = tau - self.eta_lo
        v_min = cam.cy - cam.fy * np.tan(np.clip(np.maximum(up, down), -1.5707963, 1.5707963))
        use_h = h_min < v_min
        return np.where(use_h, h_min, v_min), np.where(use_h, h_rising, up >= down)

    def limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lo, hi, reachable): the tilts within the limits that keep every point in front."""
        lo_lim, hi_lim = self.cam.tilt_limits
        lo = np.maximum(self.eta_hi - np.pi / 2 + 1e-9, lo_lim)
        hi = np.minimum(self.eta_lo + np.pi / 2 - 1e-9, hi_lim)
        reachable = lo <= hi
        # Where no tilt puts every point in front, aim at the middle of the spread.
        lo = np.where(reachable, lo, np.clip(0.5 * (self.eta_lo + self.eta_hi), lo_lim, hi_lim))
        return lo, np.where(reachable, hi, lo), reachable

    def solve(self, bisections: int, guess: np.ndarray | None = None,
              halfwidth: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Best tilt (M,) and its margin (px).

        With a ``guess``, the bisection starts from [guess - halfwidth, guess + halfwidth]
        wherever the margin rises at its lower end and falls at its upper end: the concave
        maximum then lies inside, so the narrow bracket is exact and needs fewer halvings.
        Elsewhere it starts from the whole admissible interval.
        """
        lo, hi, reachable = self.limits()
        if guess is not None:
            g_lo = np.clip(guess - halfwidth, lo, hi)
            g_hi = np.clip(guess + halfwidth, lo, hi)
            inside = ((self.value_and_rising(g_lo)[1] | (g_lo <= lo))
                      & (~self.value_and_rising(g_hi)[1] | (g_hi >= hi)))
            lo, hi = np.where(inside, g_lo, lo), np.where(inside, g_hi, hi)
            if np.all(inside):
                bisections = int(np.clip(np.ceil(np.log2(2 * halfwidth / 1e-6)), 1, bisections))
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            _, rising = self.value_and_rising(mid)
            lo = np.where(rising, mid, lo)
            hi = np.where(rising, hi, mid)
        tau = 0.5 * (lo + hi)
        value, _ = self.value_and_rising(tau)
        spread_penalty = VERY_NEGATIVE_PX * (1.0 + (self.eta_hi - self.eta_lo))
        value = np.where(reachable, np.maximum(value, VERY_NEGATIVE_PX), spread_penalty)
        return tau, value


def hull_vertices(points: np.ndarray) -> np.ndarray:
    """The points that are vertices of their convex hull (all of them if in doubt).

    Margins are ratios of linear functions of a point's coordinates (X/Z, Y/Z), so over a
    convex set their extremes sit at vertices: interior points, such as a marker's centre
    or the middle of its 3x3 grid, can never be the binding ones and are dropped.
    """
    if len(points) <= 4:
        return points
    centred = points - points.mean(axis=0)
    _, sing, vt = np.linalg.svd(centred, full_matrices=False)
    rank = int(np.sum(sing > 1e-9 * max(sing[0], 1e-300)))
    if rank <= 1:
        along = centred @ vt[0]
        return points[[int(np.argmin(along)), int(np.argmax(along))]]
    try:
        hull = ConvexHull(centred @ vt[:rank].T)
    except QhullError:
        return points
    return points[np.sort(hull.vertices)]


def _best_tilt(cam: CameraSpec, pts: _PointsFromCentres, pan: np.ndarray,
               bisections: int = _TILT_BISECTIONS, guess: np.ndarray | None = None,
               halfwidth: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    return _TiltProblem(cam, pts, pan).solve(bisections, guess, halfwidth)


def best_view(camera: CameraSpec, points: np.ndarray, centres: np.ndarray) -> BestView:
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
    pts = _PointsFromCentres(hull_vertices(points), centres)
    centre_pan = pts.mean_azimuth()

    # Coarse scan over the whole circle of pans (under a steep tilt the pan acts almost
    # like a roll of the image, so the best pan can lie far from the points' azimuths).
    offsets = np.linspace(-np.pi, np.pi, _PAN_SCAN, endpoint=False)
    scan_values = np.empty((m, _PAN_SCAN))
    for k, offset in enumerate(offsets):
        scan_values[:, k] = _best_tilt(camera, pts, centre_pan + offset, _SCAN_BISECTIONS)[1]
    step = 2 * np.pi / _PAN_SCAN
    best_k = np.argmax(scan_values, axis=1)
    pan, value = _refine_around(camera, pts, centre_pan + offsets[best_k], step)

    # A second basin: the best other local maximum of the scan. Where there is one,
    # refine it as well and keep the better of the two optima.
    rows = np.arange(m)
    is_peak = (scan_values >= np.roll(scan_values, 1, axis=1)) & (scan_values >= np.roll(scan_values, -1, axis=1))
    distance = np.abs((np.arange(_PAN_SCAN)[None, :] - best_k[:, None] + _PAN_SCAN // 2) % _PAN_SCAN - _PAN_SCAN // 2)
    others = np.where(is_peak & (distance > 1), scan_values, -np.inf)
    second_k = np.argmax(others, axis=1)
    has_second = np.isfinite(others[rows, second_k])
    if np.any(has_second):
        sub = np.nonzero(has_second)[0]
        pan2, value2 = _refine_around(camera, pts.take(sub), centre_pan[sub] + offsets[second_k[sub]], step)
        better = value2 > value[sub]
        pan[sub[better]] = pan2[better]
    tilt, _ = _best_tilt(camera, pts, pan)
    pan = np.angle(np.exp(1j * pan))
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
    """Raise ValueError unless ``camera`` is a usable :class:`CameraSpec`.

    CameraSpec itself is a plain dataclass (load_scenario validates the YAML); one built
    by hand with a zero aperture would otherwise fail deep inside the projection."""
    if not isinstance(camera, CameraSpec):
        raise ValueError(f"{name}: expected a fovgym.CameraSpec (e.g. load_scenario(...).camera), "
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


def _golden_pan(camera: CameraSpec, pts: "_PointsFromCentres", a: np.ndarray,
                b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section search of the best pan in [a, b] per centre: (pan, best margin).

    Every tilt is solved exactly; from the third evaluation on, the tilt bracket is
    warm-started around the tilts of the two inner points (see _TiltProblem.solve)."""
    x1 = b - _GOLDEN * (b - a)
    x2 = a + _GOLDEN * (b - a)
    t1, f1 = _best_tilt(camera, pts, x1)
    t2, f2 = _best_tilt(camera, pts, x2)
    for _ in range(_PAN_GOLDEN):
        left = f1 >= f2                      # the maximum lies in [a, x2]
        a, b = np.where(left, a, x1), np.where(left, x2, b)
        new_x = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
        guess = 0.5 * (t1 + t2)
        spread = float(np.max(np.abs(t1 - t2)))
        new_t, new_f = _best_tilt(camera, pts, new_x, _TILT_BISECTIONS, guess, 2 * spread + 1e-4)
        x1, x2 = np.where(left, new_x, x2), np.where(left, x1, new_x)
        f1, f2 = np.where(left, new_f, f2), np.where(left, f1, new_f)
        t1, t2 = np.where(left, new_t, t2), np.where(left, t1, new_t)
    pan = 0.5 * (a + b)
    return pan, _best_tilt(camera, pts, pan, _TILT_BISECTIONS, 0.5 * (t1 + t2),
                           2 * float(np.max(np.abs(t1 - t2))) + 1e-4)[1]


def _refine_around(camera: CameraSpec, pts: "_PointsFromCentres", sample: np.ndarray,
                   step: float) -> tuple[np.ndarray, np.ndarray]:
    """Best pan within one scan step either side of ``sample``: each half is searched
    on its own, since two close optima can share one bracket (seen with points almost
    straight above the camera)."""
    pan_lo, val_lo = _golden_pan(camera, pts, sample - step, sample)
    pan_hi, val_hi = _golden_pan(camera, pts, sample, sample + step)
    upper = val_hi > val_lo
    return np.where(upper, pan_hi, pan_lo), np.where(upper, val_hi, val_lo)


def _margin_at(camera: CameraSpec, points: np.ndarray, centres: np.ndarray,
               pan: np.ndarray, tilt: np.ndarray) -> np.ndarray:
    """Smallest margin (px) from the projection itself, floored at VERY_NEGATIVE_PX."""
    uv = project(camera, points, centres, pan, tilt)
    return np.maximum(margins(camera, uv).smallest(), VERY_NEGATIVE_PX)
