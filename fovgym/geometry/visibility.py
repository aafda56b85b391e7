"""Best pan/tilt for a set of points: maximise the smallest pixel margin (pure numpy).

Method (exact up to the bisection tolerances, no grid guess):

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
to that point and the crossing is recomputed; rows still uncertified are bisected to
~1e-6 rad. The outer problem over the pan is one-dimensional: a coarse scan of 20 pans
over the whole circle (under a steep tilt the pan acts almost like a roll of the image,
so the best pan can lie far from the points' azimuths), then around the best sample,
and the best other local maximum of the scan where there is one, a triple of pans one
scan step apart is refined by evaluating evenly spaced pans between them and keeping the
best inner one with its neighbours, down to 1e-5 rad (2 new pans per halving for large
batches; 62 per round, 3 rounds, for one centre). The pan search is not a proof of global
optimality; it is checked against a dense brute-force search (tests/geometry/test_visibility.py:
within 0.5 px on 220 random cases).

Speed (10 points, the shared 2-core project machine, side by side with the code before
the certified tilt solve): ~17,000 centres/s in large batches against ~8,900, and
~3.3 ms for one centre against ~26 ms (docs/results.md, "Geometry benchmarks").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fovgym.geometry.camera import CameraConfig, margins, project
from fovgym.geometry.detection import detectable  # noqa: F401  (which points can be seen at all: fovgym.geometry.detection)

VERY_NEGATIVE_PX = -1.0e6
"""Margin reported where no tilt can put every point in front of the camera."""
BEST_VIEW_VERSION = 3
"""Bump whenever best_view's answers change: the disk caches of what is computed from it
(exact regions, best-view fields) key on it, so older entries are recomputed, not reused.
2: float32 per-tilt passes and 10 scan halvings per pan-scan sample.
3: certified Newton polish of the tilt, pan refined by halving triples (no golden section)."""

_TILT_BISECTIONS = 19          # fallback bisection of the admissible tilts (~1e-6 rad)
_COLD_BISECTIONS = 8           # halvings before the Newton polish when not warm-started
_SCAN_BISECTIONS = 3           # the same for the coarse pan scan
_NEWTON_STEPS = 3
_ACTIVE_ROUNDS = 3            # bracket updates when the end terms' crossing is not the optimum
_CERT_TOL = 1e-3               # px: certified tilts are optimal to within this
_WARM_HALFWIDTH = 2e-3         # rad added to the neighbours' tilt difference for a warm bracket
_PAN_SCAN = 20
_PAN_TOL = 1e-5                # rad: the pan refinement stops at this grid spacing
_SMALL_BATCH = 256             # rows up to which the pan refinement splits by 8, not 2
_TINY_BATCH = 8                # ... and by 32
_EPS = 1e-12
_FLOOR32 = np.float32(1e-20)         # depth floor of the float32 passes: no overflow


@dataclass
class BestView:
    """Per optical centre (arrays of length M): world pan psi and tilt tau (rad) of the
    best view, its smallest pixel margin (px) and ``feasible = margin >= 0``."""

    pan: np.ndarray
    tilt: np.ndarray
    margin: np.ndarray
    feasible: np.ndarray


class _PointsFromCentres:
    """Point offsets from each optical centre (M, N arrays, world axes)."""

    def __init__(self, points: np.ndarray, centres: np.ndarray):
        rel = points[None, :, :] - centres[:, None, :]
        self.x = np.ascontiguousarray(rel[..., 0])
        self.y = np.ascontiguousarray(rel[..., 1])
        self.z = np.ascontiguousarray(rel[..., 2])
        self.z32 = self.z.astype(np.float32)

    def take(self, rows: np.ndarray) -> "_PointsFromCentres":
        """The same points seen from a subset of the centres (rows may repeat)."""
        sub = object.__new__(_PointsFromCentres)
        sub.x, sub.y, sub.z, sub.z32 = self.x[rows], self.y[rows], self.z[rows], self.z32[rows]
        return sub

    def mean_azimuth(self) -> np.ndarray:
        """(M,) mean azimuth of the points seen from each centre, rad (0 if undefined)."""
        h = np.maximum(np.hypot(self.x, self.y), 1e-300)
        return np.arctan2((self.y / h).sum(axis=1), (self.x / h).sum(axis=1))


class _TiltProblem:
    """For one pan per centre: the concave tilt problem max_tau min_k T_k(tau).

    The terms are one horizontal term per point, ``T_i = cx - fx |l_i| / (f_i cos tau +
    z_i sin tau)``, and the two vertical ones, T_up = cy - fy tan(eta_hi - tau) (rising in
    tau) and T_down = cy - fy tan(tau - eta_lo) (falling)."""

    def __init__(self, cam: CameraConfig, pts: _PointsFromCentres, pan: np.ndarray):
        cos_p, sin_p = np.cos(pan)[:, None], np.sin(pan)[:, None]
        self.forward = pts.x * cos_p + pts.y * sin_p
        self.height = pts.z
        lateral = np.abs(pts.y * cos_p - pts.x * sin_p)
        # float32 copies for the per-tilt passes that only steer the search (half the
        # memory traffic); values that are reported or certified are computed in float64
        self._forward32 = self.forward.astype(np.float32)
        self._height32 = pts.z32
        # a point at the optical centre, or beside it at its height, can never be imaged
        near = self._forward32 * self._forward32 + self._height32 * self._height32 <= _EPS * _EPS
        if near.any():
            lateral[near] = 1e12
        self.abs_lateral = lateral
        self._lateral32 = lateral.astype(np.float32)
        # elevations eta = atan2(z, f) (float32, ~1e-7 rad): only the extremes are needed,
        # and where every point is in front (f > 0) they are those of z / f
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = self._height32 / self._forward32
        self.eta_lo = np.arctan(slope.min(axis=1)).astype(np.float64)
        self.eta_hi = np.arctan(slope.max(axis=1)).astype(np.float64)
        behind = np.nonzero((self._forward32 <= 0).any(axis=1))[0]
        if behind.size:
            eta = np.arctan2(self._height32[behind], self._forward32[behind])
            self.eta_lo[behind] = eta.min(axis=1)
            self.eta_hi[behind] = eta.max(axis=1)
        self.n_points = lateral.shape[1]
        self._row_start = np.arange(lateral.shape[0]) * self.n_points
        self.cam = cam

    def value_and_rising(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Smallest margin (px, float32 accuracy) at tilt ``tau`` (M,), whether it rises
        with tau (the sign of a supergradient) and the active term: the point index for a
        horizontal term, N for T_up, N + 1 for T_down.

        Uses ``q sec(eta - tau) = |l| / (f cos tau + z sin tau)``: no trigonometry on (M, N)."""
        cam = self.cam
        cos_tau, sin_tau = np.cos(tau), np.sin(tau)
        depth = self._forward32 * cos_tau.astype(np.float32)[:, None]
        depth += self._height32 * sin_tau.astype(np.float32)[:, None]
        np.maximum(depth, _FLOOR32, out=depth)           # behind the camera: a huge ratio
        sec_q = np.divide(self._lateral32, depth, out=depth)
        worst = np.argmax(sec_q, axis=1)
        flat = worst + self._row_start                             # flat index of each row's worst point
        h_min = cam.cx - cam.fx * sec_q.ravel()[flat].astype(np.float64)
        f_w = self.forward.ravel()[flat]
        z_w = self.height.ravel()[flat]
        h_rising = z_w * cos_tau - f_w * sin_tau > 0               # worst point above the axis
        up = self.eta_hi - tau                                     # > 0: a point above the axis
        down = tau - self.eta_lo
        top = up >= down
        v_min = cam.cy - cam.fy * np.tan(np.minimum(np.maximum(up, down), 1.5707963))
        use_h = h_min < v_min
        term = np.where(use_h, worst, np.where(top, self.n_points, self.n_points + 1))
        return np.where(use_h, h_min, v_min), np.where(use_h, h_rising, top), term

    def exact_value(self, tau: np.ndarray) -> np.ndarray:
        """Smallest margin (px) at tilt ``tau`` (M,), in float64."""
        cam = self.cam
        depth = self.forward * np.cos(tau)[:, None] + self.height * np.sin(tau)[:, None]
        np.maximum(depth, 1e-200, out=depth)
        h_min = cam.cx - cam.fx * (self.abs_lateral / depth).max(axis=1)
        spread = np.maximum(self.eta_hi - tau, tau - self.eta_lo)
        v_min = cam.cy - cam.fy * np.tan(np.minimum(spread, 1.5707963))
        return np.minimum(h_min, v_min)

    def terms(self, term: np.ndarray) -> "_Terms":
        """The terms ``term`` (M,) of each row (see value_and_rising) in closed form."""
        return _Terms(self, term)

    def limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lo, hi, reachable): the tilts within the limits that keep every point in front."""
        lo_lim, hi_lim = self.cam.tilt_limits
        lo = np.maximum(self.eta_hi - np.pi / 2 + 1e-9, lo_lim)
        hi = np.minimum(self.eta_lo + np.pi / 2 - 1e-9, hi_lim)
        reachable = lo <= hi
        # Where no tilt puts every point in front, aim at the middle of the spread.
        lo = np.where(reachable, lo, np.clip(0.5 * (self.eta_lo + self.eta_hi), lo_lim, hi_lim))
        return lo, np.where(reachable, hi, lo), reachable

    def _certify(self, tau, rise, fall, at_lo, at_hi, span):
        """The exact margin at ``tau`` and whether it is the maximum (within _CERT_TOL px).

        Certificate: every term is concave in tau on the admissible interval, so a term
        lies below its tangent line. If the rising term's slope at tau is >= 0 and the
        falling term's is <= 0, no tilt left of tau beats the rising term's value and no
        tilt right of it beats the falling term's: max(T_rise(tau), T_fall(tau)) bounds
        the optimum from above (a slope of the wrong sign is charged over the whole
        admissible span). At a limit only the side inside the limits counts."""
        value = self.exact_value(tau)
        cos_tau, sin_tau = np.cos(tau), np.sin(tau)
        t_r, s_r = rise.value_and_slope(cos_tau, sin_tau)
        t_f, s_f = fall.value_and_slope(cos_tau, sin_tau)
        left = np.where(at_lo, -np.inf, t_r + np.maximum(-s_r, 0.0) * span)
        right = np.where(at_hi, -np.inf, t_f + np.maximum(s_f, 0.0) * span)
        upper = np.maximum(left, right)
        ok = upper - value <= _CERT_TOL + 1e-9 * np.abs(value)
        return value, ok & np.isfinite(value)

    def _polish(self, lo, hi, rise, fall, rise_term, fall_term):
        """Tilt where the rising and the falling active term cross inside [lo, hi]
        (Newton steps kept inside the bracket), or the peak of a horizontal term active
        at both ends."""
        tau = 0.5 * (lo + hi)
        for _ in range(_NEWTON_STEPS):
            cos_tau, sin_tau = np.cos(tau), np.sin(tau)
            t_r, s_r = rise.value_and_slope(cos_tau, sin_tau)
            t_f, s_f = fall.value_and_slope(cos_tau, sin_tau)
            slope = s_r - s_f
            positive = slope > 0
            step = np.where(positive, (t_r - t_f) / np.where(positive, slope, 1.0), 0.0)
            tau = np.minimum(np.maximum(tau - step, lo), hi)
        same = rise_term == fall_term
        if np.any(same):
            tau = np.where(same, np.minimum(np.maximum(rise.peak(), lo), hi), tau)
        return tau

    def _polish_and_certify(self, lo, hi, term_lo, term_hi, at_lo, at_hi, lo_adm, hi_adm, skip=None):
        """Candidate tilt, its exact margin and whether it is certified optimal, from a
        bracket [lo, hi] (margin rising at lo with active term ``term_lo``, falling at hi
        with ``term_hi``) or an optimum at a limit (``at_lo`` / ``at_hi``).

        When the crossing of the two end terms is not certified, a third term is lower
        there: the bracket shrinks to the candidate (with that term at the end it
        replaces) and the crossing is recomputed, up to _ACTIVE_ROUNDS times. Rows in
        ``skip`` (no valid bracket) are left as they come out."""
        span = hi_adm - lo_adm
        limit = at_lo | at_hi
        if skip is not None:
            limit = limit | skip
        rise_term = np.where(at_hi, term_hi, term_lo)
        fall_term = np.where(at_lo, term_lo, term_hi)
        rise, fall = self.terms(rise_term), self.terms(fall_term)
        cand = self._polish(lo, hi, rise, fall, rise_term, fall_term)
        cand = np.where(at_lo, lo_adm, np.where(at_hi, hi_adm, cand))
        value, ok = self._certify(cand, rise, fall, at_lo, at_hi, span)
        for _ in range(_ACTIVE_ROUNDS):
            redo = np.nonzero(~ok & ~limit)[0]
            if redo.size == 0:
                break
            sub = self.take(redo)
            c = cand[redo]
            _, rising, term = sub.value_and_rising(c)
            lo_r = np.where(rising, c, lo[redo])
            hi_r = np.where(rising, hi[redo], c)
            tl = np.where(rising, term, term_lo[redo])
            th = np.where(rising, term_hi[redo], term)
            lo[redo], hi[redo], term_lo[redo], term_hi[redo] = lo_r, hi_r, tl, th
            r_terms, f_terms = sub.terms(tl), sub.terms(th)
            c = sub._polish(lo_r, hi_r, r_terms, f_terms, tl, th)
            false = np.zeros(redo.size, dtype=bool)
            v, good = sub._certify(c, r_terms, f_terms, false, false, span[redo])
            keep = v > value[redo]
            cand[redo] = np.where(keep, c, cand[redo])
            value[redo] = np.where(keep, v, value[redo])
            ok[redo] = good
        return cand, value, ok

    def solve(self, bisections: int = _COLD_BISECTIONS, guess: np.ndarray | None = None,
              halfwidth: np.ndarray | float = 0.0, fallback: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Best tilt (M,) and its margin (px).

        A bracket [lo, hi] with the margin rising at lo and falling at hi holds the
        maximum (concavity). It comes from ``guess`` +- ``halfwidth`` where that brackets
        (warm start), else from ``bisections`` halvings of the admissible interval. The
        crossing of the two active terms inside it is then found by Newton steps and
        certified (see _certify); an optimum at a tilt limit is certified the same way.
        Rows that fail the certificate are bisected to ~1e-6 rad as before
        (``fallback=False`` keeps the uncertified candidate, a valid lower bound)."""
        lo_adm, hi_adm, reachable = self.limits()
        m = lo_adm.shape[0]
        tau = np.empty(m)
        value = np.empty(m)
        if guess is not None:
            lo = np.minimum(np.maximum(guess - halfwidth, lo_adm), hi_adm)
            hi = np.minimum(np.maximum(guess + halfwidth, lo_adm), hi_adm)
        else:
            lo, hi = lo_adm.copy(), hi_adm.copy()
        _, rise_lo, term_lo = self.value_and_rising(lo)
        _, rise_hi, term_hi = self.value_and_rising(hi)
        at_lo = ~rise_lo & (lo <= lo_adm)
        at_hi = rise_hi & (hi >= hi_adm) & ~at_lo
        inside = rise_lo & ~rise_hi
        usable = (at_lo | at_hi | inside) & reachable
        if guess is not None and not np.all(usable | ~reachable):
            # the warm bracket does not hold the maximum: solve those rows cold
            cold = np.nonzero(~usable & reachable)[0]
            sub = self.take(cold)
            tau[cold], value[cold] = sub.solve(bisections, fallback=fallback)
        if guess is None:
            for _ in range(bisections):
                mid = 0.5 * (lo + hi)
                _, rising, term = self.value_and_rising(mid)
                go_up = rising & inside
                go_down = ~rising & inside
                lo = np.where(go_up, mid, lo)
                hi = np.where(go_down, mid, hi)
                term_lo = np.where(go_up, term, term_lo)
                term_hi = np.where(go_down, term, term_hi)
        rows = np.nonzero(usable)[0]
        if rows.size:
            # mostly usable: polish every row (cheaper than copying the usable ones out)
            full = rows.size >= m // 2
            sub = self if full else self.take(rows)
            pick = (lambda a: a) if full else (lambda a: a[rows])
            cand, val, ok = sub._polish_and_certify(pick(lo), pick(hi), pick(term_lo), pick(term_hi),
                                                    pick(at_lo), pick(at_hi), pick(lo_adm), pick(hi_adm),
                                                    None if not full else ~usable)
            if full:
                cand, val, ok = cand[rows], val[rows], ok[rows]
            tau[rows], value[rows] = cand, val
            if fallback and not np.all(ok):
                bad = rows[~ok]
                tau[bad], value[bad] = self.take(bad)._bisect()
        unreachable = np.nonzero(~reachable)[0]
        if unreachable.size:
            tau[unreachable] = lo_adm[unreachable]
        spread_penalty = VERY_NEGATIVE_PX * (1.0 + (self.eta_hi - self.eta_lo))
        value = np.where(reachable, np.maximum(value, VERY_NEGATIVE_PX), spread_penalty)
        return tau, value

    def _bisect(self) -> tuple[np.ndarray, np.ndarray]:
        """Plain bisection on the sign of a supergradient over the admissible interval."""
        lo, hi, _ = self.limits()
        for _ in range(_TILT_BISECTIONS):
            mid = 0.5 * (lo + hi)
            rising = self.value_and_rising(mid)[1]
            lo = np.where(rising, mid, lo)
            hi = np.where(rising, hi, mid)
        tau = 0.5 * (lo + hi)
        return tau, self.exact_value(tau)

    def take(self, rows: np.ndarray) -> "_TiltProblem":
        """The same problem for a subset of the rows."""
        sub = object.__new__(_TiltProblem)
        for name in ("forward", "height", "abs_lateral", "eta_lo", "eta_hi",
                     "_forward32", "_height32", "_lateral32"):
            setattr(sub, name, getattr(self, name)[rows])
        sub.n_points = self.n_points
        sub._row_start = np.arange(len(rows)) * self.n_points
        sub.cam = self.cam
        return sub


class _Terms:
    """One term per row in the form T(tau) = K - G (a cos tau + b sin tau + e) / (p cos tau
    + q sin tau): a horizontal term (a = b = 0, e = |l|, (p, q) = (f, z)), T_up (tan of
    eta_hi - tau) or T_down (tan of tau - eta_lo)."""

    def __init__(self, problem: _TiltProblem, term: np.ndarray):
        cam, n = problem.cam, problem.n_points
        flat = np.minimum(term, n - 1) + problem._row_start
        is_h, is_up = term < n, term == n
        eta = np.where(is_up, problem.eta_hi, problem.eta_lo)
        cos_e, sin_e = np.cos(eta), np.sin(eta)
        self.k = np.where(is_h, cam.cx, cam.cy)
        self.g = np.where(is_h, cam.fx, cam.fy)
        zero = np.zeros(term.shape)
        self.a = np.where(is_h, zero, np.where(is_up, sin_e, -sin_e))
        self.b = np.where(is_h, zero, np.where(is_up, -cos_e, cos_e))
        self.e = np.where(is_h, problem.abs_lateral.ravel()[flat], zero)
        self.p = np.where(is_h, problem.forward.ravel()[flat], cos_e)
        self.q = np.where(is_h, problem.height.ravel()[flat], sin_e)

    def value_and_slope(self, cos_tau: np.ndarray, sin_tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """T and dT/dtau (px, px/rad) at the tilt with this cosine and sine."""
        num = self.a * cos_tau + self.b * sin_tau + self.e
        den = np.maximum(self.p * cos_tau + self.q * sin_tau, 1e-100)
        d_num = self.b * cos_tau - self.a * sin_tau
        d_den = self.q * cos_tau - self.p * sin_tau
        ratio = num / den
        return self.k - self.g * ratio, -self.g * (d_num - ratio * d_den) / den

    def peak(self) -> np.ndarray:
        """Tilt of the largest depth p cos tau + q sin tau (a horizontal term's maximum)."""
        return np.arctan2(self.q, self.p)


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


_CENTRE_BLOCK = 1 << 16          # centres per block of a large best_view call
_CHUNK_ROWS = 16384             # rows per tilt problem: its arrays stay in cache


def _solve_tilts(camera: CameraConfig, pts: _PointsFromCentres, rows: np.ndarray | None, pan: np.ndarray,
                 bisections: int = _COLD_BISECTIONS, guess: np.ndarray | None = None,
                 halfwidth: np.ndarray | None = None, fallback: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Best tilt and margin for centre ``rows[k]`` (k itself if ``rows`` is None) at pan
    ``pan[k]``, in chunks of rows."""
    n = len(pan)
    tilt, value = np.empty(n), np.empty(n)
    for start in range(0, n, _CHUNK_ROWS):
        part = slice(start, start + _CHUNK_ROWS)
        sub = pts.take(part if rows is None else rows[part])
        problem = _TiltProblem(camera, sub, pan[part])
        tilt[part], value[part] = problem.solve(
            bisections, None if guess is None else guess[part],
            0.0 if halfwidth is None else halfwidth[part], fallback)
    return tilt, value


def _refine(camera: CameraConfig, pts: _PointsFromCentres, rows: np.ndarray, centre: np.ndarray,
            samples: tuple[np.ndarray, ...], step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best pan within one scan step either side of the scan sample ``centre`` (R,) of
    centre ``rows``: (pan, tilt, margin) of the best pose evaluated.

    ``samples`` = (tilt, value) at centre - step, centre, centre + step (from the scan).
    Each round evaluates 2 (S - 1) pans evenly between the current triple (left, middle,
    right; the ends w from the middle) and keeps the best inner pan as the new middle,
    with its grid neighbours (w / S away) as the new ends: no unimodality over the whole
    bracket is assumed (two close optima can share one scan step). Large batches use
    S = 2 (two new pans per halving, the least work); small ones S = 8 or 32 (a third or a
    fifth of the rounds, each a single vectorised call). Tilts are warm-started between the
    neighbours'."""
    t_l, v_l, t_c, v_c, t_r, v_r = samples
    r = len(rows)
    split = 2 if r > _SMALL_BATCH else (8 if r > _TINY_BATCH else 32)
    rounds = int(np.ceil(np.log(step / _PAN_TOL) / np.log(split)))
    best_pan = np.where(v_l > v_c, centre - step, centre)
    best_tilt, best_val = np.where(v_l > v_c, t_l, t_c), np.maximum(v_l, v_c)
    better = v_r > best_val
    best_pan = np.where(better, centre + step, best_pan)
    best_tilt, best_val = np.where(better, t_r, best_tilt), np.where(better, v_r, best_val)
    frac = np.arange(1, split) / split                           # (S - 1,)
    repeated = pts.take(np.tile(rows, 2 * (split - 1)))            # the same rows every round
    width = step
    for _ in range(rounds):
        # new pans, ordered from the left end to the right end: -(S-1) .. -1, 1 .. S-1
        offsets = np.concatenate([-frac[::-1], frac]) * width      # (2S - 2,)
        towards = np.concatenate([np.repeat(t_l[None], split - 1, 0), np.repeat(t_r[None], split - 1, 0)])
        weights = np.concatenate([frac[::-1], frac])[:, None]
        guess = t_c[None] + weights * (towards - t_c[None])        # (2S - 2, R)
        spread = weights * np.abs(towards - t_c[None]) + _WARM_HALFWIDTH
        pans = centre[None] + offsets[:, None]
        tilts, values = _solve_tilts(camera, repeated, None, pans.ravel(), guess=guess.ravel(),
                                     halfwidth=spread.ravel())
        tilts, values = tilts.reshape(-1, r), values.reshape(-1, r)
        # the full grid of 2S + 1 pans, with the known ends and middle
        grid_t = np.concatenate([t_l[None], tilts[:split - 1], t_c[None], tilts[split - 1:], t_r[None]])
        grid_v = np.concatenate([v_l[None], values[:split - 1], v_c[None], values[split - 1:], v_r[None]])
        grid_p = centre[None] + np.concatenate([[-width], offsets[:split - 1], [0.0], offsets[split - 1:],
                                                [width]])[:, None]
        cols = np.arange(r)
        top = np.argmax(grid_v, axis=0)
        improved = grid_v[top, cols] > best_val
        best_pan = np.where(improved, grid_p[top, cols], best_pan)
        best_tilt = np.where(improved, grid_t[top, cols], best_tilt)
        best_val = np.where(improved, grid_v[top, cols], best_val)
        j = 1 + np.argmax(grid_v[1:-1], axis=0)                   # best inner pan
        t_l, v_l = grid_t[j - 1, cols], grid_v[j - 1, cols]
        t_c, v_c, centre = grid_t[j, cols], grid_v[j, cols], grid_p[j, cols]
        t_r, v_r = grid_t[j + 1, cols], grid_v[j + 1, cols]
        width = width / split
    return best_pan, best_tilt, best_val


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
    if m > _CENTRE_BLOCK:
        # centres are independent: blocks bound the memory (exact_rna asks for up to 4M)
        # (equal blocks: none is small enough to switch the pan refinement to another split)
        blocks = np.array_split(np.arange(m), -(-m // _CENTRE_BLOCK))
        parts = [_best_view(camera, points, centres[block]) for block in blocks]
        return BestView(*(np.concatenate([getattr(b, f) for b in parts])
                          for f in ("pan", "tilt", "margin", "feasible")))
    return _best_view(camera, points, centres)


def _best_view(camera: CameraConfig, points: np.ndarray, centres: np.ndarray) -> BestView:
    """best_view on checked input with at least one centre."""
    m = centres.shape[0]
    pts = _PointsFromCentres(hull_vertices(points), centres)
    centre_pan = pts.mean_azimuth()

    # Coarse scan over the whole circle of pans (under a steep tilt the pan acts almost
    # like a roll of the image, so the best pan can lie far from the points' azimuths).
    offsets = np.linspace(-np.pi, np.pi, _PAN_SCAN, endpoint=False)
    scan_rows = np.repeat(np.arange(m), _PAN_SCAN)
    scan_pans = (centre_pan[:, None] + offsets[None, :]).ravel()
    scan_tilt, scan_values = _solve_tilts(camera, pts, scan_rows, scan_pans, _SCAN_BISECTIONS, fallback=False)
    scan_tilt, scan_values = scan_tilt.reshape(m, _PAN_SCAN), scan_values.reshape(m, _PAN_SCAN)
    step = 2 * np.pi / _PAN_SCAN
    best_k = np.argmax(scan_values, axis=1)

    # A second basin: the best other local maximum of the scan. Where there is one,
    # refine it as well and keep the better of the two optima.
    rows = np.arange(m)
    is_peak = (scan_values >= np.roll(scan_values, 1, axis=1)) & (scan_values >= np.roll(scan_values, -1, axis=1))
    distance = np.abs((np.arange(_PAN_SCAN)[None, :] - best_k[:, None] + _PAN_SCAN // 2) % _PAN_SCAN - _PAN_SCAN // 2)
    others = np.where(is_peak & (distance > 1), scan_values, -np.inf)
    second_k = np.argmax(others, axis=1)
    has_second = np.isfinite(others[rows, second_k])
    sub = np.nonzero(has_second)[0]
    basin_rows = np.concatenate([rows, sub])
    basin_k = np.concatenate([best_k, second_k[sub]])
    left, right = (basin_k - 1) % _PAN_SCAN, (basin_k + 1) % _PAN_SCAN
    samples = (scan_tilt[basin_rows, left], scan_values[basin_rows, left],
               scan_tilt[basin_rows, basin_k], scan_values[basin_rows, basin_k],
               scan_tilt[basin_rows, right], scan_values[basin_rows, right])
    pan_b, tilt_b, value_b = _refine(camera, pts, basin_rows, centre_pan[basin_rows] + offsets[basin_k],
                                     samples, step)
    pan, tilt, value = pan_b[:m], tilt_b[:m], value_b[:m]
    if sub.size:
        better = value_b[m:] > value[sub]
        pan[sub[better]] = pan_b[m:][better]
        tilt[sub[better]] = tilt_b[m:][better]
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
