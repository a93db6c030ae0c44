"""Programmed (actuated) edge lengths and triangle metrics of a mesh, and the interface mismatch report.

Each region of a :class:`morphsim.geometry.mesh.Mesh` carries its own programmed metric ``a(x)`` (eq. 2.2,
``(N, 2, 2)`` in reference coordinates, dimensionless).  The actuated length of a reference segment
``X0 -> X0 + e`` is ``int_0^1 sqrt(e . a(X0 + t e) e) dt`` (scene length unit).

* ``mode="edge"``: that integral for every triangle edge, by Gauss-Legendre quadrature with
  ``n_gauss`` points, using the triangle's own region's metric.  Each distinct (edge, region) pair is
  evaluated once, in a fixed direction, so two triangles of one region sharing an edge get bitwise
  equal lengths; an interface edge gets one length per side.
* ``mode="centroid"``: the metric of the triangle's region sampled at its centroid,
  ``L_k = sqrt(e_k . a e_k)`` (first order in the mesh size; shared edges generally disagree).
* ``mode="cells"``: the centroid lengths, each edge shared by two triangles of one region given the mean of
  their two lengths (a midpoint estimate, second order like ``edge``; the mode of a sheet read from a mesh
  file with piecewise-constant cell data, where ``edge``'s quadrature points on a shared edge would take
  either cell's data).

``abar`` is the constant metric of each triangle that its three lengths define
(:func:`morphsim.sim.model.metric_from_lengths_map`).  Across an interface edge the two sides' lengths
differ when the interface is not metric compatible (paper eq. 2.3); :class:`InterfaceMismatch`
reports the relative mismatch ``|L_left - L_right| / ((L_left + L_right) / 2)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from morphsim.sim.model import metric_from_lengths_map

__all__ = ["ProgrammedMetric", "InterfaceMismatch", "programmed_lengths", "pattern_metrics", "MODES"]

MODES = ("edge", "centroid", "cells")
MAX_GAUSS = 20


@dataclass
class InterfaceMismatch:
    """Length mismatch across interface edges.

    ``edges`` (K, 2) the oriented interface edges, ``curve_id`` (K,) their curve, ``left``/``right`` (K,)
    the edge's programmed length in the triangle to its left / right (scene unit), ``relative`` (K,)
    ``|left - right| / mean(left, right)``; ``max`` and ``rms`` summarise ``relative`` (0 when K = 0).
    """

    edges: np.ndarray
    curve_id: np.ndarray
    left: np.ndarray
    right: np.ndarray
    relative: np.ndarray
    max: float
    rms: float

    def per_curve(self) -> dict:
        """``{curve index: {"max", "rms", "count"}}`` of the relative mismatch."""
        out = {}
        for c in np.unique(self.curve_id):
            r = self.relative[self.curve_id == c]
            out[int(c)] = {"max": float(r.max()), "rms": float(np.sqrt(np.mean(r * r))), "count": int(len(r))}
        return out


@dataclass
class ProgrammedMetric:
    """Programmed lengths and metrics of a mesh.

    ``rest1`` (m, 3) actuated length of local edge k (``T[t, k] -> T[t, (k + 1) % 3]``), scene unit;
    ``abar`` (m, 2, 2) the triangle metric those lengths define (reference coordinates);
    ``triangle_inequality_ok`` True when every triangle's lengths satisfy the strict triangle
    inequality, ``violating`` the indices of those that do not; ``interface`` the mismatch report;
    ``mode`` and ``n_gauss`` as computed.
    """

    rest1: np.ndarray
    abar: np.ndarray
    triangle_inequality_ok: bool
    violating: np.ndarray
    interface: InterfaceMismatch
    mode: str
    n_gauss: int
    fallback: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # centroid-metric triangles


def pattern_metrics(patterns, material) -> list:
    """One metric callable per pattern: ``points -> morphsim.theory.patterns.metric(pattern, material, points)``."""
    from morphsim.theory.patterns import metric

    return [lambda p, pat=pat: metric(pat, material, p) for pat in patterns]


def _eval_metric(fn, pts, r):
    A = np.asarray(fn(pts), dtype=np.float64)
    if A.shape != (len(pts), 2, 2):
        raise ValueError(f"region_metric[{r}]: expected an (N, 2, 2) array of metrics for N = {len(pts)} "
                         f"points, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"region_metric[{r}]: returned NaN or Inf metrics; allowed: finite, positive "
                         "definite 2x2 matrices")
    return A


def _quad_form(e, A, r):
    q = np.einsum("ni,nij,nj->n", e, A, e)
    if np.any(q <= 0):
        raise ValueError(f"region_metric[{r}]: not positive definite (e . a e <= 0 for some edge direction)")
    return q


def programmed_lengths(mesh, region_metric, mode: str = "edge", n_gauss: int = 3) -> ProgrammedMetric:
    """Programmed edge lengths of ``mesh`` (a :class:`morphsim.geometry.mesh.Mesh`).

    ``region_metric``: a sequence with one callable per region (index = ``mesh.region`` value), each
    mapping reference points (N, 2) to metrics (N, 2, 2); a single callable serves every region.
    ``mode``: ``"edge"`` (Gauss-Legendre with ``n_gauss`` points along each edge) or ``"centroid"``.
    Triangles with ``region == -1`` are an error (:func:`morphsim.geometry.mesh.check_regions`).
    """
    from morphsim.geometry.mesh import check_regions

    if mode not in MODES:
        raise ValueError(f"mode = {mode!r}: allowed {' or '.join(repr(m) for m in MODES)}")
    if isinstance(n_gauss, bool) or not isinstance(n_gauss, (int, np.integer)) or not 1 <= n_gauss <= MAX_GAUSS:
        raise ValueError(f"n_gauss = {n_gauss!r}: allowed an integer number of quadrature points, "
                         f"1 <= n_gauss <= {MAX_GAUSS}")
    n_gauss = int(n_gauss)
    V = np.asarray(mesh.V, dtype=np.float64)
    T = np.asarray(mesh.T, dtype=np.int64)
    region = np.asarray(mesh.region, dtype=np.int64)
    check_regions(mesh)
    n, m = len(V), len(T)
    nreg = int(region.max()) + 1 if m else 0
    if callable(region_metric):
        fns = [region_metric] * nreg
    else:
        fns = list(region_metric)
        if len(fns) < nreg:
            raise ValueError(f"region_metric: {len(fns)} metric(s) given but the mesh has {nreg} regions; "
                             "allowed: one callable per region seed")
        for r, f in enumerate(fns):
            if not callable(f):
                raise ValueError(f"region_metric[{r}] = {f!r}: expected a callable points (N, 2) -> (N, 2, 2)")

    if mode == "edge":
        a = T.reshape(-1)
        b = np.roll(T, -1, axis=1).reshape(-1)
        r = np.repeat(region, 3)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = (r * n + lo) * n + hi
        uk, inv = np.unique(key, return_inverse=True)
        r_u, lo_u, hi_u = uk // (n * n), (uk // n) % n, uk % n
        X0 = V[lo_u]
        E = V[hi_u] - X0
        x, w = np.polynomial.legendre.leggauss(n_gauss)
        x01, w01 = 0.5 * (x + 1.0), 0.5 * w
        L_u = np.empty(len(uk))
        for ri in range(nreg):
            sel = np.nonzero(r_u == ri)[0]
            if len(sel) == 0:
                continue
            pts = (X0[sel, None, :] + x01[None, :, None] * E[sel, None, :]).reshape(-1, 2)
            A = _eval_metric(fns[ri], pts, ri)
            q = _quad_form(np.repeat(E[sel], n_gauss, axis=0), A, ri).reshape(len(sel), n_gauss)
            L_u[sel] = np.sqrt(q) @ w01
        rest1 = L_u[inv].reshape(m, 3)
        # where the metric turns so fast within a triangle (next to a pattern centre, strong
        # anisotropy, coarse mesh) that its three integrated lengths make no triangle, fall back to
        # the centroid metric for that triangle (always a valid triangle); reported in ``fallback``
        fallback = _violating(rest1)
        if len(fallback):
            rest1[fallback] = _centroid_lengths(V, T, region, fns, fallback)
    else:
        rest1 = _centroid_lengths(V, T, region, fns, np.arange(m))
        fallback = np.zeros(0, np.int64)
        if mode == "cells":
            own = rest1.copy()
            a = T.reshape(-1)
            b = np.roll(T, -1, axis=1).reshape(-1)
            key = (np.repeat(region, 3) * n + np.minimum(a, b)) * n + np.maximum(a, b)
            _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
            rest1 = (np.bincount(inv, weights=own.reshape(-1)) / cnt)[inv].reshape(m, 3)
            fallback = _violating(rest1)
            if len(fallback):
                rest1[fallback] = own[fallback]

    coef = np.einsum("mij,mj->mi", metric_from_lengths_map(V, T), rest1 ** 2)
    abar = np.stack([np.stack([coef[:, 0], coef[:, 1]], -1), np.stack([coef[:, 1], coef[:, 2]], -1)], -1)
    bad = _violating(rest1)

    ie = np.asarray(getattr(mesh, "interface_edges", np.zeros((0, 2))), dtype=np.int64).reshape(-1, 2)
    it = np.asarray(getattr(mesh, "interface_tris", np.zeros((0, 2))), dtype=np.int64).reshape(-1, 2)
    cid = np.asarray(getattr(mesh, "curve_id", np.zeros(0)), dtype=np.int32).reshape(-1)
    if len(ie):
        def side(t, p, q):
            k = np.argmax((T[t] == p[:, None]) & (np.roll(T[t], -1, axis=1) == q[:, None]), axis=1)
            return rest1[t, k]
        left = side(it[:, 0], ie[:, 0], ie[:, 1])
        right = side(it[:, 1], ie[:, 1], ie[:, 0])
        rel = np.abs(left - right) / (0.5 * (left + right))
        mis = InterfaceMismatch(edges=ie, curve_id=cid, left=left, right=right, relative=rel,
                                max=float(rel.max()), rms=float(np.sqrt(np.mean(rel * rel))))
    else:
        z = np.zeros(0)
        mis = InterfaceMismatch(edges=ie, curve_id=cid, left=z, right=z, relative=z, max=0.0, rms=0.0)
    return ProgrammedMetric(rest1=rest1, abar=abar, triangle_inequality_ok=len(bad) == 0, violating=bad,
                            interface=mis, mode=mode, n_gauss=n_gauss, fallback=fallback)


def _violating(L: np.ndarray) -> np.ndarray:
    """Triangles whose three lengths violate the strict triangle inequality."""
    return np.nonzero(np.any(2.0 * L >= L.sum(axis=1)[:, None], axis=1))[0]


def _centroid_lengths(V, T, region, fns, tris) -> np.ndarray:
    """Edge lengths of the triangles ``tris`` with their region's metric sampled at the centroid."""
    E = V[np.roll(T[tris], -1, axis=1)] - V[T[tris]]          # (k, 3, 2)
    C = V[T[tris]].mean(axis=1)
    out = np.empty((len(tris), 3))
    reg = region[tris]
    for ri in np.unique(reg):
        sel = np.nonzero(reg == ri)[0]
        A = _eval_metric(fns[ri], C[sel], int(ri))
        q = _quad_form(E[sel].reshape(-1, 2), np.repeat(A, 3, axis=0), int(ri))
        out[sel] = np.sqrt(q).reshape(-1, 3)
    return out
