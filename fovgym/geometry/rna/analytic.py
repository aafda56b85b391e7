"""The paper's analytic RNA (Section III), step by step, in the world frame.

The paper works in the robot frame with a known optical centre. We build the regions
once for the whole workspace, in the world frame (z up, m, rad), on "Plane H", the
horizontal plane z = h_c = ``camera.mount_height`` where the optical centre moves.
The planning apertures ``camera.for_planning()`` are used: theta (horizontal), phi
(vertical).

Steps (each a function below):

1. :func:`mean_normal`, :func:`box_frame`: bh0 = mean unit normal of the markers,
   bh1 = normalize(z x bh0) (horizontal, "right" as seen from in front; x when bh0 || z,
   as ``Marker.axes``), bh2 = bh0 x bh1 (up the marker plane), t1 = bh1 x z (horizontal,
   towards the camera side). alpha = acos(bh0_z) (eq. 1-3, 8-10).
2. :func:`extreme_points`: P_l, P_r, P_t, P_b.
3. :func:`constraint_box`: the boxes BH and BV (eq. 4-7, 11-13).
4. :func:`circle_parameters`: l, r, d (eq. 14-16 with theta for BH, 23-25 with phi for BV).
5. :func:`rnh_vertices`, :func:`rnh_polygon`: RNH = rectangle H1 H2 H3 H4 + half ellipse
   (eq. 17-22), cut by :func:`rnh_cap`.
6. :func:`sv_profile`, :func:`section_interval`, :func:`rnv_polygon`: RNV = section of
   S_v with Plane H (eq. 26-31).
7. :func:`analytic_rna`: RNA = RNH u RNV, clipped to the workspace.

Decisions where the paper is ambiguous or needs a viewpoint (each repeated at its step):

* Extreme points and boxes without a viewpoint. The paper takes P_l, P_r, P_t, P_b from
  the current image and projects P_t, P_b (P_l, P_r) onto BH (BV) along the ray to the
  optical centre. A region for the whole plane has no single viewpoint, so we look at
  the markers head-on: the projection of eq. 4 and 11 is along bh0 (orthographic),
  "left/right" are min/max along bh1 and "top/bottom" max/min along bh2. BH and BV then
  coincide: the bounding rectangle of the feature points in (bh1, bh2), in the plane
  through the points' centroid with normal bh0. For coplanar markers this is exact.
* Corner names: A top-left, B top-right, C bottom-right, D bottom-left (AB || bh1,
  AD || -bh2), read from eq. 6-7 (A lies on the side through P_l at the height of P_t).
* Extension Sh (Fig. HExtern): the inscribed-angle shape of one chord of BH (rectangle
  2r x d plus half disc of radius r, in the plane (bh1, bh0)) swept along the whole line
  of bh2, i.e. an infinite prism. Its section with Plane H is exactly eq. 17-22
  (a = r/sin(alpha), c = d/sin(alpha): a horizontal line crosses a slab tilted by
  alpha over 1/sin(alpha) of its thickness). The same formula serves acute and obtuse
  alpha: only the trace line P Q of the marker plane moves, in front of the marker's
  foot for an acute alpha with the camera below the marker centre, behind it for an
  obtuse one (eq. 20-21 with P, Q on the sides AD, BC extended).
* Cap: the prism is unbounded along bh2, so for alpha near 0 or pi (or a marker far
  above Plane H) its section blows up. The unextended Sh_ABCD lies inside the ball of
  radius (d + r) + ``|AD|/2`` around the box centre (every point of a rotated disc segment
  is within d + r of its chord's midpoint), so RNH is cut by that ball's section: still
  a superset of the paper's Sh_ABCD, but bounded (this is our addition; it never cuts
  the region of a vertical marker whose box Plane H crosses). sin(alpha) is floored at
  1e-3 so that nothing divides by zero before the cut.
* Eq. 24-25 print theta, but the vertical box subtends the vertical aperture phi: we use
  phi. Apertures above pi/2 give d < 0: there is no rectangle, and the half disc becomes
  the exact minor disc segment over the chord (width l, depth d + r).
* Eq. 27 and 31 print J' = J + d bv1, but J' must lie at depth d in front of the box
  (the text needs J'_z != J_z): we read bv0. S_v is then the prism with side profile
  J J' [half disc of radius r] N' N in the plane (bh2, bh0), swept along bh1 over the
  front face J K M N (eq. 26-30: the box widened by d + r on each side along bh1 and
  by (2r - l)/2 along bh2).
* The paper's cases (h_c against the heights of J, J', N, N' and the arc: Plane H above
  S_v, through J N and J J' as in its Fig. Vqie1, through the arc, through N N', below
  S_v; which of J, N is higher depends on the sign of alpha - pi/2) are the pairs of
  profile edges that the line z = h_c crosses. The profile is convex, so clipping that
  line against it (:func:`section_interval`) covers every case at once, for acute and
  obtuse alpha, and yields "Plane H does not meet S_v" as an empty RNV. RNV is then the
  rectangle V1 V2 V3 V4 (V1 V4 on the J side, V2 V3 on the K side).
* One-sided markers: as in the paper (rotations by +-pi/2 only), the regions lie on the
  side the normal points to. The exact region treats points as transparent and is also
  infeasible close behind the markers; that part is not reproduced.
* Tilt limits are not part of the paper's construction and are ignored here.
* All regions are clipped to ``scenario.workspace``, the domain of the exact region.

Curves are polylines: ``ARC_SEGMENTS`` segments per half ellipse or half disc.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from fovgym.geometry.detection import VisibilityModel, parse_model
from fovgym.geometry.rna.hidden import with_camera_model
from fovgym.geometry.rna.region import MIN_AREA, RNARegion, clean_area
from fovgym.geometry.scenario import Marker, Scenario, check_scenario

ARC_SEGMENTS = 64
"""Polyline segments per half ellipse (RNH), half disc (S_v profile) and cap half. The
arcs are inscribed (at most r (1 - cos(pi/128)) ~ 3e-4 r inside the curve); the cap is
circumscribed."""

MIN_SIN_ALPHA = 1e-3
"""Floor of sin(alpha) in a = r/sin(alpha), c = d/sin(alpha) (the cap cuts the rest)."""

_Z = np.array([0.0, 0.0, 1.0])


# ---------------------------------------------------------------------------- frames
@dataclass(frozen=True)
class BoxFrame:
    """Unit vectors of the box frame, world frame: ``bh0`` normal (towards the camera
    side), ``bh1`` horizontal along the box, ``bh2`` = bh0 x bh1 up the box plane,
    ``t1`` = bh1 x z horizontal towards the camera side; ``alpha`` = acos(bh0_z), rad."""

    bh0: np.ndarray
    bh1: np.ndarray
    bh2: np.ndarray
    t1: np.ndarray
    alpha: float


def mean_normal(markers: tuple[Marker, ...]) -> np.ndarray:
    """(3,) bh0 = bv0: normalised mean of the markers' unit normals (world frame).

    Opposite normals cancel; then the first marker's normal is used."""
    normals = np.array([m.normal / np.linalg.norm(m.normal) for m in markers])
    mean = normals.mean(axis=0)
    norm = float(np.linalg.norm(mean))
    return normals[0] if norm < 1e-9 else mean / norm


def box_frame(bh0: np.ndarray) -> BoxFrame:
    """Eq. 1-3 (and 8-10): bh1 = normalize(z x bh0) (x when bh0 || z), bh2 = bh0 x bh1."""
    bh1 = np.cross(_Z, bh0)
    norm = float(np.linalg.norm(bh1))
    bh1 = np.array([1.0, 0.0, 0.0]) if norm < 1e-9 else bh1 / norm
    bh2 = np.cross(bh0, bh1)
    t1 = np.cross(bh1, _Z)
    alpha = math.acos(float(np.clip(bh0[2], -1.0, 1.0)))
    return BoxFrame(bh0=bh0, bh1=bh1, bh2=bh2, t1=t1, alpha=alpha)


# ---------------------------------------------------------------------------- boxes
@dataclass(frozen=True)
class ExtremePoints:
    """P_l, P_r, P_t, P_b: (3,) world points, m, extreme along bh1 (left/right) and bh2
    (bottom/top) as seen head-on from the camera side."""

    left: np.ndarray
    right: np.ndarray
    top: np.ndarray
    bottom: np.ndarray


def extreme_points(points: np.ndarray, frame: BoxFrame) -> ExtremePoints:
    """Extreme feature points (points (N, 3), world, m).

    The image extremes depend on the viewpoint; for a region over the whole plane we
    take them in the head-on view: P_l/P_r = min/max of bh1 . p, P_b/P_t = min/max of
    bh2 . p."""
    s1 = points @ frame.bh1
    s2 = points @ frame.bh2
    return ExtremePoints(left=points[np.argmin(s1)], right=points[np.argmax(s1)],
                         top=points[np.argmax(s2)], bottom=points[np.argmin(s2)])


@dataclass(frozen=True)
class ConstraintBox:
    """A box BH or BV: the rectangle A B C D (world, m) in the plane bh0 . x = depth.

    ``centre`` (3,) is the rectangle's centre; ``width`` = ``|AB|`` along bh1 and
    ``height`` = ``|AD|`` along bh2, m. A top-left, B top-right, C bottom-right, D bottom-left."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    centre: np.ndarray
    width: float
    height: float


def constraint_box(points: np.ndarray, frame: BoxFrame) -> ConstraintBox:
    """BH (eq. 4-7) and BV (eq. 11-13) for feature points (N, 3), world, m.

    The paper projects P_t, P_b onto BH (P_l, P_r onto BV) along the ray to the optical
    centre; with no viewpoint we project along bh0, so both boxes are the bounding
    rectangle of the points in (bh1, bh2), in the plane through their centroid."""
    ext = extreme_points(points, frame)
    depth = float(np.mean(points @ frame.bh0))
    left, right = ext.left @ frame.bh1, ext.right @ frame.bh1
    bottom, top = ext.bottom @ frame.bh2, ext.top @ frame.bh2

    def corner(s1: float, s2: float) -> np.ndarray:
        return depth * frame.bh0 + s1 * frame.bh1 + s2 * frame.bh2

    return ConstraintBox(a=corner(left, top), b=corner(right, top), c=corner(right, bottom),
                         d=corner(left, bottom), centre=corner(0.5 * (left + right), 0.5 * (top + bottom)),
                         width=float(right - left), height=float(top - bottom))


@dataclass(frozen=True)
class CircleParameters:
    """Inscribed-angle circle of a chord: ``length`` chord length l, ``r`` radius, ``d`` distance
    of the centre from the chord (negative for apertures above pi/2), m."""

    length: float
    r: float
    d: float

    @property
    def depth(self) -> float:
        """max(d, 0), m: depth of the rectangle part (none for apertures above pi/2)."""
        return max(self.d, 0.0)

    @property
    def apex(self) -> float:
        """d + r, m: the deepest point of the shape, l / (2 tan(aperture / 2))."""
        return self.d + self.r

    @property
    def beta0(self) -> float:
        """Start angle of the arc, rad: 0 for d >= 0 (half disc), asin(-d/r) for d < 0
        (the minor segment over the chord itself)."""
        return math.asin(min(max(-self.d, 0.0) / self.r, 1.0)) if self.r > 0 else 0.0

    @property
    def half_width(self) -> float:
        """Half width of the shape along the chord, m: r for d >= 0, l/2 for d < 0."""
        return self.r * math.cos(self.beta0)

    @property
    def reach(self) -> float:
        """Largest distance of the shape from the chord's midpoint, m: d + r (>= l/2)
        for d >= 0, l/2 for d < 0."""
        return max(self.apex, 0.5 * self.length)

    def arc(self) -> np.ndarray:
        """(ARC_SEGMENTS + 1, 2) arc points (along chord, depth), m, about the chord's
        midpoint: circle of radius r about (0, d), from (+half_width, depth) to
        (-half_width, depth) through the apex (0, d + r)."""
        beta = np.linspace(self.beta0, math.pi - self.beta0, ARC_SEGMENTS + 1)
        return np.column_stack([self.r * np.cos(beta), self.d + self.r * np.sin(beta)])


def circle_parameters(length: float, aperture: float) -> CircleParameters:
    """Eq. 14-16 (BH, aperture theta) and 23-25 (BV, aperture phi; the paper prints theta):
    the chord of length l = ``length`` (m) subtends ``aperture`` (rad) on a circle of radius
    r = l / (2 sin) whose centre is d = l / (2 tan) from the chord."""
    return CircleParameters(length=length, r=length / (2.0 * math.sin(aperture)),
                            d=length / (2.0 * math.tan(aperture)))


def chord_shape(circle: CircleParameters) -> np.ndarray:
    """(K, 2) ring (along chord, depth), m, of the extended inscribed-angle shape of one
    chord (Fig. HExtern, right): the rectangle 2r x d on the chord plus the half disc of
    radius r (corners (-r, 0), (r, 0), (r, d), arc, (-r, d)). For apertures above pi/2
    (d < 0) it is the exact minor disc segment over the chord."""
    w, c = circle.half_width, circle.depth
    return np.vstack([[-w, 0.0], [w, 0.0], [w, c], circle.arc()[1:-1], [-w, c]])


# ---------------------------------------------------------------------------- Plane H
@dataclass(frozen=True)
class PlaneH:
    """Local coordinates on Plane H (z = ``h_c``, m): sigma along bh1 and tau along t1
    (towards the camera side), m, from the foot of the box centre."""

    origin_xy: np.ndarray
    bh1_xy: np.ndarray
    t1_xy: np.ndarray
    h_c: float

    def to_world(self, local: np.ndarray) -> np.ndarray:
        """(K, 2) local (sigma, tau) -> (K, 2) world (x, y), m."""
        return self.origin_xy + local[:, :1] * self.bh1_xy + local[:, 1:] * self.t1_xy

    def polygon(self, local: np.ndarray) -> BaseGeometry:
        """A valid polygon from a local (K, 2) ring, or an empty one if it has no area."""
        if len(local) < 3 or not np.all(np.isfinite(local)):
            return Polygon()
        poly = Polygon(self.to_world(local))
        if not poly.is_valid:
            poly = shapely.make_valid(poly)
        return poly if poly.area > MIN_AREA else Polygon()


def plane_h(box: ConstraintBox, frame: BoxFrame, h_c: float) -> PlaneH:
    """Plane H at height ``h_c`` (m) with local axes from the box frame."""
    return PlaneH(origin_xy=box.centre[:2].copy(), bh1_xy=frame.bh1[:2].copy(),
                  t1_xy=frame.t1[:2].copy(), h_c=h_c)


# ---------------------------------------------------------------------------- RNH
@dataclass(frozen=True)
class RNHVertices:
    """Eq. 17-22 in Plane H local coordinates (sigma, tau), m: the corners H1..H4 of the
    rectangle (H1 H2 on the trace P Q of the box plane), the half ellipse's semi-axes
    ``a`` (along t1) and ``b`` (along bh1) about ``ellipse_centre``, and the rectangle
    depth ``c`` along t1. ``beta0`` (rad) is 0 except for apertures above pi/2."""

    h1: np.ndarray
    h2: np.ndarray
    h3: np.ndarray
    h4: np.ndarray
    a: float
    b: float
    c: float
    ellipse_centre: np.ndarray
    beta0: float


def rnh_vertices(box: ConstraintBox, frame: BoxFrame, circle: CircleParameters, h_c: float) -> RNHVertices:
    """H1..H4, a, b, c of RNH (eq. 17-22), Plane H local coordinates, m.

    Sh is the prism of :func:`chord_shape` (rectangle 2r x d plus half disc r) along bh2.
    A point of Plane H at local tau lies t = sin(alpha)(tau - tau0) in front of the box
    plane, tau0 = -cos(alpha)(h_c - z0)/sin(alpha) being the trace P Q (t = 0); depths
    scale by 1/sin(alpha): a = r/sin, b = r, c = d/sin. ``H1 = P - (2r - l)/2 AB/|AB|``,
    ``H2 = Q + (2r - l)/2 AB/|AB|`` (2r wide about the box centre), H3 = H2 + c t1,
    H4 = H1 + c t1. The same for acute and obtuse alpha: the sign of cos(alpha) puts the
    trace in front of or behind the foot of the box centre."""
    sin_a = max(math.sin(frame.alpha), MIN_SIN_ALPHA)
    tau0 = -math.cos(frame.alpha) * (h_c - float(box.centre[2])) / sin_a
    w, c = circle.half_width, circle.depth / sin_a
    h1, h2 = np.array([-w, tau0]), np.array([w, tau0])
    return RNHVertices(h1=h1, h2=h2, h3=h2 + [0.0, c], h4=h1 + [0.0, c], a=circle.r / sin_a,
                       b=circle.r, c=c, ellipse_centre=np.array([0.0, tau0 + circle.d / sin_a]),
                       beta0=circle.beta0)


def rnh_ring(v: RNHVertices) -> np.ndarray:
    """(K, 2) local ring of RNH, m: H1 H2 H3, the half ellipse (a, b) from H3 to H4, H4."""
    beta = np.linspace(v.beta0, math.pi - v.beta0, ARC_SEGMENTS + 1)[1:-1]
    arc = v.ellipse_centre + np.column_stack([v.b * np.cos(beta), v.a * np.sin(beta)])
    return np.vstack([v.h1, v.h2, v.h3, arc, v.h4])


def rnh_cap(box: ConstraintBox, circle: CircleParameters, h_c: float) -> np.ndarray | None:
    """(K, 2) local ring of the section of the ball that holds Sh_ABCD, or None.

    Every rotated disc segment of a chord lies within ``circle.reach`` (d + r) of the
    chord's midpoint, and the midpoints lie within ``|AD|/2`` of the box centre; the ball of
    radius ``R = reach + |AD|/2`` about the box centre thus holds Sh_ABCD. Its section with
    Plane H is a disc about the foot of the centre (the local origin); the polygon is
    circumscribed so it holds the disc."""
    radius = circle.reach + 0.5 * box.height
    height = h_c - float(box.centre[2])
    if abs(height) >= radius:
        return None
    rho = math.sqrt(radius * radius - height * height) / math.cos(math.pi / (2 * ARC_SEGMENTS))
    beta = np.linspace(0.0, 2.0 * math.pi, 2 * ARC_SEGMENTS, endpoint=False)
    return np.column_stack([rho * np.cos(beta), rho * np.sin(beta)])


def rnh_polygon(box: ConstraintBox, frame: BoxFrame, circle: CircleParameters, plane: PlaneH) -> BaseGeometry:
    """RNH on the ground plane (world x, y, m): rectangle + half ellipse, cut by the cap."""
    cap = rnh_cap(box, circle, plane.h_c)
    if cap is None or circle.r <= 0.0:
        return Polygon()
    region = plane.polygon(rnh_ring(rnh_vertices(box, frame, circle, plane.h_c)))
    return region if region.is_empty else shapely.intersection(region, plane.polygon(cap))


# ---------------------------------------------------------------------------- RNV
def sv_profile(frame: BoxFrame, circle: CircleParameters) -> np.ndarray:
    """(K, 2) side profile of S_v in the vertical plane (t1, z): (tau, z - z0), m.

    In (s along bh2, t along bh0) about the box centre the profile is
    :func:`chord_shape`: N (-r, 0), J (r, 0), J' (r, d), the half disc of radius r about
    (0, d) over to N' (-r, d) (eq. 26-31, reading J' = J + d bv0 where the paper prints
    bv1; J K M N is the box widened by (2r - l)/2 along bh2). Mapped by
    tau = s bh2.t1 + t bh0.t1, z - z0 = s bh2_z + t bh0_z. Convex."""
    st = chord_shape(circle)
    s, t = st[:, 0], st[:, 1]
    b2, b0 = frame.bh2, frame.bh0
    return np.column_stack([s * (b2 @ frame.t1) + t * (b0 @ frame.t1), s * b2[2] + t * b0[2]])


def section_interval(profile: np.ndarray, height: float) -> tuple[float, float] | None:
    """(tau_min, tau_max), m, where the line z = ``height`` crosses the convex ring
    ``profile`` (K, 2) of (tau, z), or None when it misses it (no RNV).

    This is the paper's case analysis at once: which two edges of J J' .. N' N the
    line crosses decides the points V1..V4 (eq. 26-28 for each crossing)."""
    p, q = profile, np.roll(profile, -1, axis=0)
    lo, hi = np.minimum(p[:, 1], q[:, 1]), np.maximum(p[:, 1], q[:, 1])
    hit = (lo <= height) & (height <= hi)
    if not np.any(hit):
        return None
    dz = q[:, 1] - p[:, 1]
    flat = np.abs(dz) < 1e-15
    m3 = np.where(flat, 0.0, (height - p[:, 1]) / np.where(flat, 1.0, dz))  # eq. 27
    tau = p[:, 0] + m3 * (q[:, 0] - p[:, 0])                                # eq. 28
    taus = np.concatenate([tau[hit], q[hit & flat, 0]])
    return float(taus.min()), float(taus.max())


def rnv_polygon(box: ConstraintBox, frame: BoxFrame, circle: CircleParameters, plane: PlaneH) -> BaseGeometry:
    """RNV on the ground plane (world x, y, m): the rectangle V1 V2 V3 V4.

    Along bh1 it spans the front face J K (the box widened by d + r on each side); along
    t1 the section of the side profile with Plane H. Empty when Plane H misses S_v."""
    if circle.r <= 0.0:
        return Polygon()
    span = section_interval(sv_profile(frame, circle), plane.h_c - float(box.centre[2]))
    if span is None:
        return Polygon()
    half = 0.5 * box.width + circle.apex
    ring = np.array([[-half, span[0]], [half, span[0]], [half, span[1]], [-half, span[1]]])
    return plane.polygon(ring)


# ---------------------------------------------------------------------------- RNA
def analytic_rna(scenario: Scenario, conservative: object = None,
                 model: "VisibilityModel | str" = VisibilityModel.FOV) -> RNARegion:
    """The paper's RNA = RNH u RNV for ``scenario`` (planning apertures), clipped to the
    workspace; shapely geometries on the ground plane, world x, y in m. ``model="camera"``
    unites the exact hidden region (:mod:`fovgym.geometry.rna.hidden`).

    The region proven to hold the true RNA (the paper's one does not) is
    :func:`fovgym.geometry.rna.conservative_rna`; ``conservative=`` was its switch here until 0.1
    and now raises a ``TypeError`` that says so (one function per region)."""
    if conservative is not None:
        raise TypeError("analytic_rna(conservative=...) was removed in fovgym 0.2: call "
                        "fovgym.geometry.rna.conservative_rna(scenario) for the conservative region")
    return with_camera_model(_analytic_fov_rna(scenario), scenario, parse_model(model))


def _analytic_fov_rna(scenario: Scenario) -> RNARegion:
    check_scenario(scenario)
    t_start = time.perf_counter()
    cam = scenario.camera.for_planning()
    points = scenario.feature_points()
    frame = box_frame(mean_normal(scenario.markers))
    box = constraint_box(points, frame)                       # BH = BV (see module notes)
    plane = plane_h(box, frame, cam.mount_height)
    workspace = shapely.box(*scenario.workspace)
    t_box = time.perf_counter()

    rnh = shapely.intersection(rnh_polygon(box, frame, circle_parameters(box.width, cam.h_fov), plane), workspace)
    t_rnh = time.perf_counter()
    rnv = shapely.intersection(rnv_polygon(box, frame, circle_parameters(box.height, cam.v_fov), plane), workspace)
    t_rnv = time.perf_counter()
    rna = clean_area(shapely.union(rnh, rnv))
    t_end = time.perf_counter()
    timings = {"boxes": t_box - t_start, "rnh": t_rnh - t_box, "rnv": t_rnv - t_rnh,
               "union": t_end - t_rnv, "total": t_end - t_start}
    return RNARegion(rna=rna, rnh=clean_area(rnh), rnv=clean_area(rnv), workspace=tuple(scenario.workspace),
                     method="analytic", timings=timings)
