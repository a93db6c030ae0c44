"""Analysis of deformed sheets: metrics, the strain measure, blunted zones, discrete curvature, rigid fits.

Pure NumPy (plus ``scipy.spatial.cKDTree`` for neighbour searches); no I/O.

Conventions
-----------
* Reference positions ``V`` / centroids are ``(n, 2)`` in the scene's length unit; deformed positions
  ``x3d`` are ``(n, 3)`` in the same unit (``(n, 2)`` is accepted where noted: a planar deformation).
* Triangles ``T`` are ``(m, 3)`` integer arrays, anticlockwise in the reference plane; local edge ``k``
  of triangle ``t`` joins ``T[t, k] -> T[t, (k + 1) % 3]`` (as in :mod:`morphsim.sim.model`).
* Metrics are ``(m, 2, 2)`` in reference coordinates (dimensionless: squared length per squared
  reference length).  Angles and angle deficits are in radians; concentrated Gaussian curvature per
  unit length is in radians per length.
* The strain measure (supplement section 2) is the root mean square of the two principal strains of the
  deformed metric ``g`` relative to the programmed metric ``abar``: principal stretches are the square
  roots of the eigenvalues of ``abar^-1 g``, principal strains are ``stretch - 1``.
"""
from __future__ import annotations

import math

import numpy as np

from morphsim.sim.model import triangle_areas_from_lengths
from morphsim.base.checks import check_positive
from morphsim.base.checks import check_array as _array
from morphsim.geometry.polyline import as_polyline as as_polyline, closest_on_polyline

__all__ = ["triangle_metric", "principal_strains", "strain", "blunted_mask", "feature_distance", "bar_zone_factor",
           "BLUNTED_FACTOR", "BAR_ZONE_MAX", "strain_summary",
           "interior_vertices", "vertex_angle_deficits", "triangle_curvatures", "triangle_stress", "length_angle_deficits",
           "profile_along_curve",
           "crease_curvature_profile"]


# ----------------------------------------------------------------------------------------------
# input helpers
# ----------------------------------------------------------------------------------------------
def _triangles(T, n=None, name="T"):
    T = np.asarray(T)
    if T.ndim != 2 or T.shape[1] != 3 or not np.issubdtype(T.dtype, np.integer):
        raise ValueError(f"{name}: expected an (m, 3) integer array of vertex indices, got shape "
                         f"{np.shape(T)} dtype {T.dtype}")
    if len(T) and (T.min() < 0 or (n is not None and T.max() >= n)):
        raise ValueError(f"{name}: vertex indices must lie in [0, {n}); got [{T.min()}, {T.max()}]")
    return T.astype(np.int64)


# ----------------------------------------------------------------------------------------------
# metric and strain
# ----------------------------------------------------------------------------------------------
def triangle_metric(x3d, T, Dinv) -> np.ndarray:
    """Deformed metric per triangle in reference coordinates, ``(m, 2, 2)``.

    ``F = [x1 - x0, x2 - x0] @ Dinv[t]`` (3 x 2, or 2 x 2 for planar ``x3d``) with ``Dinv`` the inverse
    of the reference edge matrix ``[X1 - X0, X2 - X0]`` (``Model.Dinv``), and ``g = F^T F``.
    """
    x = np.asarray(x3d, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise ValueError(f"x3d: expected an (n, 3) array of deformed positions, got shape {np.shape(x3d)}")
    T = _triangles(T, len(x))
    Dinv = _array(Dinv, "Dinv", (2, 2))
    if len(Dinv) != len(T):
        raise ValueError(f"Dinv: expected one 2x2 matrix per triangle ({len(T)}), got {len(Dinv)}")
    E = np.stack([x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]], axis=-1)   # (m, d, 2)
    F = E @ Dinv
    return np.einsum("mki,mkj->mij", F, F)


def principal_strains(g, abar) -> np.ndarray:
    """Principal strains ``stretch - 1`` of ``g`` relative to ``abar``, ``(m, 2)``, largest first.

    The stretches are the square roots of the eigenvalues of ``abar^-1 g``.  Computed without
    cancellation: with ``abar = L L^T`` (Cholesky), the eigenvalues ``1 + mu`` come from the symmetric
    ``L^-1 (g - abar) L^-T``, and ``stretch - 1 = mu / (sqrt(1 + mu) + 1)``, so strains of 1e-8 are
    resolved.
    """
    g = _array(g, "g", (2, 2))
    abar = _array(abar, "abar", (2, 2))
    if g.shape != abar.shape:
        raise ValueError(f"g and abar: expected the same shape (m, 2, 2), got {g.shape} and {abar.shape}")
    a11, a12, a22 = abar[:, 0, 0], 0.5 * (abar[:, 0, 1] + abar[:, 1, 0]), abar[:, 1, 1]
    if np.any(a11 <= 0) or np.any(a11 * a22 - a12 ** 2 <= 0):
        bad = int(np.nonzero((a11 <= 0) | (a11 * a22 - a12 ** 2 <= 0))[0][0])
        raise ValueError(f"abar[{bad}] = {abar[bad].tolist()}: a metric must be positive definite")
    D = g - abar
    d11, d12, d22 = D[:, 0, 0], 0.5 * (D[:, 0, 1] + D[:, 1, 0]), D[:, 1, 1]
    l11 = np.sqrt(a11)
    l21 = a12 / l11
    l22 = np.sqrt(a22 - l21 ** 2)
    # E = L^-1 D L^-T with L^-1 = [[1/l11, 0], [-l21/(l11 l22), 1/l22]]
    i11, i21, i22 = 1.0 / l11, -l21 / (l11 * l22), 1.0 / l22
    e11 = i11 * i11 * d11
    e12 = i11 * (i21 * d11 + i22 * d12)
    e22 = i21 * i21 * d11 + 2 * i21 * i22 * d12 + i22 * i22 * d22
    mean = 0.5 * (e11 + e22)
    rad = np.hypot(0.5 * (e11 - e22), e12)
    mu = np.stack([mean + rad, mean - rad], axis=-1)
    mu = np.maximum(mu, -1.0)
    return mu / (np.sqrt(1.0 + mu) + 1.0)


def strain(g, abar) -> np.ndarray:
    """The paper's strain measure per triangle, ``(m,)``: ``sqrt((eps1^2 + eps2^2) / 2)`` with
    ``eps_i = stretch_i - 1`` the principal strains of ``g`` relative to ``abar``
    (:func:`principal_strains`).  Dimensionless, >= 0; 0 for an isometry of ``abar``."""
    e = principal_strains(g, abar)
    return np.sqrt(0.5 * np.sum(e * e, axis=-1))


# ----------------------------------------------------------------------------------------------
# blunted zones and strain statistics
# ----------------------------------------------------------------------------------------------
#: the blunted zones of the strain bar: this many thicknesses around the pattern centres and interfaces
BLUNTED_FACTOR = 10.0
#: :func:`bar_zone_factor` looks this far out (thicknesses) before it says "none"
BAR_ZONE_MAX = 100.0


def feature_distance(centroids, centers, curves, radius, domain=None, closed=None) -> np.ndarray:
    """``(m,)`` the distance (a length) of each reference ``centroids`` (m, 2) point to the nearest pattern centre
    of ``centers`` (a sequence of (2,) points; with ``domain`` given only centres inside it, ``domain.level > 0``,
    count) or interface polyline of ``curves`` (a sequence of (N, 2) arrays; exact point-to-segment distances;
    ``closed`` an optional sequence of bools, one per curve); ``inf`` where farther than ``radius``."""
    Cm = _array(centroids, "centroids", (2,))
    R = check_positive("radius", radius)
    out = np.full(len(Cm), np.inf)
    cen = [np.asarray(c, dtype=np.float64).reshape(-1) for c in (centers if centers is not None else [])]
    for i, c in enumerate(cen):
        if c.shape != (2,) or not np.all(np.isfinite(c)):
            raise ValueError(f"centers[{i}] = {c.tolist()}: expected a finite point (x, y)")
    if domain is not None and cen:
        inside = np.asarray(domain.level(np.array(cen))) > 0
        cen = [c for c, k in zip(cen, inside) if k]
    for c in cen:
        out = np.minimum(out, np.hypot(Cm[:, 0] - c[0], Cm[:, 1] - c[1]))
    curves = list(curves) if curves is not None else []
    if closed is None:
        closed = [False] * len(curves)
    if len(closed) != len(curves):
        raise ValueError(f"closed: expected one flag per curve ({len(curves)}), got {len(closed)}")
    for i, (c, cl) in enumerate(zip(curves, closed)):
        d, _, _ = closest_on_polyline(Cm, _array(c, f"curves[{i}]", (2,)), radius=R, closed=bool(cl))
        out = np.minimum(out, d)
    out[out > R] = np.inf
    return out


def blunted_mask(centroids, centers, curves, thickness, factor=BLUNTED_FACTOR, domain=None, closed=None) -> np.ndarray:
    """True where a triangle is *outside* the expected blunted zones, ``(m,)`` bool: its reference ``centroids``
    (m, 2) point is farther than ``factor * thickness`` (a length) from every pattern centre and interface
    (:func:`feature_distance`, whose arguments these are)."""
    h = check_positive("thickness", thickness)
    R = check_positive("factor", factor) * h
    return feature_distance(centroids, centers, curves, R, domain=domain, closed=closed) > R


def bar_zone_factor(strain, distance, thickness, bar: float, start: float = BLUNTED_FACTOR, ratio: float = 1.25,
                    keep: float = 0.25):
    """The blunted zones a strain bar needs: the smallest factor ``k`` (thicknesses; ``start``, ``start * ratio``,
    ... up to :data:`BAR_ZONE_MAX`) at which the 95th percentile of ``strain`` (m,) over the triangles farther
    than ``k * thickness`` from the centres and interfaces (``distance`` (m,), :func:`feature_distance`) is at
    most ``bar``; None where no such ``k`` leaves at least ``keep`` of the triangles outside.  Unweighted, as
    :func:`strain_summary` without weights."""
    s = np.asarray(strain, dtype=np.float64).reshape(-1)
    d = np.asarray(distance, dtype=np.float64).reshape(-1)
    if d.shape != s.shape:
        raise ValueError(f"distance: expected one value per strain value ({s.shape[0]}), got {d.shape[0]}")
    h = check_positive("thickness", thickness)
    k = check_positive("start", start)
    if not ratio > 1.0:
        raise ValueError(f"ratio = {ratio!r}: must be > 1")
    while k <= BAR_ZONE_MAX * (1.0 + 1e-12):
        sel = d > k * h
        if sel.sum() < keep * len(s) or not sel.any():
            return None
        if float(np.percentile(s[sel], 95)) <= bar:
            return float(k)
        k *= ratio
    return None


def _weighted_quantile(x, w, q):
    order = np.argsort(x, kind="stable")
    xs, ws = x[order], w[order]
    cw = np.cumsum(ws)
    i = int(np.searchsorted(cw, q * cw[-1], side="left"))
    return float(xs[min(i, len(xs) - 1)])


def strain_summary(strain, mask, weights=None) -> dict:
    """Statistics of a per-triangle strain measure.

    Returns ``{"all": {"rms", "p95", "max"}, "outside": {"rms", "p95", "max", "count"}}`` where
    ``outside`` is over the triangles with ``mask`` True (see :func:`blunted_mask`).  ``weights``
    (optional, e.g. reference areas) weight the rms and the 95th percentile; without them every
    triangle counts once (p95 is then ``numpy.percentile(..., 95)``).  Empty sets give NaN.
    """
    s = np.asarray(strain, dtype=np.float64).reshape(-1)
    m = np.asarray(mask, dtype=bool).reshape(-1)
    if m.shape != s.shape:
        raise ValueError(f"mask: expected one flag per strain value ({s.shape[0]}), got {m.shape[0]}")
    if weights is None:
        w = None
    else:
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.shape != s.shape or np.any(~np.isfinite(w)) or np.any(w < 0):
            raise ValueError("weights: expected one finite weight >= 0 per strain value")

    def stats(sel):
        x = s[sel]
        if len(x) == 0:
            return {"rms": math.nan, "p95": math.nan, "max": math.nan}
        if w is None:
            return {"rms": float(np.sqrt(np.mean(x * x))), "p95": float(np.percentile(x, 95)),
                    "max": float(np.max(x))}
        ww = w[sel]
        tot = ww.sum()
        if tot <= 0:
            return {"rms": math.nan, "p95": math.nan, "max": float(np.max(x))}
        return {"rms": float(np.sqrt(np.sum(ww * x * x) / tot)), "p95": _weighted_quantile(x, ww, 0.95),
                "max": float(np.max(x))}

    out = stats(m)
    out["count"] = int(m.sum())
    return {"all": stats(np.ones_like(m)), "outside": out}




# ----------------------------------------------------------------------------------------------
# discrete Gaussian curvature: angle deficits
# ----------------------------------------------------------------------------------------------
def interior_vertices(T, n) -> np.ndarray:
    """``(n,)`` bool: vertices used by ``T`` that lie on no boundary edge (an edge of one triangle)."""
    T = _triangles(T, n)
    a = T.reshape(-1)
    b = np.roll(T, -1, axis=1).reshape(-1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * n + hi
    uniq, counts = np.unique(key, return_counts=True)
    bkey = uniq[counts == 1]
    out = np.zeros(n, dtype=bool)
    out[np.unique(a)] = True
    out[bkey // n] = False
    out[bkey % n] = False
    return out


def _deficits_from_angles(T, angles, n, interior_mask):
    if interior_mask is None:
        interior_mask = interior_vertices(T, n)
    interior_mask = np.asarray(interior_mask, dtype=bool).reshape(-1)
    if interior_mask.shape != (n,):
        raise ValueError(f"interior_mask: expected {n} flags (one per vertex), got {interior_mask.shape[0]}")
    total = np.bincount(T.reshape(-1), weights=angles.reshape(-1), minlength=n)
    return np.where(interior_mask, 2.0 * np.pi - total, np.nan)


def vertex_angle_deficits(x3d, T, interior_mask=None) -> np.ndarray:
    """Angle deficit ``2 pi - sum of corner angles`` (radians) of the deformed mesh at each vertex, (n,).

    ``x3d`` (n, 3) deformed (or (n, 2) planar) positions.  Only vertices in ``interior_mask`` (default:
    :func:`interior_vertices`) get a value; the others are NaN (use ``numpy.nansum``).  The sum of the
    deficits in a patch is its total (concentrated) Gaussian curvature.
    """
    x = np.asarray(x3d, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] not in (2, 3) or not np.all(np.isfinite(x)):
        raise ValueError(f"x3d: expected a finite (n, 3) array of deformed positions, got shape {np.shape(x3d)}")
    T = _triangles(T, len(x))
    if x.shape[1] == 2:
        x = np.concatenate([x, np.zeros((len(x), 1))], axis=1)
    u = x[np.roll(T, -1, axis=1)] - x[T]       # corner k: towards T[k+1]
    v = x[np.roll(T, -2, axis=1)] - x[T]       # corner k: towards T[k+2]
    ang = np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.einsum("mkd,mkd->mk", u, v))
    return _deficits_from_angles(T, ang, len(x), interior_mask)


def triangle_curvatures(x3d, T, hinges, hinge_tris) -> tuple:
    """``(mean (m,), gaussian (m,))`` curvature per triangle of the deformed mesh, 1 / length and 1 / length^2.

    * Gaussian: each interior vertex's angle deficit over a third of its triangles' deformed area
      (:func:`vertex_angle_deficits`), averaged over the triangle's interior vertices (NaN where it has none).
    * Mean: each hinge's integrated mean curvature ``theta_e |e| / 2`` (Steiner's formula for the dihedral
      angle ``theta_e``, :func:`morphsim.sim.terms.hinge.angle`), half to each end vertex, over a third of the
      vertex's triangles' area, averaged over the triangle's interior vertices as for K (per triangle directly,
      ``sum theta_e |e| / (4 A_t)``, the relaxed unstructured strip of scenes/curl_strip scattered from 0.4
      to 1.6 times the exact value).  The sign is the hinge angle's: a sheet
      curving towards +z (the reference normal) has H < 0 (``tests/test_experiment.py`` checks both on an
      exact cylinder and sphere: H -> -1/(2R) and -1/R, K -> 0 and 1/R^2).
    """
    from morphsim.sim.terms.hinge import angle

    x = np.asarray(x3d, dtype=np.float64)
    T = _triangles(T, len(x))
    e1, e2 = x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]
    area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=-1)
    n = len(x)
    deficit = vertex_angle_deficits(x, T)
    va = np.bincount(T.reshape(-1), weights=np.repeat(area / 3.0, 3), minlength=n)
    kv = deficit / np.where(va > 0, va, np.nan)
    import warnings

    with warnings.catch_warnings():             # a triangle with no interior vertex: NaN, not a warning
        warnings.simplefilter("ignore", RuntimeWarning)
        K = np.nanmean(kv[T], axis=1) if len(T) else np.zeros(0)
    H = np.full(len(T), np.nan)
    hinges = np.asarray(hinges)
    if len(hinges):
        th = angle(x, hinges)
        le = np.linalg.norm(x[hinges[:, 1]] - x[hinges[:, 0]], axis=-1)
        w = th * le / 4.0                        # half of theta |e| / 2 to each end vertex
        hv = (np.bincount(hinges[:, 0], weights=w, minlength=n) + np.bincount(hinges[:, 1], weights=w, minlength=n))
        hv = np.where(np.isfinite(deficit), hv / np.where(va > 0, va, np.nan), np.nan)   # interior vertices
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            H = np.nanmean(hv[T], axis=1)
    return H, K


def length_angle_deficits(L, T, n, interior_mask=None) -> np.ndarray:
    """Angle deficits (radians) of the metric defined by edge lengths alone, ``(n,)``.

    ``L`` (m, 3): length of local edge ``k`` (``T[t, k] -> T[t, (k + 1) % 3]``) of each triangle, e.g.
    ``ProgrammedMetric.rest1``.  Corner angles by the cosine rule in the form
    ``atan2(4 area, b^2 + c^2 - a^2)`` (Heron area; a violated triangle inequality gives a degenerate
    corner).  Non-interior vertices are NaN, as in :func:`vertex_angle_deficits`.
    """
    n = int(n)
    T = _triangles(T, n)
    L = _array(L, "L", (3,))
    if len(L) != len(T):
        raise ValueError(f"L: expected one row of 3 lengths per triangle ({len(T)}), got {len(L)}")
    A4 = 4.0 * triangle_areas_from_lengths(L)          # 4 * area (Heron)
    # corner k lies between edges k and k-1; the opposite edge is k+1
    Lk, Lkm1, Lkp1 = L, np.roll(L, 1, axis=1), np.roll(L, -1, axis=1)
    ang = np.arctan2(np.broadcast_to(A4[:, None], L.shape), Lk ** 2 + Lkm1 ** 2 - Lkp1 ** 2)
    return _deficits_from_angles(T, ang, n, interior_mask)


# ----------------------------------------------------------------------------------------------
# crease curvature profile
# ----------------------------------------------------------------------------------------------
def profile_along_curve(points, values, curve, strip, bins, closed=False):
    """Bin point values along a reference polyline, per unit reference length.

    Points within ``strip`` (a length) of ``curve`` are binned by the arc length of their closest point
    on it (points in the end caps of an open curve are left out); each bin's sum of ``values`` is divided
    by the bin length.  ``bins`` is a number of equal bins over ``[0, curve length]`` or an increasing
    array of bin edges (arc lengths).  Returns ``(l_centers, per_length)``.  NaN values are skipped.
    """
    P = _array(points, "points", (2,))
    vals = np.asarray(values, dtype=np.float64).reshape(-1)
    if vals.shape != (len(P),):
        raise ValueError(f"values: expected one value per point ({len(P)}), got {vals.shape[0]}")
    strip = check_positive("strip", strip)
    C = as_polyline(curve)
    total = float(np.sum(np.linalg.norm(np.diff(np.vstack([C, C[:1]]) if closed else C, axis=0), axis=1)))
    if np.ndim(bins) == 0:
        nb = int(bins)
        if nb != bins or nb < 1:
            raise ValueError(f"bins = {bins!r}: expected a positive integer or an increasing array of arc lengths")
        edges = np.linspace(0.0, total, nb + 1)
    else:
        edges = np.asarray(bins, dtype=np.float64).reshape(-1)
        if len(edges) < 2 or np.any(np.diff(edges) <= 0) or not np.all(np.isfinite(edges)):
            raise ValueError("bins: an array of bin edges must be finite and strictly increasing (>= 2 values)")
    d, arc, at_end = closest_on_polyline(P, C, radius=strip, closed=closed)
    sel = (d <= strip) & ~at_end & np.isfinite(vals)
    idx = np.searchsorted(edges, arc[sel], side="right") - 1
    idx = np.where(arc[sel] == edges[-1], len(edges) - 2, idx)     # the last edge belongs to the last bin
    ok = (idx >= 0) & (idx < len(edges) - 1)
    sums = np.bincount(idx[ok], weights=vals[sel][ok], minlength=len(edges) - 1)
    return 0.5 * (edges[1:] + edges[:-1]), sums / np.diff(edges)


def crease_curvature_profile(V_ref, x3d, T, curve, strip, bins, interior_mask=None, closed=False):
    """Measured concentrated Gaussian curvature per unit *reference* length along an interface.

    The angle deficits of the deformed mesh (:func:`vertex_angle_deficits`) at interior vertices whose
    reference position ``V_ref`` lies within ``strip`` of the reference polyline ``curve`` are summed in
    arc-length bins (:func:`profile_along_curve`) and divided by the bin length.  Returns
    ``(l_centers, dOmega_dl)`` in (length, radians / length).  To compare with the paper's
    ``dOmega/dl_A`` per actuated length, divide by the actuated stretch ``|U t|`` of the interface.
    ``strip`` should span the blunted width of the crease (a few mesh edges, >= ~10 thicknesses).
    """
    V = _array(V_ref, "V_ref", (2,))
    dfc = vertex_angle_deficits(x3d, T, interior_mask)
    if len(dfc) != len(V):
        raise ValueError(f"V_ref and x3d: expected the same number of vertices, got {len(V)} and {len(dfc)}")
    return profile_along_curve(V, dfc, curve, strip, bins, closed=closed)


def triangle_stress(model, x3d, s: float = 1.0) -> tuple:
    """``(stress (m, 3, 3), principal (m, 2))``: each triangle's membrane Cauchy stress (units of ``mu``;
    global coordinates, in the deformed tangent plane) and its two principal values (larger first).

    From the stretch term's corner gradients ``G_i = dE_t / dx_i``, whatever the term (springs or a
    continuum membrane): a constant-strain triangle has ``G_i = V sigma grad N_i`` (the shape functions'
    deformed gradients) and ``sum_i x_i (x) grad N_i`` is the tangent projector, so
    ``sigma = (1 / V) sum_i G_i (x) x_i`` (symmetric for a rotation-invariant energy).  ``V``: the triangle's
    volume, ``h area_ref`` (the membrane conserves it; ``tri_thickness`` where regions differ; a gel's
    swelling is not counted: its stress is per reference volume).  ``tests/test_experiment.py``: the
    incompressible neo-Hookean membrane under an equibiaxial stretch has ``mu (lambda^2 - lambda^-4)``."""
    from morphsim.sim.terms import active

    x = np.asarray(x3d, dtype=np.float64)
    sig = np.zeros((model.n_triangles, 3, 3))
    for t in active(model):
        if t.ROLE != "stretch":
            continue
        G = t.gradient(model, x, s)                           # (m, 3 corners, 3)
        sig += np.einsum("tka,tkb->tab", G, x[np.asarray(t.elements(model))])
    h = model.thickness if model.tri_thickness is None else model.tri_thickness
    sig /= (h * model.area_ref)[:, None, None]
    sig = 0.5 * (sig + np.swapaxes(sig, 1, 2))
    # principal values in the tangent plane: sigma in an orthonormal frame (t1 along edge 0, t2 = n x t1)
    T = np.asarray(model.T)
    e1, e2 = x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]
    t1 = e1 / np.linalg.norm(e1, axis=1, keepdims=True)
    nrm = np.cross(e1, e2)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    Q = np.stack([t1, np.cross(nrm, t1)], axis=1)             # (m, 2, 3)
    w = np.linalg.eigvalsh(Q @ sig @ np.swapaxes(Q, 1, 2))    # ascending
    return sig, w[:, ::-1]
