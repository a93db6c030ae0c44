"""Conforming triangle meshes of the reference domain with interface curves built in (Shewchuk's Triangle).

:func:`conforming_mesh` triangulates a :mod:`morphsim.geometry.domain` domain with a target edge length ``edge``
(maximum triangle area that of the equilateral triangle of side ``edge``, boundary and curves resampled
at spacing ``edge``) so that every interface curve is a chain of mesh edges: no triangle straddles an
interface.  Region seeds (one point per pattern) label each triangle with the pattern whose seed lies in
its component of the domain cut along the curves.

Conventions: lengths in the scene's unit; angles of :func:`mesh_quality` in degrees (``min_angle`` is in
degrees, as Triangle takes it); triangles anticlockwise; local edge ``k`` of triangle ``t`` joins
``T[t, k] -> T[t, (k + 1) % 3]`` (as in :mod:`morphsim.sim.model`).

How curves are inserted (tolerance ``tol = edge / 1000``):

* a curve is an (N, 2) polyline; it is closed when its last point repeats its first (within ``tol``);
* curves are clipped to the meshed boundary polygon (``domain.boundary(edge)``); the crossing points are
  inserted into the boundary, pieces outside the domain or running along the boundary are dropped;
* a curve vertex within ``tol`` of the boundary (an end point just short of it, say) or of another curve
  is snapped onto it, and crossings between curves are computed and become shared vertices (three-region
  scenes); Triangle would also split crossing segments itself, but computing them here keeps each
  crossing an exact, shared vertex of both curves and of the resampling;
* input denser than ``edge / 4`` is first thinned to a subset of its own points about ``edge / 4``
  apart (corners kept); each remaining piece is then resampled by arc length at spacing <= ``edge``
  between its fixed points (ends, crossings, snapped points and corners sharper than 15 degrees), so
  pass smooth curves finely sampled: the mesh follows the polyline's chords.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List

import numpy as np

from morphsim.geometry.polyline import closest_on_polyline
from morphsim.geometry.domain import inside_polygon

__all__ = ["mesh_from_triangles", "boundary_loop", "edge_loop", "Mesh", "MeshQuality", "conforming_mesh", "mesh_quality", "check_regions",
           "BOUNDARY_MARKER"]

BOUNDARY_MARKER = 1          # Triangle segment marker of the boundary; curve c gets marker c + 2
SNAP = 1e-3                  # snap / merge tolerance, as a fraction of the target edge length
CORNER_TURN = math.radians(15.0)   # curve vertices turning more than this stay fixed when resampling
BOUNDARY_CLEAR = 0.35        # boundary vertices closer than this x edge to an inserted point are removed
MAX_MIN_ANGLE = 34.0         # Triangle may not terminate for larger minimum angles
#: curves and extra points are rounded to a grid of spacing ``2^(floor(log2 edge) - GRID_BITS)`` (a power of two,
#: so the rounding is exact) before anything else, so that inputs equal to within far less than the grid give
#: the identical mesh: traced interfaces differ in their last bits from one BLAS kernel to another (5e-14
#: measured on twisting_cone between OPENBLAS_CORETYPE Haswell and SkylakeX, through SciPy's RK steps), and every
#: snap, merge and resampling count downstream is a threshold.  14 bits: a grid of 1/16384 to 1/8192 of the
#: edge (1.2e-6 at edge 0.02), 16x below SNAP and 40x below the chord error of a unit-curvature curve sampled
#: at that edge; a difference of 1e-13 then moves a value across a grid line with probability ~1e-7.
GRID_BITS = 14


@dataclass
class Mesh:
    """A conforming triangulation of the reference domain.

    Vertex and triangle arrays (lengths in the scene's unit):

    * ``V`` (n, 2) float64 reference positions; ``T`` (m, 3) int32 triangles, anticlockwise.
    * ``region`` (m,) int32: index into ``seeds`` of the region holding the triangle; -1 where no seed
      reached it (see :func:`check_regions`); all 0 when the mesh was built without seeds.
    * ``component`` (m,) int32: the component of the domain cut along the curves (0 .. k-1).
    * ``edges`` (E, 2) int32 unique edges, ``lo < hi``.
    * ``interface_edges`` (K, 2) int32 mesh edges on inserted curves, oriented along the curve's
      direction of traversal; ``curve_id`` (K,) int32 the index of the curve in the ``curves`` argument;
      ``interface_tris`` (K, 2) int32 the triangles to the left and to the right of each oriented edge.
    * ``boundary_edges`` (B, 2) int32 edges of one triangle, oriented as in it (domain anticlockwise).
    * ``pieces`` list of (N, 2) arrays: the inserted polylines (clipped and resampled), ``piece_curve``
      (P,) int32 their curve index, ``piece_closed`` (P,) bool.
    * ``point_vertex`` (Q,) int32: vertex index of each extra ``points`` entry (-1 if outside).
    * ``seeds`` (S, 2) the region seeds; ``edge``, ``min_angle`` (degrees), ``max_area`` the settings.
    """

    V: np.ndarray
    T: np.ndarray
    region: np.ndarray
    edges: np.ndarray
    interface_edges: np.ndarray
    curve_id: np.ndarray
    boundary_edges: np.ndarray
    interface_tris: np.ndarray
    component: np.ndarray
    pieces: List[np.ndarray] = field(default_factory=list)
    piece_curve: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    piece_closed: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    point_vertex: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    seeds: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    edge: float = 0.0
    min_angle: float = 30.0
    max_area: float = 0.0

    @property
    def n_vertices(self) -> int:
        return len(self.V)

    @property
    def n_triangles(self) -> int:
        return len(self.T)

    @property
    def centroids(self) -> np.ndarray:
        """(m, 2) triangle centroids in the reference plane."""
        return self.V[self.T].mean(axis=1)

    @property
    def areas(self) -> np.ndarray:
        """(m,) reference triangle areas (> 0)."""
        a, b, c = self.V[self.T[:, 0]], self.V[self.T[:, 1]], self.V[self.T[:, 2]]
        return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    def check_regions(self) -> None:
        """Raise ValueError when some triangles were reached by no region seed (see :func:`check_regions`)."""
        check_regions(self)


@dataclass(frozen=True)
class MeshQuality:
    """Shape statistics of a mesh: angles in degrees, edge lengths in the scene's unit."""

    min_angle: float
    max_angle: float
    min_edge: float
    max_edge: float
    mean_edge: float
    n_vertices: int
    n_triangles: int

    def as_dict(self) -> dict:
        return dict(self.__dict__)


# ----------------------------------------------------------------------------------------------
# input checks
# ----------------------------------------------------------------------------------------------
def _check_domain(domain):
    if not (hasattr(domain, "boundary") and hasattr(domain, "level")):
        raise ValueError(f"domain = {domain!r}: expected a morphsim domain (Disc, Rectangle, Ellipse, Polygon)")


def _check_edge(domain, edge) -> float:
    try:
        e = float(edge)
    except (TypeError, ValueError):
        raise ValueError(f"edge = {edge!r}: expected the target edge length, a number > 0") from None
    if not math.isfinite(e) or e <= 0:
        raise ValueError(f"edge = {edge!r}: the target edge length must be a finite number > 0")
    size = float(domain.size)
    if e > 0.5 * size:
        raise ValueError(f"edge = {e!r} is larger than the domain (diameter {size:.6g}): allowed "
                         f"0 < edge <= {0.5 * size:.6g} (half the domain's diameter)")
    return e


def _check_min_angle(min_angle) -> float:
    try:
        a = float(min_angle)
    except (TypeError, ValueError):
        raise ValueError(f"min_angle = {min_angle!r}: expected an angle in degrees") from None
    if not math.isfinite(a) or a < 0 or a > MAX_MIN_ANGLE:
        raise ValueError(f"min_angle = {min_angle!r}: allowed 0 <= min_angle <= {MAX_MIN_ANGLE} degrees "
                         "(Triangle's quality switch may not terminate beyond)")
    return a


def _fmt(x: float) -> str:
    """A number as Triangle's switch parser reads it: digits and a point, no exponent."""
    return np.format_float_positional(float(x), trim="-")


def _points(x, name) -> np.ndarray:
    p = np.asarray(x, dtype=np.float64)
    if p.size == 0:
        return np.zeros((0, 2))
    if p.ndim == 1:
        p = p.reshape(1, -1)
    if p.ndim != 2 or p.shape[1] != 2 or not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: expected finite points (x, y), an (N, 2) array; got shape {np.shape(x)}")
    return p


def _parse_curves(curves, tol):
    """[(curve index, (N, 2) points, closed)] with consecutive duplicates removed."""
    if curves is None:
        return []
    if isinstance(curves, np.ndarray) and curves.ndim == 2:
        curves = [curves]
    out = []
    for i, c in enumerate(curves):
        try:
            p = np.asarray(c, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"curves[{i}]: expected an (N, 2) polyline of finite points") from None
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.all(np.isfinite(p)):
            raise ValueError(f"curves[{i}]: expected an (N, 2) polyline of at least 2 finite points, "
                             f"got shape {np.shape(c)}")
        keep = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > tol]
        p = p[keep]
        closed = len(p) >= 4 and np.linalg.norm(p[0] - p[-1]) <= tol
        if closed:
            p = p[:-1]
        if len(p) < 2:
            continue
        out.append((i, p, bool(closed)))
    return out


def _decimate(p, closed, h):
    """Keep a subset of the vertices of a dense polyline, about ``h`` apart by arc length (the ends and
    corners sharper than CORNER_TURN are always kept), so that the kept points stay exact samples."""
    q = np.vstack([p, p[:1]]) if closed else p
    cum = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))]
    if len(q) < 3 or cum[-1] <= 0 or np.min(np.diff(cum)) >= h:
        return p
    keep = np.zeros(len(q), bool)
    keep[np.searchsorted(cum, np.arange(0.0, cum[-1], h))] = True
    keep[[0, -1]] = True
    keep[:len(p)] |= _turning(p, closed) > CORNER_TURN
    out = q[keep]
    return out[:-1] if closed else out


def _densify(p, closed, h):
    """Split the segments of a polyline so that none is longer than ``h`` (geometry unchanged)."""
    q = np.vstack([p, p[:1]]) if closed else p
    seg = np.diff(q, axis=0)
    k = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / h - 1e-9).astype(np.int64))
    rep = np.repeat(np.arange(len(seg)), k)
    j = np.arange(len(rep)) - np.repeat(np.cumsum(k) - k, k)
    out = q[rep] + (j / k[rep])[:, None] * seg[rep]
    return out if closed else np.vstack([out, q[-1:]])


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _turning(p, closed):
    """Absolute turning angle at each vertex of a polyline (0 at the ends of an open one)."""
    prev = np.roll(p, 1, axis=0)
    nxt = np.roll(p, -1, axis=0)
    a, b = p - prev, nxt - p
    ang = np.abs(np.arctan2(_cross(a, b), np.einsum("ij,ij->i", a, b)))
    if not closed:
        ang[0] = ang[-1] = 0.0
    return ang


# ----------------------------------------------------------------------------------------------
# planar straight-line graph: boundary + clipped, snapped, intersected and resampled curves
# ----------------------------------------------------------------------------------------------
def _segments(polys):
    A, B, poly, idx, nseg = [], [], [], [], []
    for j, (p, closed) in enumerate(polys):
        n = len(p)
        ns = n if closed else n - 1
        i = np.arange(ns)
        A.append(p[i])
        B.append(p[(i + 1) % n])
        poly.append(np.full(ns, j))
        idx.append(i)
        nseg.append(ns)
    return (np.concatenate(A), np.concatenate(B), np.concatenate(poly), np.concatenate(idx),
            np.asarray(nseg))


def _events(polys, tol):
    """Crossings and near-touches (within ``tol``) between non-adjacent segments (polyline 0 = boundary).

    Returns ``(poly, key, point, prio)``: a point to insert into polyline ``poly`` at position ``key``
    (segment index + parameter), with merge priority ``prio`` (1 on the boundary, 2 on a curve).  A
    vertex near another polyline's segment is projected onto it, unless its own polyline comes first
    (the boundary, then the curves in order), which then keeps the vertex where it is.
    """
    from scipy.spatial import cKDTree

    A, B, poly, sidx, nseg = _segments(polys)
    closed = np.array([c for _, c in polys])
    L = np.linalg.norm(B - A, axis=1)
    mids = 0.5 * (A + B)
    pairs = cKDTree(mids).query_pairs(float(L.max()) + 2 * tol, output_type="ndarray")
    none = (np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 2)), np.zeros(0, np.int64))
    if len(pairs) == 0:
        return none
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    I, J = pairs[:, 0], pairs[:, 1]
    same = poly[I] == poly[J]
    gap = np.abs(sidx[I] - sidx[J])
    adjacent = same & ((gap == 1) | (closed[poly[I]] & (gap == nseg[poly[I]] - 1)))
    keep = ~adjacent & ~((poly[I] == 0) & (poly[J] == 0))
    I, J = I[keep], J[keep]

    ev_poly, ev_key, ev_pt = [], [], []

    def add(js, keys, pts):
        ev_poly.append(poly[js])
        ev_key.append(sidx[js] + keys)
        ev_pt.append(pts)

    # proper crossings
    p0, q0 = A[I], A[J]
    d, e = B[I] - A[I], B[J] - A[J]
    den = _cross(d, e)
    w = q0 - p0
    nonpar = np.abs(den) > 1e-12 * L[I] * L[J]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(nonpar, _cross(w, e) / den, -1.0)
        u = np.where(nonpar, _cross(w, d) / den, -1.0)
    cr = nonpar & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    if np.any(cr):
        Ic, Jc, tc, uc = I[cr], J[cr], t[cr], u[cr]
        X = A[Ic] + tc[:, None] * (B[Ic] - A[Ic])      # poly[I] <= poly[J]: on the boundary if either is
        add(Ic, tc, X)
        add(Jc, uc, X)

    # a vertex of one segment within tol of the other segment
    for own, other in ((I, J), (J, I)):
        for end in (0, 1):
            v = A[own] if end == 0 else B[own]
            s0, s1 = A[other], B[other]
            es = s1 - s0
            ee = np.einsum("ij,ij->i", es, es)
            uu = np.clip(np.einsum("ij,ij->i", v - s0, es) / ee, 0.0, 1.0)
            foot = s0 + uu[:, None] * es
            near = np.linalg.norm(v - foot, axis=1) <= tol
            if not np.any(near):
                continue
            o, ot, vv, ff, un = own[near], other[near], v[near], foot[near], uu[near]
            # the earlier polyline (the boundary first, then curves in order) keeps its own vertex
            X = np.where((poly[o] < poly[ot])[:, None], vv, ff)
            add(ot, un, X)
            add(o, np.full(len(o), float(end)), X)
    if not ev_poly:
        return none
    ep = np.concatenate(ev_poly)
    return ep, np.concatenate(ev_key), np.concatenate(ev_pt), np.where(ep == 0, 1, 2)


@dataclass
class _Merged:
    """The PSLG's points after merging those closer than the snap tolerance (phase 4 of
    :func:`_build_pslg`): ``lab`` maps each refined point to its merged label; ``coords`` (ncl, 2)."""
    lab: np.ndarray
    coords: np.ndarray
    offs: np.ndarray
    orig: np.ndarray
    is_orig_boundary: np.ndarray
    n_poly_of: np.ndarray
    extra_label: np.ndarray
    is_extra: np.ndarray
    polys: list

    @property
    def ncl(self) -> int:
        return len(self.coords)

    def seq(self, j):
        """The merged labels along polyline ``j``, without repeats (and without the closing repeat)."""
        s = self.lab[self.offs[j]:self.offs[j + 1]]
        s = s[np.r_[True, s[1:] != s[:-1]]]
        if self.polys[j][1] and len(s) > 1 and s[0] == s[-1]:
            s = s[:-1]
        return s


def _build_pslg(domain, edge, curves, points):
    """Vertices, segments and markers of the PSLG, the inserted pieces and the extra points' indices."""
    tol = SNAP * edge
    B0 = np.asarray(domain.boundary(edge), dtype=np.float64)
    turn = _turning(B0, True)
    corner = turn > max(1.5 * float(np.median(turn)), 1e-6)
    parsed = _parse_curves(curves, tol)
    polys = [(B0, True)] + [(_densify(_decimate(p, c, 0.25 * edge), c, edge), c) for _, p, c in parsed]
    curve_index = [-1] + [i for i, _, _ in parsed]
    events = _events(polys, tol)
    events, free_pts, free_of, snap_of = _snap_extra_points(domain, polys, B0, points, events, tol)
    refined = _refine_polylines(polys, events, free_pts)
    mg = _merge_points(refined, polys, points, snap_of, free_of, tol)
    on_b = np.zeros(mg.ncl, bool)
    on_b[mg.seq(0)] = True
    pieces = _curve_pieces(mg, polys, curve_index, B0, on_b, tol)
    coords, out_pieces = _resample_pieces(mg, pieces, edge)
    bs = _boundary_sequence(mg, coords, out_pieces, corner, on_b, edge)
    return _segments_and_numbering(coords, bs, out_pieces, mg.extra_label)


def _snap_extra_points(domain, polys, B0, P, events, tol):
    """Extra points (pattern centres) snapped onto a polyline within ``tol`` (new events), else free vertices
    if inside the polygon.  Returns ``(events, free_pts, free_of, snap_of)``."""
    ev_poly, ev_key, ev_pt, ev_prio = events
    free_pts = np.zeros((0, 2))
    free_of = np.zeros(0, np.int64)
    snap_of = {}
    if len(P):
        A, Bs, poly, sidx, _ = _segments(polys)
        es = Bs - A
        ee = np.einsum("ij,ij->i", es, es)
        extra_poly, extra_key, extra_pt = [], [], []
        inside = inside_polygon(P, B0)
        on_boundary = ~inside & (np.asarray(domain.level(P)) >= -tol)   # on the exact boundary
        for q, p in enumerate(P):
            uu = np.clip(np.einsum("ij,ij->i", p - A, es) / ee, 0.0, 1.0)
            foot = A + uu[:, None] * es
            dd = np.linalg.norm(p - foot, axis=1)
            if on_boundary[q]:
                dd = np.where(poly == 0, dd, np.inf)
            k = int(np.argmin(dd))
            if dd[k] <= tol or on_boundary[q]:
                extra_poly.append(poly[k])
                extra_key.append(sidx[k] + uu[k])
                extra_pt.append(foot[k])
                snap_of[q] = len(ev_poly) + len(extra_poly) - 1
            elif inside[q]:
                free_pts = np.vstack([free_pts, p])
                free_of = np.r_[free_of, q]
        if extra_poly:
            ev_poly = np.r_[ev_poly, np.asarray(extra_poly, np.int64)]
            ev_key = np.r_[ev_key, np.asarray(extra_key)]
            ev_pt = np.vstack([ev_pt, np.asarray(extra_pt)])
            ev_prio = np.r_[ev_prio, np.where(np.asarray(extra_poly) == 0, 1, 2)]

    return (ev_poly, ev_key, ev_pt, ev_prio), free_pts, free_of, snap_of


def _refine_polylines(polys, events, free_pts):
    """Original vertices + events along each polyline, sorted by position, then the free points: ``(pts,
    prio, owner, orig, evid, offs)``."""
    ev_poly, ev_key, ev_pt, ev_prio = events
    pts, prio, owner, orig, evid = [], [], [], [], []
    for j, (p, closed) in enumerate(polys):
        sel = np.nonzero(ev_poly == j)[0]
        n = len(p)
        key = np.r_[np.arange(n, dtype=np.float64), ev_key[sel]]
        if closed:
            key = np.mod(key, n)
        order = np.argsort(key, kind="stable")
        pts.append(np.vstack([p, ev_pt[sel]])[order])
        base = 0 if j == 0 else 3
        prio.append(np.r_[np.full(n, base), ev_prio[sel]][order])
        owner.append(np.full(n + len(sel), j))
        orig.append(np.r_[np.ones(n, bool), np.zeros(len(sel), bool)][order])
        evid.append(np.r_[np.full(n, -1), sel][order])
    pts.append(free_pts)
    prio.append(np.full(len(free_pts), 2))
    owner.append(np.full(len(free_pts), -1))
    orig.append(np.zeros(len(free_pts), bool))
    evid.append(np.full(len(free_pts), -1))
    sizes = [len(a) for a in pts]
    offs = np.r_[0, np.cumsum(sizes)]
    pts, prio, owner = np.vstack(pts), np.concatenate(prio), np.concatenate(owner)
    orig, evid = np.concatenate(orig), np.concatenate(evid)

    return pts, prio, owner, orig, evid, offs


def _merge_points(refined, polys, P, snap_of, free_of, tol) -> _Merged:
    """Merge the refined points closer than ``tol`` (the lowest priority keeps its position)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pts, prio, owner, orig, evid, offs = refined
    close = cKDTree(pts).query_pairs(tol, output_type="ndarray")
    N = len(pts)
    g = coo_matrix((np.ones(len(close)), (close[:, 0], close[:, 1])), shape=(N, N)) if len(close) else \
        coo_matrix((N, N))
    ncl, lab = connected_components(g, directed=False)
    rank = np.lexsort((np.arange(N), prio, lab))
    first = rank[np.r_[True, lab[rank][1:] != lab[rank][:-1]]]
    coords = np.empty((ncl, 2))
    coords[lab[first]] = pts[first]
    is_orig_boundary = np.zeros(ncl, bool)
    is_orig_boundary[lab[(owner == 0) & orig]] = True
    n_poly_of = np.zeros(ncl, np.int64)
    up = np.unique(np.c_[lab, owner], axis=0)
    np.add.at(n_poly_of, up[:, 0], 1)
    extra_label = np.full(len(P), -1, np.int64)
    for q, e in snap_of.items():
        extra_label[q] = lab[np.nonzero(evid == e)[0][0]]
    for k, q in enumerate(free_of):
        extra_label[q] = lab[offs[len(polys)] + k]
    is_extra = np.zeros(ncl, bool)
    is_extra[extra_label[extra_label >= 0]] = True

    return _Merged(lab=lab, coords=coords, offs=offs, orig=orig, is_orig_boundary=is_orig_boundary,
                   n_poly_of=n_poly_of, extra_label=extra_label, is_extra=is_extra, polys=polys)


def _curve_pieces(mg: _Merged, polys, curve_index, B0, on_b, tol) -> list:
    """Sub-segments of the curves inside the polygon and not running along the boundary: ``(labels,
    closed, curve index)``."""
    coords, seq = mg.coords, mg.seq
    pieces = []         # (labels, closed, curve index)
    for j in range(1, len(polys)):
        s = seq(j)
        closed = polys[j][1]
        if closed and len(s) < 3:
            continue
        if len(s) < 2:
            continue
        a, b = (s, np.roll(s, -1)) if closed else (s[:-1], s[1:])
        mid = 0.5 * (coords[a] + coords[b])
        dist, _, _ = closest_on_polyline(mid, B0, radius=tol, closed=True)
        kept = inside_polygon(mid, B0) & ~((dist <= tol) & on_b[a] & on_b[b])
        if closed and kept.all():
            pieces.append((s, True, curve_index[j]))
            continue
        if closed:
            d0 = int(np.nonzero(~kept)[0][0])
            s = np.r_[np.roll(s, -(d0 + 1)), np.roll(s, -(d0 + 1))[:1]]
            kept = np.roll(kept, -(d0 + 1))
        k = np.r_[False, kept, False].astype(np.int8)
        starts = np.nonzero(np.diff(k) == 1)[0]
        stops = np.nonzero(np.diff(k) == -1)[0]
        for a0, a1 in zip(starts, stops):
            pieces.append((s[a0:a1 + 1], False, curve_index[j]))

    return pieces


def _resample_pieces(mg: _Merged, pieces, edge) -> tuple:
    """The pieces resampled at spacing ``edge`` between their fixed points (ends, junctions, extra points,
    corners): ``(coords with the new points, pieces)``."""
    coords, ncl, n_poly_of, is_extra = mg.coords, mg.ncl, mg.n_poly_of, mg.is_extra
    new_coords = [coords]
    nxt = ncl
    out_pieces = []
    for labels, closed, ci in pieces:
        c = coords[labels]
        fixed = (n_poly_of[labels] >= 2) | is_extra[labels] | (_turning(c, closed) > CORNER_TURN)
        if not closed:
            fixed[0] = fixed[-1] = True
        elif not fixed.any():
            fixed[0] = True
        if closed:
            f0 = int(np.nonzero(fixed)[0][0])
            labels, c, fixed = (np.roll(labels, -f0), np.roll(c, -f0, axis=0), np.roll(fixed, -f0))
            labels, c, fixed = np.r_[labels, labels[:1]], np.vstack([c, c[:1]]), np.r_[fixed, True]
        fi = np.nonzero(fixed)[0]
        out_l = [labels[:1]]
        for i0, i1 in zip(fi[:-1], fi[1:]):
            cc = c[i0:i1 + 1]
            cum = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(cc, axis=0), axis=1))]
            nseg = max(1, int(math.ceil(cum[-1] / edge - 1e-9)))
            if nseg > 1:
                sv = cum[-1] * np.arange(1, nseg) / nseg
                newp = np.stack([np.interp(sv, cum, cc[:, 0]), np.interp(sv, cum, cc[:, 1])], axis=-1)
                new_coords.append(newp)
                out_l.append(np.arange(nxt, nxt + len(newp)))
                nxt += len(newp)
            out_l.append(labels[i1:i1 + 1])
        lab_seq = np.concatenate(out_l)
        if closed:
            lab_seq = lab_seq[:-1]
        out_pieces.append((lab_seq, closed, ci))
    coords = np.vstack(new_coords)

    return coords, out_pieces


def _boundary_sequence(mg: _Merged, coords, out_pieces, corner, on_b, edge) -> np.ndarray:
    """The boundary's labels: original vertices + inserted points that a piece or an extra point uses; original
    vertices crowding an inserted point are dropped where no curve vertex would end up outside."""
    from scipy.spatial import cKDTree

    lab, offs, orig, ncl = mg.lab, mg.offs, mg.orig, mg.ncl
    is_orig_boundary, extra_label = mg.is_orig_boundary, mg.extra_label
    used = np.zeros(len(coords), bool)
    for labels, _, _ in out_pieces:
        used[labels] = True
    used[extra_label[extra_label >= 0]] = True
    bs = mg.seq(0)
    corner_lab = np.zeros(len(coords), bool)
    corner_lab[lab[offs[0]:offs[1]][orig[offs[0]:offs[1]]][corner]] = True
    keepb = is_orig_boundary[bs] | used[bs]
    bs = bs[keepb]
    inserted = np.nonzero(~is_orig_boundary[bs])[0]
    if len(inserted):
        remove = np.zeros(len(bs), bool)
        nb = len(bs)
        movable = is_orig_boundary[bs] & ~corner_lab[bs] & ~used[bs]
        # curve vertices off the boundary: removing a boundary vertex must not leave one outside
        off = np.r_[np.nonzero(used[:ncl] & ~on_b)[0], np.arange(ncl, len(coords))]
        tree = cKDTree(coords[off]) if len(off) else None

        def neighbour(k, step):
            k = (k + step) % nb
            while remove[k]:
                k = (k + step) % nb
            return k

        def sliver_is_empty(k):
            if tree is None:
                return True
            a, b, c = coords[bs[neighbour(k, -1)]], coords[bs[k]], coords[bs[neighbour(k, 1)]]
            near = tree.query_ball_point(b, 2 * edge)
            if not near:
                return True
            q = coords[off[near]]
            d = _cross(b - a, c - a)
            if abs(d) <= 1e-12 * edge * edge:       # collinear: removing b changes nothing
                return True
            l1 = _cross(b - q, c - q) / d
            l2 = _cross(c - q, a - q) / d
            return not np.any((l1 >= -SNAP) & (l2 >= -SNAP) & (1 - l1 - l2 >= -SNAP))

        for i in inserted:
            for step in (1, -1):
                k = (i + step) % nb
                while movable[k] and not remove[k] and \
                        np.linalg.norm(coords[bs[k]] - coords[bs[i]]) < BOUNDARY_CLEAR * edge and sliver_is_empty(k):
                    remove[k] = True
                    k = (k + step) % nb
        bs = bs[~remove]

    return bs


def _segments_and_numbering(coords, bs, out_pieces, extra_label) -> tuple:
    """Segments (boundary marker, curve markers ``curve + 2``), de-duplicated, and a compact numbering."""
    segs = [np.c_[bs, np.roll(bs, -1)]]
    marks = [np.full(len(bs), BOUNDARY_MARKER)]
    for labels, closed, ci in out_pieces:
        a, b = (labels, np.roll(labels, -1)) if closed else (labels[:-1], labels[1:])
        segs.append(np.c_[a, b])
        marks.append(np.full(len(a), ci + 2))
    segs = np.vstack(segs)
    marks = np.concatenate(marks)
    key = np.sort(segs, axis=1)
    _, first_seg = np.unique(key[:, 0] * len(coords) + key[:, 1], return_index=True)
    first_seg = np.sort(first_seg)
    segs, marks = segs[first_seg], marks[first_seg]
    allv = np.unique(np.r_[segs.reshape(-1), extra_label[extra_label >= 0]])
    remap = np.full(len(coords), -1, np.int64)
    remap[allv] = np.arange(len(allv))
    verts = coords[allv]
    pieces_xy = [coords[l] for l, _, _ in out_pieces]
    piece_curve = np.array([ci for _, _, ci in out_pieces], np.int32)
    piece_closed = np.array([c for _, c, _ in out_pieces], bool)
    point_vertex = np.where(extra_label >= 0, remap[np.maximum(extra_label, 0)], -1).astype(np.int32)
    return verts, remap[segs], marks, pieces_xy, piece_curve, piece_closed, point_vertex




# ----------------------------------------------------------------------------------------------
# topology of the output
# ----------------------------------------------------------------------------------------------
def _topology(V, T, segs):
    """Unique edges, boundary edges, half-edge lookup and constrained components."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n, m = len(V), len(T)
    a = T.reshape(-1).astype(np.int64)
    b = np.roll(T, -1, axis=1).reshape(-1).astype(np.int64)
    hk = a * n + b
    order = np.argsort(hk)
    hs = hk[order]

    def lookup(x, y):
        k = x * n + y
        i = np.minimum(np.searchsorted(hs, k), len(hs) - 1)
        return np.where(hs[i] == k, order[i], -1)

    twin = lookup(b, a)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    ukey = np.unique(lo * n + hi)
    edges = np.stack([ukey // n, ukey % n], axis=1).astype(np.int32)
    bnd = twin < 0
    boundary_edges = np.stack([a[bnd], b[bnd]], axis=1).astype(np.int32)
    skey = np.unique(np.minimum(segs[:, 0], segs[:, 1]).astype(np.int64) * n + np.maximum(segs[:, 0], segs[:, 1]))
    free = (~bnd) & ~np.isin(lo * n + hi, skey) & (np.arange(3 * m) < twin)
    i, j = np.arange(3 * m)[free] // 3, twin[free] // 3
    g = coo_matrix((np.ones(len(i)), (i, j)), shape=(m, m))
    _, comp = connected_components(g, directed=False)
    return edges, boundary_edges, lookup, comp.astype(np.int32)


def _locate(V, T, p):
    """Index of a triangle containing point p (barycentric test), or -1."""
    a, b, c = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    d = _cross(b - a, c - a)
    l1 = _cross(b - p, c - p) / d
    l2 = _cross(c - p, a - p) / d
    l3 = 1.0 - l1 - l2
    inside = (l1 >= -1e-12) & (l2 >= -1e-12) & (l3 >= -1e-12)
    k = np.nonzero(inside)[0]
    return int(k[0]) if len(k) else -1


def _fmt_pt(p):
    return f"({p[0]:.6g}, {p[1]:.6g})"


# ----------------------------------------------------------------------------------------------
# public
# ----------------------------------------------------------------------------------------------
AREA_FACTOR = 1.45


def conforming_mesh(domain, edge, curves=(), seeds=None, min_angle=30.0, max_area=None, points=()) -> Mesh:
    """Quality triangulation of ``domain`` with the interface ``curves`` as chains of mesh edges.

    Parameters
    ----------
    domain : a :mod:`morphsim.geometry.domain` domain (``boundary(spacing)``, ``level(points)``).
    edge : target edge length (scene unit), ``0 < edge <= domain diameter / 2``.  Boundary and curves
        are resampled at spacing ``edge``; the maximum triangle area defaults to ``AREA_FACTOR`` times
        the equilateral ``sqrt(3) / 4 edge^2``, so that the mean edge comes out close to ``edge``.
    curves : sequence of (N, 2) polylines (open, or closed by repeating the first point), clipped to the
        domain, snapped and intersected as described in the module docstring.
    seeds : optional (S, 2) points, one per region (pattern): triangle ``t`` gets ``region[t] = i`` when
        ``seeds[i]`` lies in its component of the domain cut along the curves (Triangle's regional
        attributes).  A seed outside the domain, on a curve, or sharing its component with another
        seed is a ValueError; components without a seed get -1 (:func:`check_regions` reports them).
        Without seeds every triangle gets region 0.
    min_angle : Triangle's minimum angle in degrees (0 .. 34).
    max_area : optional maximum triangle area (scene unit squared) overriding the default.
    points : optional (Q, 2) extra vertices to build in (e.g. pattern centres, so that a cone tip is a
        vertex); points within ``edge / 1000`` of a curve or the boundary are snapped onto it, points
        outside the domain are left out (``Mesh.point_vertex`` -1).
    """
    import triangle

    _check_domain(domain)
    edge = _check_edge(domain, edge)
    min_angle = _check_min_angle(min_angle)
    max_area = _check_max_area(max_area, edge)
    pts = _points(points, "points")
    seed_arr = _check_seeds(seeds, domain)
    q = on_grid_spacing(edge)
    curves = [_on_grid(c, q) for c in _as_curve_list(curves)]
    pts = _on_grid(pts, q)
    verts, segs, marks, pieces, piece_curve, piece_closed, point_vertex = _build_pslg(domain, edge, curves, pts)
    if seed_arr is not None:
        _check_seeds_off_curves(seed_arr, pieces, piece_closed, piece_curve, SNAP * edge)

    tri_in = {"vertices": verts, "segments": segs.astype(np.int32),
              "segment_markers": marks.astype(np.int32)[:, None]}
    opts = f"pq{_fmt(min_angle)}a{_fmt(max_area)}"
    if seed_arr is not None:
        tri_in["regions"] = np.c_[seed_arr, np.arange(1, len(seed_arr) + 1), np.zeros(len(seed_arr))]
        opts += "A"
    out = triangle.triangulate(tri_in, opts)
    V = np.ascontiguousarray(out["vertices"], dtype=np.float64)
    T = np.ascontiguousarray(out["triangles"], dtype=np.int32)
    d = _cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    if np.any(d < 0):
        T[d < 0] = T[d < 0][:, ::-1]
    osegs = np.asarray(out["segments"], dtype=np.int64)
    omarks = np.asarray(out["segment_markers"]).reshape(-1).astype(np.int64)
    edges, boundary_edges, lookup, comp = _topology(V, T, osegs)

    ie, cid, itris = _interface_edges(V, osegs, omarks, lookup, pieces, piece_closed, piece_curve)
    region = _regions(out, V, T, comp, seed_arr, edge)
    return Mesh(V=V, T=T, region=region, edges=edges, interface_edges=ie.astype(np.int32), curve_id=cid,
                boundary_edges=boundary_edges, interface_tris=itris, component=comp, pieces=pieces,
                piece_curve=piece_curve, piece_closed=piece_closed, point_vertex=point_vertex,
                seeds=np.zeros((0, 2)) if seed_arr is None else seed_arr, edge=edge, min_angle=min_angle,
                max_area=max_area)


def on_grid_spacing(edge: float) -> float:
    """The grid the mesher rounds its curves and points to (see :data:`GRID_BITS`), a power of two."""
    return 2.0 ** (math.floor(math.log2(edge)) - GRID_BITS)


def _as_curve_list(curves) -> list:
    if curves is None:
        return []
    if isinstance(curves, np.ndarray) and curves.ndim == 2:
        return [curves]
    return list(curves)


def _on_grid(p, q: float):
    """``p`` rounded to multiples of ``q`` (exact for a power of two); left as it is when it is not an array
    of finite numbers (the checks downstream name the problem)."""
    try:
        a = np.asarray(p, dtype=np.float64)
    except (TypeError, ValueError):
        return p
    if a.size == 0 or not np.all(np.isfinite(a)):
        return p
    return np.round(a / q) * q


def _check_max_area(max_area, edge: float) -> float:
    if max_area is None:
        # Triangle's refined triangles come out smaller than the area cap (mean edge ~ 0.82 of the
        # equilateral edge of the cap, measured), so the cap is raised to make the mean edge ~ edge
        return AREA_FACTOR * math.sqrt(3.0) / 4.0 * edge ** 2
    from morphsim.base.checks import check_positive

    return check_positive("max_area", max_area)


def _check_seeds(seeds, domain):
    """The region seeds as an (S, 2) array (None for none), each strictly inside the domain."""
    seed_arr = None if seeds is None else _points(seeds, "seeds")
    if seed_arr is None or len(seed_arr) == 0:
        return None
    lev = np.asarray(domain.level(seed_arr))
    for i, s in enumerate(seed_arr):
        if not lev[i] > 0:
            raise ValueError(f"seeds[{i}] = {_fmt_pt(s)}: outside the domain; allowed: points strictly "
                             "inside the domain, one per region")
    return seed_arr


def _check_seeds_off_curves(seed_arr, pieces, piece_closed, piece_curve, tol: float):
    for i, s in enumerate(seed_arr):
        for p, cl, ci in zip(pieces, piece_closed, piece_curve):
            d, _, _ = closest_on_polyline(s[None], p, radius=tol, closed=bool(cl))
            if d[0] <= tol:
                raise ValueError(f"seeds[{i}] = {_fmt_pt(s)}: lies on curves[{ci}]; allowed: a point "
                                 "strictly inside one region, off the interface curves")


def _interface_edges(V, osegs, omarks, lookup, pieces, piece_closed, piece_curve) -> tuple:
    """``(edges (k, 2), curve id (k,), triangles (k, 2))``: the mesh edges on the inserted curves, each
    oriented along its curve, with the triangles on its left and right."""
    ie = osegs[omarks >= 2]
    cid = (omarks[omarks >= 2] - 2).astype(np.int32)
    if len(ie):
        PA = np.vstack([p if c else p[:-1] for p, c in zip(pieces, piece_closed)])
        PB = np.vstack([np.roll(p, -1, axis=0) if c else p[1:] for p, c in zip(pieces, piece_closed)])
        PC = np.concatenate([np.full(len(p) if c else len(p) - 1, ci)
                             for p, c, ci in zip(pieces, piece_closed, piece_curve)])
        from scipy.spatial import cKDTree
        mid = 0.5 * (V[ie[:, 0]] + V[ie[:, 1]])
        kq = min(8, len(PA))
        _, cand = cKDTree(0.5 * (PA + PB)).query(mid, k=kq)
        cand = cand.reshape(len(mid), kq)
        e = PB[cand] - PA[cand]
        uu = np.clip(np.einsum("ikd,ikd->ik", mid[:, None] - PA[cand], e) / np.einsum("ikd,ikd->ik", e, e), 0, 1)
        dd = np.linalg.norm(mid[:, None] - (PA[cand] + uu[..., None] * e), axis=-1)
        dd = np.where(PC[cand] == cid[:, None], dd, np.inf)
        best = cand[np.arange(len(mid)), np.argmin(dd, axis=1)]
        flip = np.einsum("id,id->i", V[ie[:, 1]] - V[ie[:, 0]], PB[best] - PA[best]) < 0
        ie = np.where(flip[:, None], ie[:, ::-1], ie)
        left, right = lookup(ie[:, 0], ie[:, 1]) // 3, lookup(ie[:, 1], ie[:, 0]) // 3
        itris = np.stack([left, right], axis=1).astype(np.int32)
    else:
        itris = np.zeros((0, 2), np.int32)

    return ie, cid, itris


def _regions(out, V, T, comp, seed_arr, edge: float) -> np.ndarray:
    """Per triangle the index of the seed of its region (Triangle's regional attributes, checked against
    the components cut by the curves); 0 everywhere without seeds."""
    m = len(T)
    if seed_arr is None:
        region = np.zeros(m, np.int32)
    else:
        region = np.rint(np.asarray(out["triangle_attributes"]).reshape(-1)).astype(np.int32) - 1
        seed_comp = np.empty(len(seed_arr), np.int64)
        for i, s in enumerate(seed_arr):
            t = _locate(V, T, s)
            if t < 0:
                raise ValueError(f"seeds[{i}] = {_fmt_pt(s)}: outside the meshed domain (closer to the boundary "
                                 f"than its polygon at spacing edge = {edge:g}); allowed: points inside the domain")
            seed_comp[i] = comp[t]
        for i in range(len(seed_arr)):
            for j in range(i):
                if seed_comp[i] == seed_comp[j]:
                    raise ValueError(f"seeds[{j}] = {_fmt_pt(seed_arr[j])} and seeds[{i}] = {_fmt_pt(seed_arr[i])}"
                                     " lie in the same region (no curve separates them); allowed: one seed per "
                                     "region bounded by the curves and the boundary")
        expect = np.full(comp.max() + 1, -1, np.int32)
        expect[seed_comp] = np.arange(len(seed_arr))
        if not np.array_equal(expect[comp], region):      # Triangle and our components must agree
            raise RuntimeError("mesh: Triangle's regional attributes disagree with the constrained components")

    return region


def mesh_from_triangles(V: np.ndarray, T: np.ndarray) -> Mesh:
    """A :class:`Mesh` of given triangles (e.g. read from a file): one region, no interfaces.  Triangles
    are made anticlockwise (their order is kept, so per-cell data stays aligned); ``edge`` is the median
    edge length.  Raises ValueError for degenerate triangles or a vertex that no triangle uses."""
    V = np.ascontiguousarray(V, dtype=np.float64)[:, :2]
    T = np.array(T, dtype=np.int64)
    a, b, c = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    scale = float(np.max(np.ptp(V, axis=0))) if len(V) else 1.0
    if np.any(np.abs(area) <= 1e-14 * scale * scale):
        raise ValueError(f"{int(np.sum(np.abs(area) <= 1e-14 * scale * scale))} triangles have zero area "
                         f"(e.g. cell {int(np.argmax(np.abs(area) <= 1e-14 * scale * scale))})")
    flip = area < 0
    T[flip] = T[flip][:, [0, 2, 1]]
    unused = np.setdiff1d(np.arange(len(V)), T.reshape(-1))
    if len(unused):
        raise ValueError(f"{len(unused)} points belong to no triangle (e.g. point {int(unused[0])})")
    n, m = len(V), len(T)
    ea = T.reshape(-1)
    eb = np.roll(T, -1, axis=1).reshape(-1)
    key = np.unique(np.minimum(ea, eb) * n + np.maximum(ea, eb), return_counts=True)
    if np.any(key[1] > 2):
        raise ValueError("an edge is shared by more than two triangles (not a surface)")
    edges = np.stack([key[0] // n, key[0] % n], axis=1).astype(np.int32)
    directed = ea * n + eb
    bnd = ~np.isin(eb * n + ea, directed)
    lengths = np.linalg.norm(V[edges[:, 1]] - V[edges[:, 0]], axis=1)
    z2 = np.zeros((0, 2), np.int32)
    return Mesh(V=V, T=T.astype(np.int32), region=np.zeros(m, np.int32), edges=edges, interface_edges=z2,
                curve_id=np.zeros(0, np.int32), boundary_edges=np.stack([ea[bnd], eb[bnd]], 1).astype(np.int32),
                interface_tris=z2, component=np.zeros(m, np.int32), edge=float(np.median(lengths)))


def edge_loop(edges) -> tuple:
    """``(loop, pinch)``: the vertices of the closed chain of directed ``edges`` (E, 2) that starts at the
    first edge, in order (``len(loop) < E`` where the edges make several loops); ``pinch``: a vertex two edges
    leave (the chain is not walked then, ``loop`` None), else None."""
    nxt = {}
    for u, v in np.asarray(edges).tolist():
        if u in nxt:
            return None, int(u)
        nxt[u] = v
    start = int(edges[0][0])
    loop, u = [start], nxt[start]
    while u != start and len(loop) <= len(nxt):
        loop.append(u)
        u = nxt[u]
    return np.asarray(loop, dtype=np.int64), None


def boundary_loop(mesh: Mesh) -> np.ndarray:
    """The boundary of a mesh with one boundary curve, as the (B, 2) polygon of its vertices in order
    (anticlockwise).  Raises ValueError for a mesh with holes, several pieces or a pinched boundary."""
    be = np.asarray(mesh.boundary_edges)
    loop, pinch = edge_loop(be)
    if pinch is not None:
        raise ValueError("the boundary touches itself at a point (a pinched boundary)")
    if len(loop) != len(be):
        raise ValueError(f"the boundary is {1 + (len(be) > len(loop))}+ closed curves ({len(loop)} of {len(be)} "
                         "boundary edges in the first): a sheet with holes or of several pieces")
    return mesh.V[loop]


def check_regions(mesh) -> None:
    """ValueError when some triangles have ``region == -1`` (reached by no seed), naming a point in each
    such component so that a seed can be added there."""
    region = np.asarray(mesh.region)
    bad = region < 0
    if not np.any(bad):
        return
    comp = np.asarray(getattr(mesh, "component", np.zeros(len(region), np.int32)))
    V, T = np.asarray(mesh.V), np.asarray(mesh.T)
    C = V[T].mean(axis=1)
    from scipy.spatial import cKDTree
    where = []
    for c in np.unique(comp[bad]):
        sel = np.nonzero(bad & (comp == c))[0]
        # suggest the centroid farthest from the component's border (its boundary and curve vertices)
        a = T[sel].reshape(-1)
        b = np.roll(T[sel], -1, axis=1).reshape(-1)
        key = np.minimum(a, b).astype(np.int64) * len(V) + np.maximum(a, b)
        uk, cnt = np.unique(key, return_counts=True)
        border = np.unique(np.r_[uk[cnt == 1] // len(V), uk[cnt == 1] % len(V)])
        d, _ = cKDTree(V[border]).query(C[sel])
        k = sel[int(np.argmax(d))]
        where.append(f"the region containing {_fmt_pt(C[k])} ({len(sel)} triangles)")
    raise ValueError("triangles not reached by any region seed: add a seed in " + "; and in ".join(where))


def mesh_quality(mesh) -> MeshQuality:
    """Minimum / maximum angle (degrees) and min / max / mean edge length (scene unit) of a mesh."""
    V, T = np.asarray(mesh.V), np.asarray(mesh.T)
    u = V[np.roll(T, -1, axis=1)] - V[T]
    v = V[np.roll(T, -2, axis=1)] - V[T]
    ang = np.degrees(np.arctan2(np.abs(_cross(u, v)), np.einsum("mkd,mkd->mk", u, v)))
    E = np.asarray(mesh.edges) if getattr(mesh, "edges", None) is not None else None
    if E is None:
        a, b = T.reshape(-1), np.roll(T, -1, axis=1).reshape(-1)
        E = np.unique(np.c_[np.minimum(a, b), np.maximum(a, b)], axis=0)
    L = np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)
    return MeshQuality(min_angle=float(ang.min()), max_angle=float(ang.max()), min_edge=float(L.min()),
                       max_edge=float(L.max()), mean_edge=float(L.mean()), n_vertices=len(V), n_triangles=len(T))
