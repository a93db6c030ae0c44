"""Edge flips that fit a reference mesh to a programmed metric: the triangles the sheet actuates into are
then as well shaped as its vertices allow, flat and actuated (issue 23, "meshes fit for the programmed
metric").

A flat mesh of well-shaped triangles becomes, under a strongly anisotropic programmed metric ``a`` (an LCE
contracting to ``lambda_par`` along the director and stretching to ``lambda_perp`` across, a ratio
``lambda_perp / lambda_par`` of 6 at ``lambda_par = 0.3``), a mesh of slivers: a triangle with an angle
near 120 degrees squashed across that angle is nearly flat in the programmed metric, and its bending and
membrane stiffness set the explicit step of the whole sheet.  Flipping such edges keeps every vertex and
every constrained edge (boundary and interfaces) and replaces a pair of triangles by the other diagonal's
pair where that makes the worse of the four shapes (each triangle flat and programmed) better -- the ramp
starts flat and ends programmed, and the explicit step is the smaller of the two ends' (``stable_dt``):

* the programmed length of an edge ``e = p - q`` is ``sqrt(e^T a(m) e)``, ``a`` at its midpoint ``m`` in the
  region of its triangles (second order in the edge, as the ``edge`` mode's quadrature);
* a triangle's shape is its longest edge squared over twice its area (edge / height; Heron's formula on the
  three lengths; inf where they make no triangle);
* an interior edge of two triangles of one region is flipped when the pair's worst shape after the flip is
  below ``(1 - FLIP_MARGIN)`` of the worst before, and both new triangles keep a reference area of at least
  ``MIN_AREA_RATIO`` of the pair's mean (the quadrilateral is convex, the reference mesh valid).

Flips run in passes over an independent set of edges (no two share a triangle) until no edge qualifies or
``MAX_PASSES``; each flip lowers the pair's worst shape, so no sequence of flips cycles.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

__all__ = ["flip_to_metric", "programmed_aspects", "FLIP_MARGIN", "MAX_PASSES", "MIN_AREA_RATIO"]

#: a flip must improve the pair's worst shape by at least this fraction (no flip on ties, where round-off
#: would decide)
FLIP_MARGIN = 1e-6
#: passes over the mesh at most (a cap: each pass flips an independent set of edges)
MAX_PASSES = 100
#: a flip whose new reference triangles would be thinner than this fraction of the pair's mean area is
#: refused (the reference mesh stays valid and its triangles not degenerate)
MIN_AREA_RATIO = 0.05


def _metric_lengths2(V, p, q, metric_of_edge) -> np.ndarray:
    e = V[q] - V[p]
    A = metric_of_edge(0.5 * (V[p] + V[q]))
    return np.einsum("ei,eij,ej->e", e, A, e)


def _aspect(a2, b2, c2):
    """Longest edge squared over twice the area of the triangle of squared side lengths ``a2, b2, c2``
    (Heron, ``16 A^2 = 2 (a2 b2 + b2 c2 + c2 a2) - (a2^2 + b2^2 + c2^2)``); inf where the lengths make no
    triangle."""
    s16 = 2.0 * (a2 * b2 + b2 * c2 + c2 * a2) - (a2 * a2 + b2 * b2 + c2 * c2)
    area = 0.25 * np.sqrt(np.maximum(s16, 0.0))
    return np.where(s16 > 0, np.maximum(np.maximum(a2, b2), c2) / np.maximum(2.0 * area, 1e-300), np.inf)


def _area(V, a, b, c):
    return 0.5 * ((V[b, 0] - V[a, 0]) * (V[c, 1] - V[a, 1]) - (V[b, 1] - V[a, 1]) * (V[c, 0] - V[a, 0]))


def _lengths2(V, u, v, region, fns) -> np.ndarray:
    """Programmed squared lengths of the edges ``u -> v`` (vertex index arrays), each in the metric of its
    region (``region`` per edge, ``fns[r]`` region ``r``'s metric)."""
    out = np.zeros(len(u))
    for r in np.unique(region):
        sel = region == r
        out[sel] = _metric_lengths2(V, u[sel], v[sel], fns[r])
    return out


def programmed_aspects(V: np.ndarray, T: np.ndarray, region: np.ndarray,
                       region_metric: Sequence[Callable]) -> np.ndarray:
    """(m,) longest programmed edge squared over twice the programmed area (edge / height; 1.15 for the
    equilateral triangle), lengths as the flips measure them; inf where the three lengths make no triangle
    (a metric varying fast across the triangle: the model takes its centroid lengths there)."""
    L2 = [_lengths2(V, T[:, k], T[:, (k + 1) % 3], region, region_metric) for k in range(3)]
    return _aspect(*L2)


#: the six edges of a flip's quadrilateral (p, q the shared edge, c and d the opposite vertices); the pair
#: before is (p q c), (q p d), after (c d q), (d c p)
_QUAD_EDGES = ("pq", "pc", "qc", "pd", "qd", "cd")
_BEFORE = (("pq", "pc", "qc"), ("pq", "pd", "qd"))
_AFTER = (("cd", "qc", "qd"), ("cd", "pc", "pd"))


def _worst_shape(L2: dict, F2: dict, pair) -> np.ndarray:
    """The worst of the pair's two triangles, each the worse of its programmed (``L2``) and flat (``F2``)
    shape (squared lengths by edge name)."""
    return np.maximum.reduce([_aspect(*(L[e] for e in tri)) for L in (L2, F2) for tri in pair])


def _interior_pairs(T: np.ndarray, region: np.ndarray, fixed: set):
    """``(t1, k1, t2, k2)``: the two triangles of each interior edge of one region that is not a constrained
    edge, and the edge's local index in each (edge ``k`` of a triangle joins corners ``k`` and ``k + 1``)."""
    a, b = T, np.roll(T, -1, axis=1)
    key = np.stack([np.minimum(a, b), np.maximum(a, b)], -1).reshape(-1, 2)
    order = np.lexsort((key[:, 1], key[:, 0]))
    ks = key[order]
    same = np.all(ks[1:] == ks[:-1], axis=1)
    i1, i2 = order[:-1][same], order[1:][same]                 # flat indices 3 t + k of the two sides
    keep = region[i1 // 3] == region[i2 // 3]
    if fixed:
        keep &= np.array([tuple(e) not in fixed for e in ks[:-1][same].tolist()], dtype=bool)
    i1, i2 = i1[keep], i2[keep]
    return i1 // 3, i1 % 3, i2 // 3, i2 % 3


def _independent(cand: np.ndarray, t1: np.ndarray, t2: np.ndarray, m: int) -> np.ndarray:
    """The candidates in order, skipping any whose triangles an earlier one took: no triangle in two flips."""
    used = np.zeros(m, bool)
    take = []
    for j in cand:
        if not used[t1[j]] and not used[t2[j]]:
            used[t1[j]] = used[t2[j]] = True
            take.append(j)
    return np.asarray(take, dtype=np.int64)


def flip_to_metric(mesh, region_metric: Sequence[Callable]):
    """``(mesh, flips)``: ``mesh`` with its interior edges flipped to fit the programmed metric (module
    docstring); ``region_metric[r](points (N, 2)) -> (N, 2, 2)`` the metric of
    region ``r``.  Boundary and interface edges are kept; the returned mesh's ``edges`` and
    ``interface_tris`` are rebuilt, everything else (vertices, regions, curves) is the input's."""
    V = np.asarray(mesh.V, dtype=np.float64)
    T = np.array(mesh.T, dtype=np.int64)
    region = np.asarray(mesh.region)
    m = len(T)
    fixed = set(map(tuple, np.sort(np.asarray(mesh.interface_edges, dtype=np.int64).reshape(-1, 2), axis=1)))
    fns = [lambda pts, f=f: np.asarray(f(pts), dtype=np.float64) for f in region_metric]
    flips = 0
    for _ in range(MAX_PASSES):
        t1, k1, t2, k2 = _interior_pairs(T, region, fixed)
        if not len(t1):
            break
        ends = {"p": T[t1, k1], "q": T[t1, (k1 + 1) % 3],          # the edge p -> q in t1
                "c": T[t1, (k1 + 2) % 3], "d": T[t2, (k2 + 2) % 3]}  # the opposite vertices
        L2 = {e: _lengths2(V, ends[e[0]], ends[e[1]], region[t1], fns) for e in _QUAD_EDGES}
        F2 = {e: np.sum((V[ends[e[1]]] - V[ends[e[0]]]) ** 2, axis=1) for e in _QUAD_EDGES}
        before, after = _worst_shape(L2, F2, _BEFORE), _worst_shape(L2, F2, _AFTER)
        p, q, c, d = ends["p"], ends["q"], ends["c"], ends["d"]
        # the new triangles (c, d, q) in t1 and (d, c, p) in t2, anticlockwise when the quad is convex
        floor = MIN_AREA_RATIO * 0.5 * (_area(V, p, q, c) + _area(V, q, p, d))
        ok = (after < before * (1.0 - FLIP_MARGIN)) & (_area(V, c, d, q) > floor) & (_area(V, d, c, p) > floor)
        cand = np.nonzero(ok)[0]
        if not len(cand):
            break
        # worst first (the largest improvement)
        with np.errstate(invalid="ignore"):
            gain = np.where(np.isfinite(before), before / np.maximum(after, 1e-300), 0.0)
        take = _independent(cand[np.argsort(-gain[cand], kind="stable")], t1, t2, m)
        T[t1[take]] = np.stack([c[take], d[take], q[take]], -1)
        T[t2[take]] = np.stack([d[take], c[take], p[take]], -1)
        flips += len(take)
    if not flips:
        return mesh, 0
    return _rebuilt(mesh, T.astype(np.int32)), flips


def _rebuilt(mesh, T):
    """``mesh`` with triangles ``T`` (same vertices, regions, constrained edges): edges and interface_tris
    recomputed."""
    a, b = T.reshape(-1), np.roll(T, -1, axis=1).reshape(-1)
    edges = np.unique(np.stack([np.minimum(a, b), np.maximum(a, b)], -1), axis=0).astype(np.int32)
    tri_of = {(u, v): i // 3 for i, (u, v) in enumerate(zip(a.tolist(), b.tolist()))}   # directed edge -> triangle
    ie = np.asarray(mesh.interface_edges).reshape(-1, 2).tolist()
    itris = np.array([[tri_of.get((u, v), -1), tri_of.get((v, u), -1)] for u, v in ie], dtype=np.int32).reshape(-1, 2)
    return replace(mesh, T=T, edges=edges, interface_tris=itris)
