"""A simulated sheet against its design target: the distance to a target surface after rigid alignment, the
measured total crease curvature of a designed twinned pair."""
from __future__ import annotations
import math
from dataclasses import dataclass
from typing import Optional
import numpy as np
from morphsim.theory.crease_design import CreaseDesign, crease_total


# ----------------------------------------------------------------------------------------------
# simulated against target
# ----------------------------------------------------------------------------------------------
@dataclass
class SurfaceDistance:
    """A simulated sheet against the target surface, after the best rigid alignment (mirror image tried) of
    the target onto the simulation over the vertices outside the blunted zones.  Lengths in the scene's
    unit: ``rms`` / ``max`` point-to-point distance (simulated vertex to its own target point, so tangential
    slip counts too); ``normal_max`` / ``normal_rms`` the distance of each aligned simulated vertex to the
    target *surface* (for a sphere: ``| |x - c| - R |``; else to the nearest of the target's points on a
    dense sampling); ``aligned``: the target points after alignment (n, 3), all vertices."""

    rms: float
    max: float
    normal_rms: float
    normal_max: float
    vertices: int
    aligned: np.ndarray


def center_of(design):
    return design.pattern.center if hasattr(design, "pattern") else design.center


def surface_distance(design, X, x, mask=None, sphere_radius: Optional[float] = None) -> SurfaceDistance:
    """Compare the simulated vertices ``x`` (n, 3) of reference points ``X`` (n, 2) with the target surface of
    ``design`` (:meth:`LCEDesign.target_map`).  ``mask``: vertices compared (default all)."""
    from scipy.spatial import cKDTree

    from morphsim.geometry.align import rigid_align

    sel = np.ones(len(x), bool) if mask is None else np.asarray(mask, bool)
    exact = design.target_map(X)
    best = None
    for flip in (1.0, -1.0):
        e = exact.copy()
        e[:, 2] *= flip
        R, t, rms = rigid_align(e[sel], x[sel])
        if best is None or rms < best[2]:
            best = (R, t, rms, flip)
    R, t, rms, flip = best
    e = exact.copy()
    e[:, 2] *= flip
    aligned = e @ R.T + t
    d = np.linalg.norm(aligned[sel] - x[sel], axis=1)
    if sphere_radius is not None:          # the sphere's centre: the aligned pole minus R along the axis
        c = (np.array([0.0, 0.0, -sphere_radius * flip]) @ R.T) + t
        nd = np.abs(np.linalg.norm(x[sel] - c, axis=1) - sphere_radius)
    else:                                  # to the tangent plane at the nearest point of a dense sampling
        c0 = np.asarray(center_of(design), float)
        r_max = float(np.hypot(*(X[sel] - c0).T).max())
        # 400 radii x 720 angles: the tangent plane of the nearest sample is within kappa d^2 / 2 ~ 1e-5 of the
        # surface (d: half the sample spacing, <= 0.0035 on a unit disc)
        Rg, Tg = np.meshgrid(np.linspace(0.0, 1.0, 400) * r_max, np.linspace(-math.pi, math.pi, 721)[:-1])
        P = np.stack([c0[0] + Rg.ravel() * np.cos(Tg.ravel()), c0[1] + Rg.ravel() * np.sin(Tg.ravel())], -1)
        h = 1e-6 * max(r_max, 1e-3)

        def placed(Q):
            q = design.target_map(Q)
            q[:, 2] *= flip
            return q @ R.T + t

        S = placed(P)
        nrm = np.cross(placed(P + [h, 0.0]) - placed(P - [h, 0.0]), placed(P + [0.0, h]) - placed(P - [0.0, h]))
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
        j = cKDTree(S).query(x[sel])[1]
        nd = np.abs(np.sum((x[sel] - S[j]) * nrm[j], axis=1))
    return SurfaceDistance(rms=float(np.sqrt(np.mean(d ** 2))), max=float(d.max()),
                           normal_rms=float(np.sqrt(np.mean(nd ** 2))), normal_max=float(nd.max()),
                           vertices=int(sel.sum()), aligned=aligned)


# ----------------------------------------------------------------------------------------------
# measured in a simulation
# ----------------------------------------------------------------------------------------------
@dataclass
class MeasuredTotal:
    """Crease curvature of a simulated twinned pair over the bins of :func:`morphsim.validation.crease.crease_profile`
    that lie inside ``|y| <= half_length`` (``y0``..``y1``, the span they cover): ``measured`` (angle deficits,
    radians), ``predicted`` (crease_gc over the same bins), ``target`` (the design's total over the same span),
    ``relative_error`` = ``|measured - target| / |target|``; ``profile``: the CreaseProfile."""

    measured: float
    predicted: float
    target: float
    y0: float
    y1: float
    bins: int
    relative_error: float
    profile: object


def measured_total(asm, x, design: CreaseDesign, interface: int = 0) -> MeasuredTotal:
    from morphsim.validation.crease import crease_profile

    cp = crease_profile(asm, x, interface)
    P = np.asarray(asm.interfaces[interface].points, float)
    P = P[np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-12]]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    ya = np.interp(cp.l - cp.bin / 2, arc, P[:, 1])
    yb = np.interp(cp.l + cp.bin / 2, arc, P[:, 1])
    lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
    L = design.half_length
    sel = cp.used & (lo >= -L - 1e-6) & (hi <= L + 1e-6)
    if not np.any(sel):
        raise ValueError(f"no crease bin lies within |y| <= {L:g}")
    y0, y1 = float(lo[sel].min()), float(hi[sel].max())
    meas = float(np.sum(cp.measured[sel] * cp.bin))
    pred = float(np.sum(cp.predicted[sel] * cp.bin))
    target = crease_total(design.alpha, design.spacing, design.material, y0, y1)
    return MeasuredTotal(meas, pred, target, y0, y1, int(sel.sum()), abs(meas - target) / max(abs(target), 1e-300), cp)
