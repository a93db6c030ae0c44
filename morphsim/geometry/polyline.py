"""Polylines in the reference plane: closest points and distances (used by the mesher, the blunted-zone
mask and the crease profiles).  Pure NumPy plus ``scipy.spatial.cKDTree``; positions in the scene's
length unit.
"""
from __future__ import annotations

import math

import numpy as np
from morphsim.base.checks import check_array

__all__ = ["closest_on_polyline"]




def as_polyline(curve, name="curve", closed=False):
    c = check_array(curve, name, (2,))
    if len(c) < 2:
        raise ValueError(f"{name}: a polyline needs at least 2 points, got {len(c)}")
    if closed:
        c = np.vstack([c, c[:1]])
    return c


def closest_on_polyline(points, curve, radius=np.inf, closed=False):
    """Closest points of a polyline to ``points`` (reference plane).

    ``curve`` (N, 2) is a polyline (``closed`` adds the segment from the last point back to the first).
    Only distances ``<= radius`` are searched (a KD-tree on ``points``; with ``radius = inf`` every
    point gets its distance, at a cost of (points x segments)).  Returns ``(dist, arclength, at_end)``: ``dist`` (n,) the distance (``inf`` where
    farther than ``radius``), ``arclength`` (n,) the arc length of the closest point from the first
    point of the polyline (NaN where not found), ``at_end`` (n,) bool, True where the closest point
    is an end point of an open polyline (a point in the end caps, beyond the curve).
    """
    P = check_array(points, "points", (2,))
    C = as_polyline(curve, closed=closed)
    A, B = C[:-1], C[1:]
    seg = B - A
    seglen = np.linalg.norm(seg, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seglen)])
    n = len(P)
    dist = np.full(n, np.inf)
    arc = np.full(n, np.nan)
    end = np.zeros(n, dtype=bool)
    if n == 0:
        return dist, arc, end
    radius = float(radius)
    if not (radius > 0):
        raise ValueError(f"radius = {radius!r}: must be > 0")

    if math.isinf(radius):
        # every point: bound the search by the largest point-to-polyline distance
        lo = np.minimum(P.min(0), C.min(0))
        hi = np.maximum(P.max(0), C.max(0))
        radius = 2.0 * float(np.linalg.norm(hi - lo)) + 1.0
    from scipy.spatial import cKDTree
    # split long segments so that the candidate search stays local
    h = max(radius, float(np.median(seglen)))
    k = np.maximum(1, np.ceil(seglen / h).astype(np.int64))
    parent = np.repeat(np.arange(len(A)), k)
    j = np.arange(len(parent)) - np.repeat(np.cumsum(k) - k, k)
    f0 = j / k[parent]
    f1 = (j + 1) / k[parent]
    sub_a = A[parent] + f0[:, None] * seg[parent]
    sub_e = (f1 - f0)[:, None] * seg[parent]
    sub_off = f0 * seglen[parent]
    mids = sub_a + 0.5 * sub_e
    half = 0.5 * np.linalg.norm(sub_e, axis=1)
    lists = cKDTree(P).query_ball_point(mids, r=half + radius)
    counts = np.array([len(l) for l in lists], dtype=np.int64)
    if counts.sum() == 0:
        return dist, arc, end
    pi = np.concatenate([np.asarray(l, dtype=np.int64) for l in lists if len(l)])
    si = np.repeat(np.arange(len(lists)), counts)

    e = sub_e[si]
    ee = np.einsum("ij,ij->i", e, e)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.einsum("ij,ij->i", P[pi] - sub_a[si], e) / ee
    u = np.where(ee > 0, np.clip(u, 0.0, 1.0), 0.0)
    foot = sub_a[si] + u[:, None] * e
    d = np.linalg.norm(P[pi] - foot, axis=1)
    keep = d <= radius
    pi, si, u, d = pi[keep], si[keep], u[keep], d[keep]
    if len(pi) == 0:
        return dist, arc, end
    order = np.lexsort((si, d, pi))
    first = order[np.r_[True, pi[order][1:] != pi[order][:-1]]]
    p = pi[first]
    dist[p] = d[first]
    par = parent[si[first]]
    arc[p] = cum[par] + sub_off[si[first]] + u[first] * np.linalg.norm(sub_e[si[first]], axis=1)
    if not closed:
        end[p] = (arc[p] <= 0.0) | (arc[p] >= cum[-1])
    return dist, arc, end
