"""Point location in a planar triangle mesh (reference plane, scene length unit).

One definition, used to carry a shape between meshes (:mod:`morphsim.io.restart`) and to read per-cell data
at arbitrary points (:mod:`morphsim.io.data`).
"""
from __future__ import annotations

import numpy as np

__all__ = ["locate_triangles"]


def locate_triangles(V: np.ndarray, T: np.ndarray, P: np.ndarray, k: int = 8, tree=None):
    """``(tri (N,), bc (N, 3), found (N,))``: for each point of ``P`` (N, 2) the triangle of ``(V, T)`` that
    contains it (searched among the ``k`` triangles with the nearest centroids; a point on a shared edge
    takes the first candidate that holds it, within a barycentric tolerance of 1e-12), its barycentric
    coordinates there, and whether one was found (``tri`` is then the nearest centroid's triangle and ``bc``
    is that triangle's, possibly negative).  ``tree``: an optional ``cKDTree`` of the centroids, to reuse."""
    from scipy.spatial import cKDTree

    P = np.asarray(P, dtype=np.float64).reshape(-1, 2)
    k = min(k, len(T))
    if tree is None:
        tree = cKDTree(V[T].mean(axis=1))
    _, cand = tree.query(P, k=k)
    cand = np.asarray(cand).reshape(len(P), k)
    a, b, c = (V[T[cand, j]] for j in range(3))                       # (N, k, 2) corners
    u, v, w = b - a, c - a, P[:, None, :] - a
    det = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = (w[..., 0] * v[..., 1] - w[..., 1] * v[..., 0]) / det
        l2 = (u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]) / det
    bc = np.stack([1.0 - l1 - l2, l1, l2], axis=-1)                   # (N, k, 3)
    inside = np.all(bc >= -1e-12, axis=-1) & (np.abs(det) > 0)
    first = np.argmax(inside, axis=1)
    rows = np.arange(len(P))
    found = inside[rows, first]
    return cand[rows, first], bc[rows, first], found
