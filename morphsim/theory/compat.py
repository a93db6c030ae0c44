"""Metric compatibility of two spontaneous deformations at a point (paper section 2.1, eq. 2.3-2.5, 2.10).

A reference direction ``t`` is compatible when both regions give it the same actuated length,
``t . a1 t = t . a2 t`` (eq. 2.3).  Directions are unit vectors; ``t`` and ``-t`` are one line, so at most
two directions are returned.  Angles in radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["compatible_directions", "compatibility", "Compatibility", "twinning_quadratic",
           "critical_twinning_angle", "active_passive_angle", "metric_from_stretches"]


def _metric2(a, name):
    m = np.asarray(a, dtype=np.float64)
    if m.shape != (2, 2) or not np.all(np.isfinite(m)):
        raise ValueError(f"{name}: expected a finite 2x2 metric, got {np.shape(a)}")
    if abs(m[0, 1] - m[1, 0]) > 1e-10 * (1 + np.abs(m).max()):
        raise ValueError(f"{name} = {m.tolist()}: a metric must be symmetric")
    m = 0.5 * (m + m.T)
    if np.linalg.eigvalsh(m)[0] <= 0:
        raise ValueError(f"{name} = {m.tolist()}: a metric must be positive definite")
    return m


def metric_from_stretches(lambda_par: float, lambda_perp: float, angle: float) -> np.ndarray:
    """``lambda_par^2 n n + lambda_perp^2 n_perp n_perp`` for ``n = (cos angle, sin angle)``."""
    n = np.array([math.cos(angle), math.sin(angle)])
    m = np.array([-n[1], n[0]])
    return lambda_par ** 2 * np.outer(n, n) + lambda_perp ** 2 * np.outer(m, m)


def compatible_directions(a1, a2, rtol: float = 1e-10) -> np.ndarray:
    """Unit tangents ``t`` with ``t . a1 t = t . a2 t`` (eq. 2.3): a ``(k, 2)`` array, ``k`` in {0, 1, 2}.

    ``t`` and ``-t`` are one line; each row is normalised with a non-negative first component
    (or ``(0, 1)``).  **Identical metrics** (case 4: every direction is compatible) also return an empty
    ``(0, 2)`` array: tell them apart with :func:`compatibility` (``.identical``), which is what the
    tracer does.  ``rtol`` is relative to the size of the metrics.
    """
    return compatibility(a1, a2, rtol).directions


#: a line within this angle (radians) of the y axis counts as vertical in :func:`canonical_line`: its sign is
#: then that of its y component, so that round-off in the last bits of a vertical direction (1e-17 either
#: side of zero) cannot flip the orientation of a traced interface (it did: twisting_cone's circle was traced
#: clockwise after a one-ulp change of alpha, anticlockwise before)
VERTICAL_TOL = 1e-9


def canonical_line(t):
    """``t`` or ``-t`` (one line), whichever has a positive first component, or, for a line within
    :data:`VERTICAL_TOL` of the y axis, a positive second component; no normalisation."""
    x, y = float(t[0]), float(t[1])
    if abs(x) <= VERTICAL_TOL * abs(y):
        return -t if y < 0 else t
    return -t if x < 0 else t


def _unit_line(t):
    return canonical_line(t / np.linalg.norm(t))


@dataclass(frozen=True)
class Compatibility:
    """Classification of a pair of metrics (section 2.1).

    ``case``: 1 = the stretch range of one region encloses the other's (always two directions),
    2 = partially overlapping ranges (two, one or none, depending on the angle ``xi`` between the
    principal axes), 3 = disjoint ranges (none), 4 = identical metrics (every direction).
    ``directions``: ``(k, 2)`` compatible unit tangents.  ``critical_xi``: for case 2, the angle between
    the two regions' ``lambda_par`` axes (radians, in [0, pi/2]) at which the two directions merge into
    one; below it there are none.  ``stretches``: ((l_par1, l_perp1), (l_par2, l_perp2)) with
    ``l_par <= l_perp`` in each region, ``xi``: the angle between their ``l_par`` axes.
    """

    case: int
    directions: np.ndarray
    identical: bool
    stretches: tuple
    xi: float
    critical_xi: Optional[float] = None


def _principal(a):
    w, v = np.linalg.eigh(a)
    return math.sqrt(w[0]), math.sqrt(w[1]), v[:, 0]


def compatibility(a1, a2, rtol: float = 1e-10) -> Compatibility:
    """Compatible directions of two metrics and the case of section 2.1 they fall in."""
    a1 = _metric2(a1, "a1")
    a2 = _metric2(a2, "a2")
    scale = max(np.abs(a1).max(), np.abs(a2).max())
    d = a1 - a2
    lp1, lq1, n1 = _principal(a1)
    lp2, lq2, n2 = _principal(a2)
    xi = math.acos(min(1.0, abs(float(n1 @ n2))))
    stretches = ((lp1, lq1), (lp2, lq2))
    if np.abs(d).max() <= rtol * scale:
        return Compatibility(4, np.zeros((0, 2)), True, stretches, xi)

    # directions: t . d t = 0 in the eigenbasis of d
    w, v = np.linalg.eigh(d)
    tol = rtol * scale
    if abs(w[0]) <= tol or abs(w[1]) <= tol:
        k = 0 if abs(w[0]) <= tol else 1
        dirs = [_unit_line(v[:, k])]
    elif w[0] * w[1] < 0:
        r = math.sqrt(-w[0] / w[1])
        dirs = [_unit_line(v[:, 0] + r * v[:, 1]), _unit_line(v[:, 0] - r * v[:, 1])]
    else:
        dirs = []
    dirs = np.array(dirs).reshape(-1, 2)

    # the case, with the ordering of section 2.1: region "2" has the lower lambda_par
    (p1, q1), (p2, q2) = stretches
    if p2 > p1:
        (p1, q1), (p2, q2) = (p2, q2), (p1, q1)
    eps = rtol * math.sqrt(scale)
    if q2 >= q1 - eps:
        case = 1
    elif q2 >= p1 - eps:
        case = 2
    else:
        case = 3
    crit = critical_twinning_angle(p1, q1, p2, q2) if case == 2 else None
    return Compatibility(case, dirs, False, stretches, xi, crit)


def twinning_quadratic(lpar1, lperp1, lpar2, lperp2, xi):
    """Coefficients ``(a, b, c)`` of eq. 2.5: ``a tan^2(theta) + b tan(theta) + c = 0``, theta measured from
    ``n1`` to ``t`` and ``xi`` from ``n1`` to ``n2`` (radians)."""
    dd = lpar2 ** 2 - lperp2 ** 2
    a = lperp1 ** 2 - lperp2 ** 2 - dd * math.sin(xi) ** 2
    b = -2.0 * dd * math.sin(xi) * math.cos(xi)
    c = lpar1 ** 2 - lperp2 ** 2 - dd * math.cos(xi) ** 2
    return a, b, c


def critical_twinning_angle(lpar1, lperp1, lpar2, lperp2) -> Optional[float]:
    """Case 2: the angle ``xi`` in [0, pi/2] between the ``lambda_par`` axes at which ``b^2 - 4ac = 0``
    (eq. 2.5): one compatible direction.  ``None`` when the discriminant does not change sign."""
    def disc(x):
        a, b, c = twinning_quadratic(lpar1, lperp1, lpar2, lperp2, x)
        return b * b - 4 * a * c
    lo, hi = 0.0, math.pi / 2
    flo, fhi = disc(lo), disc(hi)
    if flo * fhi > 0:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = disc(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


def active_passive_angle(lambda_par: float, lambda_perp: float) -> float:
    """Angle between the director and an active/passive interface (eq. 2.10), radians:
    ``tan(theta) = sqrt((1 - lambda_par^2) / (lambda_perp^2 - 1))``; needs the stretches to span 1."""
    if not (min(lambda_par, lambda_perp) < 1.0 < max(lambda_par, lambda_perp)):
        raise ValueError(f"lambda_par = {lambda_par!r}, lambda_perp = {lambda_perp!r}: an active/passive "
                         "interface needs one stretch below 1 and the other above 1")
    return math.atan(math.sqrt((1.0 - lambda_par ** 2) / (lambda_perp ** 2 - 1.0)))
