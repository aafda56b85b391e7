"""The best-view solve of :mod:`fovgym.geometry.visibility` as one compiled loop per optical
centre (numba, ``cache=True``).

The method is the one the visibility module's docstring states: for a pan, the certified
tilt solve of the concave problem max_tau min_k T_k(tau) (a bracket, Newton steps to the
crossing of its two end terms, a tangent-line certificate, a fallback bisection); over the
pan, a scan of 20 pans and the refinement of the best and of the second-best local maximum
by halving triples down to 1e-5 rad. Every value is float64, and each centre's answer is the
same whatever batch it comes in (two new pans per halving for every centre).

Frames and units: world m and rad; a point's offset from the optical centre is (x, y, z);
for a pan psi, forward f = x cos psi + y sin psi, lateral l = |y cos psi - x sin psi|.
Margins are px.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from fovgym.geometry.camera import VERY_NEGATIVE_PX

_TILT_BISECTIONS = 19              # fallback bisection of the admissible tilts (~1e-6 rad)
_COLD_BISECTIONS = 8               # halvings before the Newton polish when not warm-started
_SCAN_BISECTIONS = 3               # the same for the coarse pan scan
_NEWTON_STEPS = 3
_ACTIVE_ROUNDS = 3                 # bracket updates when the end terms' crossing is not the optimum
_CERT_TOL = 1e-3                   # px: certified tilts are optimal to within this
_WARM_HALFWIDTH = 2e-3             # rad added to the neighbours' tilt difference for a warm bracket
_PAN_SCAN = 20
_PAN_TOL = 1e-5                    # rad: the pan refinement stops at this grid spacing
_REFINE_ROUNDS = int(math.ceil(math.log(2 * math.pi / _PAN_SCAN / _PAN_TOL) / math.log(2.0)))
_DEPTH_FLOOR = 1e-200              # behind the camera: a huge ratio, no division by zero
_NEAR = 1e-24                      # f^2 + z^2 below this: the point sits at the optical centre
_HALF_PI = 1.5707963                # the angular spread at which tan is capped (as before)


@numba.njit(cache=True, nogil=True)
def _set_pan(x, y, z, pan, f, lat):  # pragma: no cover - compiled
    """Fill forward ``f`` and lateral ``lat`` for this pan; return the extreme elevations
    (eta_lo, eta_hi) of the points in the vertical plane of the optical axis, rad."""
    c, s = math.cos(pan), math.sin(pan)
    all_front = True
    for i in range(x.shape[0]):
        f[i] = x[i] * c + y[i] * s
        lat[i] = abs(y[i] * c - x[i] * s)
        if f[i] * f[i] + z[i] * z[i] <= _NEAR:
            lat[i] = 1e12                              # can never be imaged
        if f[i] <= 0.0:
            all_front = False
    lo, hi = math.inf, -math.inf
    if all_front:                                      # atan is monotone: two calls, not N
        for i in range(x.shape[0]):
            slope = z[i] / f[i]
            lo, hi = min(lo, slope), max(hi, slope)
        return math.atan(lo), math.atan(hi)
    for i in range(x.shape[0]):
        eta = math.atan2(z[i], f[i])
        lo, hi = min(lo, eta), max(hi, eta)
    return lo, hi


@numba.njit(cache=True, nogil=True)
def _evaluate(f, z, lat, eta_lo, eta_hi, tau, cam):  # pragma: no cover - compiled
    """(smallest margin, whether it rises with tau, active term) at tilt tau: the term is
    the point index for a horizontal term, N for T_up, N + 1 for T_down."""
    return _evaluate_at(f, z, lat, eta_lo, eta_hi, tau, math.cos(tau), math.sin(tau), cam)


@numba.njit(cache=True, nogil=True)
def _evaluate_at(f, z, lat, eta_lo, eta_hi, tau, c, s, cam):  # pragma: no cover - compiled
    """_evaluate with the tilt's cosine c and sine s given."""
    cx, cy, fx, fy = cam[0], cam[1], cam[2], cam[3]
    worst, worst_ratio = 0, -1.0
    for i in range(f.shape[0]):
        ratio = lat[i] / max(f[i] * c + z[i] * s, _DEPTH_FLOOR)
        if ratio > worst_ratio:
            worst, worst_ratio = i, ratio
    h_min = cx - fx * worst_ratio
    up, down = eta_hi - tau, tau - eta_lo
    top = up >= down
    v_min = cy - fy * math.tan(min(max(up, down), _HALF_PI))
    if h_min < v_min:
        return h_min, z[worst] * c - f[worst] * s > 0.0, worst
    return v_min, top, f.shape[0] if top else f.shape[0] + 1


@numba.njit(cache=True, nogil=True)
def _term(f, z, lat, eta_lo, eta_hi, term, cam):  # pragma: no cover - compiled
    """Term ``term`` in the form T(tau) = k - g (a cos tau + b sin tau + e) / (p cos tau +
    q sin tau): a horizontal term (a = b = 0, e = |l|, (p, q) = (f, z)) or T_up / T_down."""
    n = f.shape[0]
    if term < n:
        return cam[0], cam[2], 0.0, 0.0, lat[term], f[term], z[term]
    eta = eta_hi if term == n else eta_lo
    ce, se = math.cos(eta), math.sin(eta)
    if term == n:
        return cam[1], cam[3], se, -ce, 0.0, ce, se
    return cam[1], cam[3], -se, ce, 0.0, ce, se


@numba.njit(cache=True, nogil=True)
def _term_value(t, c, s):  # pragma: no cover - compiled
    """T and dT/dtau (px, px/rad) of term ``t`` at the tilt with cosine c and sine s."""
    k, g, a, b, e, p, q = t
    num = a * c + b * s + e
    den = max(p * c + q * s, 1e-100)
    ratio = num / den
    return k - g * ratio, -g * ((b * c - a * s) - ratio * (q * c - p * s)) / den


@numba.njit(cache=True, nogil=True)
def _polish(lo, hi, rise, fall, same):  # pragma: no cover - compiled
    """Tilt where the rising and the falling term cross inside [lo, hi] (Newton steps kept
    in the bracket), or the peak of one horizontal term active at both ends."""
    if same:
        return min(max(math.atan2(rise[6], rise[5]), lo), hi)
    tau = 0.5 * (lo + hi)
    for _ in range(_NEWTON_STEPS):
        c, s = math.cos(tau), math.sin(tau)
        t_r, s_r = _term_value(rise, c, s)
        t_f, s_f = _term_value(fall, c, s)
        slope = s_r - s_f
        step = (t_r - t_f) / slope if slope > 0.0 else 0.0
        tau = min(max(tau - step, lo), hi)
        if abs(step) < 1e-10:              # converged: the error left is of order step^2
            break
    return tau


@numba.njit(cache=True, nogil=True)
def _certify(f, z, lat, eta_lo, eta_hi, cam, tau, rise, fall, at_lo, at_hi, span):  # pragma: no cover
    """The margin at tau and whether it is the maximum within _CERT_TOL px: each term is
    concave, so it lies below its tangent line, and max(T_rise, T_fall) at tau (a slope of
    the wrong sign charged over the whole admissible span) bounds the optimum."""
    c, s = math.cos(tau), math.sin(tau)
    value = _evaluate_at(f, z, lat, eta_lo, eta_hi, tau, c, s, cam)[0]
    t_r, s_r = _term_value(rise, c, s)
    t_f, s_f = _term_value(fall, c, s)
    left = -math.inf if at_lo else t_r + max(-s_r, 0.0) * span
    right = -math.inf if at_hi else t_f + max(s_f, 0.0) * span
    ok = max(left, right) - value <= _CERT_TOL + 1e-9 * abs(value)
    return value, ok and math.isfinite(value)


@numba.njit(cache=True, nogil=True)
def _admissible(eta_lo, eta_hi, limits):  # pragma: no cover - compiled
    """(lo, hi): the tilts within ``limits`` that keep every point in front of the camera
    (empty where lo > hi), rad."""
    return max(eta_hi - math.pi / 2 + 1e-9, limits[0]), min(eta_lo + math.pi / 2 - 1e-9, limits[1])


@numba.njit(cache=True, nogil=True)
def _solve_tilt(f, z, lat, eta_lo, eta_hi, cam, limits, bisections, warm, guess, halfwidth,
                fallback):  # pragma: no cover - compiled
    """Best tilt and its margin for the pan set in f, lat (see _set_pan), with the terms
    that certify it: (tau, margin, rising term, falling term, state), state 0 for a
    certified crossing, 1 / 2 for a certified optimum at the lower / upper admissible tilt
    and 3 where nothing is certified (no terms to reuse).

    The bracket [lo, hi], margin rising at lo and falling at hi, comes from guess +-
    halfwidth where that brackets (``warm``), else from ``bisections`` halvings of the
    admissible tilts; the crossing of its end terms is polished and certified; uncertified
    answers are bisected when ``fallback`` (else kept: a valid lower bound)."""
    lo_adm, hi_adm = _admissible(eta_lo, eta_hi, limits)
    if lo_adm > hi_adm:                                # no tilt puts every point in front
        tau = min(max(0.5 * (eta_lo + eta_hi), limits[0]), limits[1])
        return tau, VERY_NEGATIVE_PX * (1.0 + (eta_hi - eta_lo)), -1, -1, 3
    for attempt in range(2):
        cold = not warm or attempt == 1
        if cold:
            lo, hi = lo_adm, hi_adm
        else:
            lo = min(max(guess - halfwidth, lo_adm), hi_adm)
            hi = min(max(guess + halfwidth, lo_adm), hi_adm)
        _, rise_lo, term_lo = _evaluate(f, z, lat, eta_lo, eta_hi, lo, cam)
        _, rise_hi, term_hi = _evaluate(f, z, lat, eta_lo, eta_hi, hi, cam)
        at_lo = not rise_lo and lo <= lo_adm
        at_hi = rise_hi and hi >= hi_adm and not at_lo
        inside = rise_lo and not rise_hi
        if at_lo or at_hi or inside or cold:
            break
    if cold and inside:
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            _, rising, term = _evaluate(f, z, lat, eta_lo, eta_hi, mid, cam)
            if rising:
                lo, term_lo = mid, term
            else:
                hi, term_hi = mid, term
    # polish the crossing of the end terms and certify it
    span = hi_adm - lo_adm
    rise_term = term_hi if at_hi else term_lo
    fall_term = term_lo if at_lo else term_hi
    rise = _term(f, z, lat, eta_lo, eta_hi, rise_term, cam)
    fall = _term(f, z, lat, eta_lo, eta_hi, fall_term, cam)
    if at_lo:
        tau = lo_adm
    elif at_hi:
        tau = hi_adm
    else:
        tau = _polish(lo, hi, rise, fall, rise_term == fall_term)
    value, ok = _certify(f, z, lat, eta_lo, eta_hi, cam, tau, rise, fall, at_lo, at_hi, span)
    state = 1 if at_lo else (2 if at_hi else 0)
    if not (at_lo or at_hi):
        # a third term lower at the crossing: shrink the bracket to it and cross again
        for _ in range(_ACTIVE_ROUNDS):
            if ok:
                break
            _, rising, term = _evaluate(f, z, lat, eta_lo, eta_hi, tau, cam)
            if rising:
                lo, term_lo = tau, term
            else:
                hi, term_hi = tau, term
            rise = _term(f, z, lat, eta_lo, eta_hi, term_lo, cam)
            fall = _term(f, z, lat, eta_lo, eta_hi, term_hi, cam)
            cand = _polish(lo, hi, rise, fall, term_lo == term_hi)
            v, ok = _certify(f, z, lat, eta_lo, eta_hi, cam, cand, rise, fall, False, False, span)
            rise_term, fall_term = term_lo, term_hi
            if v > value:
                tau, value = cand, v
    if not ok:
        state = 3
    if fallback and not ok:
        lo, hi = lo_adm, hi_adm
        for _ in range(_TILT_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if _evaluate(f, z, lat, eta_lo, eta_hi, mid, cam)[1]:
                lo = mid
            else:
                hi = mid
        tau = 0.5 * (lo + hi)
        value = _evaluate(f, z, lat, eta_lo, eta_hi, tau, cam)[0]
    return tau, max(value, VERY_NEGATIVE_PX), rise_term, fall_term, state


@numba.njit(cache=True, nogil=True)
def _solve_tilt_hinted(f, z, lat, eta_lo, eta_hi, cam, limits, guess, halfwidth, rise_term, fall_term,
                       state, bisections, warm, fallback):  # pragma: no cover - compiled
    """_solve_tilt warm-started from a nearby pan's solution (its tilt guess and its
    certifying terms and state): the crossing of those two terms, or the same tilt limit,
    is tried first and kept if the certificate proves it here too (one evaluation); else
    _solve_tilt with the last three arguments."""
    if state != 3:
        lo_adm, hi_adm = _admissible(eta_lo, eta_hi, limits)
        if lo_adm <= hi_adm:
            rise = _term(f, z, lat, eta_lo, eta_hi, rise_term, cam)
            fall = _term(f, z, lat, eta_lo, eta_hi, fall_term, cam)
            if state == 1:
                tau = lo_adm
            elif state == 2:
                tau = hi_adm
            else:
                lo = min(max(guess - halfwidth, lo_adm), hi_adm)
                hi = min(max(guess + halfwidth, lo_adm), hi_adm)
                tau = _polish(lo, hi, rise, fall, rise_term == fall_term)
            value, ok = _certify(f, z, lat, eta_lo, eta_hi, cam, tau, rise, fall, state == 1, state == 2,
                                 hi_adm - lo_adm)
            if ok:
                return tau, max(value, VERY_NEGATIVE_PX), rise_term, fall_term, state
    return _solve_tilt(f, z, lat, eta_lo, eta_hi, cam, limits, bisections, warm, guess, halfwidth, fallback)


@numba.njit(cache=True, nogil=True)
def _refine(x, y, z, f, lat, cam, limits, centre, nodes, step):  # pragma: no cover - compiled
    """Best pan within one scan step either side of the scan sample ``centre``: each round
    evaluates the two pans halfway between the middle of the triple and its ends and keeps
    the best inner one with its neighbours (no unimodality over the bracket is assumed).
    A new pan's tilt is warm-started between its neighbours' and from the middle's
    certifying terms.

    nodes: (3, 5) float array, the left, middle and right scan samples as (tilt, margin,
    rising term, falling term, state), overwritten. Returns (pan, tilt, margin)."""
    best = 1
    for k in (0, 2):
        if nodes[k, 1] > nodes[best, 1]:
            best = k
    best_pan = centre + (best - 1) * step
    best_tilt, best_val = nodes[best, 0], nodes[best, 1]
    width = step
    grid = np.empty((5, 5))
    pans = np.empty(5)
    for _ in range(_REFINE_ROUNDS):
        grid[0], grid[2], grid[4] = nodes[0], nodes[1], nodes[2]
        t_c = nodes[1, 0]
        for side in (-1, 1):
            pan = centre + 0.5 * side * width
            t_end = nodes[1 + side, 0]
            eta_lo, eta_hi = _set_pan(x, y, z, pan, f, lat)
            tau, value, rise, fall, state = _solve_tilt_hinted(
                f, z, lat, eta_lo, eta_hi, cam, limits, t_c + 0.5 * (t_end - t_c),
                0.5 * abs(t_end - t_c) + _WARM_HALFWIDTH, int(nodes[1, 2]), int(nodes[1, 3]), int(nodes[1, 4]),
                _COLD_BISECTIONS, True, True)
            row = 2 + side
            grid[row, 0], grid[row, 1], grid[row, 2], grid[row, 3], grid[row, 4] = tau, value, rise, fall, state
        for k in range(5):
            pans[k] = centre + 0.5 * (k - 2) * width
        top = 0
        for k in range(1, 5):
            if grid[k, 1] > grid[top, 1]:
                top = k
        if grid[top, 1] > best_val:
            best_pan, best_tilt, best_val = pans[top], grid[top, 0], grid[top, 1]
        j = 1
        for k in (2, 3):
            if grid[k, 1] > grid[j, 1]:
                j = k
        nodes[0], nodes[1], nodes[2] = grid[j - 1], grid[j], grid[j + 1]
        centre = pans[j]
        width *= 0.5
    return best_pan, best_tilt, best_val


@numba.njit(cache=True, nogil=True)
def best_views(points, centres, cam, limits, pan_out, tilt_out, value_out):  # pragma: no cover - compiled
    """Best pan, tilt (rad, world frame; pan not wrapped) and solver margin (px) for each
    centre, written into the output arrays.

    points: (N, 3) world feature points (the hull vertices suffice), m; centres: (M, 3), m;
    cam: (cx, cy, fx, fy) px; limits: (min, max) tilt, rad."""
    n = points.shape[0]
    x, y, z = np.empty(n), np.empty(n), np.empty(n)
    f, lat = np.empty(n), np.empty(n)
    scan = np.empty((_PAN_SCAN, 5))             # per scan pan: tilt, margin, terms, state
    nodes = np.empty((3, 5))
    step = 2.0 * math.pi / _PAN_SCAN
    for m in range(centres.shape[0]):
        sum_x, sum_y = 0.0, 0.0
        for i in range(n):
            x[i] = points[i, 0] - centres[m, 0]
            y[i] = points[i, 1] - centres[m, 1]
            z[i] = points[i, 2] - centres[m, 2]
            h = max(math.hypot(x[i], y[i]), 1e-300)
            sum_x += x[i] / h
            sum_y += y[i] / h
        azimuth = math.atan2(sum_y, sum_x)
        # a coarse scan over the whole circle (under a steep tilt the pan acts almost like a
        # roll of the image, so the best pan can lie far from the points' azimuths)
        best_k = 0
        for k in range(_PAN_SCAN):
            eta_lo, eta_hi = _set_pan(x, y, z, azimuth - math.pi + k * step, f, lat)
            if k == 0:
                tau, value, rise, fall, state = _solve_tilt(f, z, lat, eta_lo, eta_hi, cam, limits, _SCAN_BISECTIONS,
                                                            False, 0.0, 0.0, False)
            else:                                      # first from the last pan's terms
                tau, value, rise, fall, state = _solve_tilt_hinted(
                    f, z, lat, eta_lo, eta_hi, cam, limits, scan[k - 1, 0], 4.0, int(scan[k - 1, 2]),
                    int(scan[k - 1, 3]), int(scan[k - 1, 4]), _SCAN_BISECTIONS, False, False)
            scan[k, 0], scan[k, 1], scan[k, 2], scan[k, 3], scan[k, 4] = tau, value, rise, fall, state
            if value > scan[best_k, 1]:
                best_k = k
        # the best other local maximum of the scan, more than one step from the best
        second_k, second_v = -1, -math.inf
        for k in range(_PAN_SCAN):
            v = scan[k, 1]
            before, after = scan[(k - 1) % _PAN_SCAN, 1], scan[(k + 1) % _PAN_SCAN, 1]
            distance = abs((k - best_k + _PAN_SCAN + _PAN_SCAN // 2) % _PAN_SCAN - _PAN_SCAN // 2)
            if v >= before and v >= after and distance > 1 and v > second_v:
                second_k, second_v = k, v
        for b in range(2 if second_k >= 0 else 1):
            k = best_k if b == 0 else second_k
            nodes[0], nodes[1], nodes[2] = scan[(k - 1) % _PAN_SCAN], scan[k], scan[(k + 1) % _PAN_SCAN]
            pan, tilt, value = _refine(x, y, z, f, lat, cam, limits, azimuth - math.pi + k * step, nodes, step)
            if b == 0 or value > value_out[m]:
                pan_out[m], tilt_out[m], value_out[m] = pan, tilt, value
