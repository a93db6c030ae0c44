"""Comparisons of a simulated sheet with exact references: fitted cone angle, distance to an exact
isometry after the best rigid alignment.  Pure numpy on final positions; no I/O, no simulation."""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

__all__ = ["fit_cone_half_angle", "shape_rms"]


def fit_cone_half_angle(X: np.ndarray, x: np.ndarray, center=(0.0, 0.0), r_min: float = 0.2,
                        r_max: Optional[float] = None, rings: int = 12) -> dict:
    """Half-angle (radians, axis to slant) of the deformed sheet ``x`` (n, 3) of a single-centre pattern.

    Vertices are grouped in rings of reference radius between ``r_min`` and ``r_max`` about ``center``;
    each ring is a circle in a plane normal to the axis (rotational symmetry), so the axis is the common
    normal of the rings (smallest principal direction of the ring points about their centroids) through
    the mean centroid, and the half-angle follows from the slope of the ring radius (distance from the
    axis) against the height along the axis: ``tan(phi) = d rho / d z``.  The tip (blunted)
    is left out by ``r_min``.
    """
    X = np.asarray(X)
    r = np.hypot(X[:, 0] - center[0], X[:, 1] - center[1])
    r_max = r_max if r_max is not None else 0.95 * r.max()
    edges = np.linspace(r_min, r_max, rings + 1)
    cents, sel_rings = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (r >= a) & (r < b)
        if np.count_nonzero(sel) < 10:
            continue
        cents.append(x[sel].mean(axis=0))
        sel_rings.append(sel)
    cents = np.array(cents)
    # each ring is a circle in a plane normal to the axis: the axis is the normal of all rings
    # (their points, each centred on its ring's centroid), the least-varying direction
    pooled = np.vstack([x[sel] - c for sel, c in zip(sel_rings, cents)])
    _, _, vt = np.linalg.svd(pooled, full_matrices=False)
    axis = vt[-1]
    c0 = cents.mean(axis=0)
    rho, z = [], []
    for sel in sel_rings:
        d = x[sel] - c0
        h = d @ axis
        perp = d - h[:, None] * axis
        rho.append(np.linalg.norm(perp, axis=1))
        z.append(h)
    rho = np.concatenate(rho)
    z = np.concatenate(z)
    slope = np.polyfit(z, rho, 1)[0]
    phi = math.atan(abs(slope))
    resid = rho - np.polyval(np.polyfit(z, rho, 1), z)
    return {"half_angle": phi, "axis": axis, "fit_rms": float(np.sqrt(np.mean(resid ** 2)))}


def shape_rms(x: np.ndarray, exact: np.ndarray, mask: Optional[np.ndarray] = None) -> float:
    """RMS distance between the simulated vertices and the exact isometry's, after the best proper rigid
    alignment of the exact shape onto the simulation (over the vertices in ``mask``).  The mirror image
    is also tried (an isometry's reflection is one too), and the smaller distance is returned."""
    from .analysis import rigid_align

    sel = np.ones(len(x), bool) if mask is None else np.asarray(mask, bool)
    best = math.inf
    for flip in (1.0, -1.0):
        e = exact.copy()
        e[:, 2] *= flip
        R, t, rms = rigid_align(e[sel], x[sel])
        best = min(best, float(rms))
    return best
