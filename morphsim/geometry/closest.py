"""The distance from points to a triangulated surface (exact closest points on the nearest candidate
triangles), for comparing a simulated sheet with a target mesh."""
from __future__ import annotations

import numpy as np

__all__ = ["closest_on_triangles", "point_to_mesh"]


def closest_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """(N, 3) the closest point to each ``P[i]`` on the triangle ``(A[i], B[i], C[i])`` (Ericson, *Real-Time
    Collision Detection*, 5.1.5: the Voronoi regions of the vertices, edges and face in turn)."""
    ab, ac, ap = B - A, C - A, P - A
    d1, d2 = np.sum(ab * ap, 1), np.sum(ac * ap, 1)
    bp = P - B
    d3, d4 = np.sum(ab * bp, 1), np.sum(ac * bp, 1)
    cp = P - C
    d5, d6 = np.sum(ab * cp, 1), np.sum(ac * cp, 1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    den = np.where(va + vb + vc == 0, 1.0, va + vb + vc)
    v, w = vb / den, vc / den
    out = A + v[:, None] * ab + w[:, None] * ac                      # inside the face
    with np.errstate(divide="ignore", invalid="ignore"):
        cases = [
            ((vc <= 0) & (d1 >= 0) & (d3 <= 0), A + (d1 / (d1 - d3))[:, None] * ab),                    # edge AB
            ((vb <= 0) & (d2 >= 0) & (d6 <= 0), A + (d2 / (d2 - d6))[:, None] * ac),                    # edge AC
            ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
             B + ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[:, None] * (C - B)),                              # edge BC
            ((d6 >= 0) & (d5 <= d6), C), ((d3 >= 0) & (d4 <= d3), B), ((d1 <= 0) & (d2 <= 0), A),       # vertices
        ]
    for mask, q in cases:                       # later cases (vertices) win, as in the sequential test
        out = np.where(mask[:, None], q, out)
    return out


def point_to_mesh(P: np.ndarray, V: np.ndarray, F: np.ndarray, k: int = 16):
    """``(distance (N,), closest point (N, 3))`` from points ``P`` (N, 3) to the surface ``(V, F)``, over the
    ``k`` triangles with the nearest centroids (exact for a mesh whose triangles are within a few times
    each other's size)."""
    from scipy.spatial import cKDTree

    cent = V[F].mean(axis=1)
    k = min(k, len(F))
    _, cand = cKDTree(cent).query(P, k=k)
    cand = cand.reshape(len(P), k)
    best_d = np.full(len(P), np.inf)
    best_q = np.zeros_like(P)
    for j in range(k):
        t = F[cand[:, j]]
        q = closest_on_triangles(P, V[t[:, 0]], V[t[:, 1]], V[t[:, 2]])
        d = np.linalg.norm(P - q, axis=1)
        better = d < best_d
        best_d = np.where(better, d, best_d)
        best_q[better] = q[better]
    return best_d, best_q
