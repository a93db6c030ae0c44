"""Geodesic curvature of actuated curves and Gaussian curvature concentrated on creases
(paper section 4, eq. 4.1-4.10), computed entirely in the reference state.

Conventions
-----------
* Curves are ``(N, 2)`` polylines of reference points **ordered along the curve**; ``l`` is reference
  arc length (length unit of the points), measured from the first point.  A polyline whose last point
  repeats the first is treated as closed (periodic spline).
* Tangents and curvatures come from an interpolating quintic spline through the points (chord-length
  parameter, then the exact arc length of the spline by Gauss-Legendre quadrature); see
  :func:`curve_frame`.
* Orientation of the actuated surface: the push-forward of the reference orientation, i.e. surface
  normal ``nu = d_x y x d_y y / |...|`` for an actuated map ``y(x)``.  Geodesic curvature
  ``kappa_g = (d^2 y / ds^2) . (nu x T)`` (``s`` actuated arc length, ``T = dy/ds``) is **positive when the
  curve turns left** seen from ``+nu``, exactly as a reference curve turning anticlockwise has positive
  curvature.  Units: 1 / (actuated length).
* Crease side convention: **pattern1 occupies the region to the LEFT of the interface traversed in its
  point order** (``t_perp = R(pi/2) t`` points into pattern 1), pattern 2 the region to the right.  Then
  Gauss-Bonnet on a thin patch straddling the crease (eq. 4.2-4.3) gives
  ``Omega = int (kappa_g1 - kappa_g2) dl_A``, where ``kappa_gi`` is the geodesic curvature of the crease
  traversed in the same (point-order) sense, computed in region ``i``.  ``dOmega/dl`` (this module
  returns it **per unit reference length**, ``= (kappa_g1 - kappa_g2) sqrt(t.a t)``; units 1/length) is
  invariant under reversing the point order *together with* swapping the patterns.

Formulas (rederived; see the notes on the paper's signs)
--------------------------------------------------------
eq. 4.4 (Liouville): with ``t = cos(phi) n + sin(phi) n_perp``, ``t_perp = R(pi/2) t``,

    kappa_g = l_par l_perp / (t.a t)^{3/2} dphi/dl
              + [ (l_par / l_perp) b.t_perp - (l_perp / l_par) s.t_perp ] / sqrt(t.a t),

``b``, ``s`` the bend and splay vectors (eq. 4.6).  ``dphi/dl = k - t.grad(psi)`` with ``k`` the reference
curvature of the curve and ``psi`` the absolute director angle.  (Derived from the a-orthonormal frame
``E1 = n / l_par``, ``E2 = n_perp / l_perp`` with connection form ``omega = (n.grad psi) / l_perp theta1 +
(n_perp.grad psi) / l_par theta2``; sign conventions checked against an independent Christoffel-symbol
computation in the tests.)

eq. 4.5 (twinning) / 4.7 (continuous), per unit reference length, with pattern 1 on the left:

    dOmega/dl = l_par l_perp / (t.a1 t) xi'(l) + (l_par / l_perp) Delta b_perp - (l_perp / l_par) Delta s_perp,

    xi = angle from n1 to n2 (anticlockwise) = phi1 - phi2,  xi' = t.(grad psi2 - grad psi1),
    Delta b_perp = (b1 - b2).t_perp,  Delta s_perp = (s1 - s2).t_perp.

The paper prints eq. 4.5 with ``-xi'``; with its own definition ``phi = xi / 2`` used for eq. 4.9 (``phi``
the angle from ``n1`` to ``t``) the sign must be ``+``, and eq. 4.9 itself is consistent with ``+`` (the
paper's ``-xi'`` holds only if ``xi`` is the angle from ``n2`` to ``n1``).  On a continuous-metric interface
(``n1 = +-n2`` all along) ``xi' = 0`` and the first term is dropped (eq. 4.7).

Active/passive interfaces (section 2.2.3, eq. 2.10: ``|U t| = 1``, the passive side keeps ``U = I``), per
unit reference length, with pattern 1 on the left (either side may be the passive one):

    dOmega/dl = (kappa_g1 - kappa_g2) sqrt(t.a t),     sqrt(t.a t) = |U t| = 1 on a compatible curve,

the active side's ``kappa_g`` by eq. 4.4, the passive side's the plane curvature ``k`` of the reference
curve (its metric is the reference one, so its geodesic curvature is the plane curvature and its
actuated length is the reference length).  This is eq. 4.3 with nothing else assumed; the paper gives
no closed form for it.  Checked in the tests against the Christoffel-symbol route and the angle
deficits of a triangulation.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from scipy.interpolate import make_interp_spline

from morphsim.theory.patterns import LCE, Passive, Pattern
from morphsim.base.checks import as_points, check_positive

__all__ = ["geodesic_curvature", "crease_gc", "total_gc", "interface_kind", "spiral_twinning_gc_example",
           "spiral_continuous_gc_example", "curve_frame"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


# ----------------------------------------------------------------------------------------------
# curve geometry
# ----------------------------------------------------------------------------------------------
def _curve_points(curve, name):
    p = as_points(getattr(curve, "points", curve), name)
    if len(p) < 3:
        raise ValueError(f"{name}: {len(p)} point(s); allowed: an ordered polyline of at least 3 points")
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if np.any(seg == 0):
        i = int(np.argmax(seg == 0))
        raise ValueError(f"{name}: points {i} and {i + 1} coincide ({p[i].tolist()}); allowed: distinct "
                         "consecutive points")
    return p


def curve_frame(curve_points):
    """Reference arc length, unit tangent and signed curvature at each point of an ordered polyline.

    Returns ``(l, t, k)``: ``l`` ``(N,)`` (from 0), ``t`` ``(N, 2)``, ``k`` ``(N,)`` (1/length, positive
    when turning anticlockwise).  An interpolating spline is fitted in the chord-length parameter
    (quintic, so the curvature error is O(h^4); a cubic one would be O(h^2); degree 3 or 2 when there
    are fewer than 6 points), periodic when the last point repeats the first; ``l`` is the spline's
    exact arc length (8-point Gauss-Legendre per interval).
    """
    p = _curve_points(curve_points, "curve_points")
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    closed = np.linalg.norm(p[-1] - p[0]) <= 1e-12 * max(1.0, s[-1])
    if closed and len(p) < 4:
        raise ValueError("curve_points: a closed polyline needs at least 4 points (3 distinct)")
    if closed:
        p = p.copy()
        p[-1] = p[0]
    n_int = len(p) - 1 if closed else len(p)
    deg = 5 if n_int >= 6 else (3 if n_int >= 4 else 2)
    sp = make_interp_spline(s, p, k=deg, bc_type="periodic" if closed else None, axis=0)
    d1 = sp(s, 1)
    d2 = sp(s, 2)
    speed = np.linalg.norm(d1, axis=1)
    t = d1 / speed[:, None]
    k = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed ** 3
    # exact arc length of the spline
    a, b = s[:-1], s[1:]
    xm = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _GL_X[None, :]
    v = np.linalg.norm(sp(xm.ravel(), 1), axis=1).reshape(xm.shape)
    dl = 0.5 * (b - a) * (v @ _GL_W)
    l = np.concatenate([[0.0], np.cumsum(dl)])
    return l, t, k


def _material(material):
    if not isinstance(material, LCE):
        raise ValueError(f"material = {material!r}: expected a morphsim.LCE (eq. 4.4-4.10 are for LCE sheets "
                         "with one pair of actuation stretches)")
    return material.lambda_par, material.lambda_perp


def _pattern(pattern, name, passive: bool = False):
    if not isinstance(pattern, Pattern) or (isinstance(pattern, Passive) and not passive):
        raise ValueError(f"{name} = {pattern!r}: expected a director pattern (Circle, Radial, LogSpiral, "
                         "Axisymmetric, Uniform)" + (" or Passive" if passive else ""))
    return pattern


def _pair(pattern1, pattern2):
    """Both patterns checked; at most one of them :class:`Passive`."""
    _pattern(pattern1, "pattern1", passive=True)
    _pattern(pattern2, "pattern2", passive=True)
    if isinstance(pattern1, Passive) and isinstance(pattern2, Passive):
        raise ValueError(f"pattern1 = {pattern1!r}, pattern2 = {pattern2!r}: two passive regions; allowed: at "
                         "least one director pattern")
    return isinstance(pattern1, Passive) or isinstance(pattern2, Passive)


def _local(pattern, p, t):
    """Director angle terms at the points: n, n_perp, grad psi, bend and splay along t_perp."""
    psi = pattern.angle(p)
    n = np.stack([np.cos(psi), np.sin(psi)], 1)
    m = np.stack([-np.sin(psi), np.cos(psi)], 1)
    g = pattern.angle_gradient(p)
    tp = np.stack([-t[:, 1], t[:, 0]], 1)
    bend_tp = np.sum(n * g, 1) * np.sum(m * tp, 1)        # b . t_perp, b = (n.grad psi) n_perp
    splay_tp = np.sum(m * g, 1) * np.sum(n * tp, 1)       # s . t_perp, s = (n_perp.grad psi) n
    return n, m, g, bend_tp, splay_tp


def _tat(lp, lq, n, m, t):
    return lp ** 2 * np.sum(n * t, 1) ** 2 + lq ** 2 * np.sum(m * t, 1) ** 2


# ----------------------------------------------------------------------------------------------
# geodesic curvature (eq. 4.4)
# ----------------------------------------------------------------------------------------------
def geodesic_curvature(pattern, material, curve_points):
    """Actuated geodesic curvature of a reference curve by Liouville's formula (eq. 4.4).

    Parameters
    ----------
    pattern : a director pattern (any, with ``angle``/``angle_gradient``; singular points give NaN), or
        :class:`~morphsim.Passive` (``U = I``: the plane curvature of the reference curve).
    material : :class:`~morphsim.LCE`.
    curve_points : ``(N, 2)`` ordered polyline (or an object with ``.points``), ``N >= 3``.

    Returns ``(l, kappa_g)``: reference arc length at the points and the geodesic curvature in the
    actuated surface (1 / actuated length), positive when the curve, traversed in point order, turns
    left w.r.t. the push-forward orientation (normal ``nu = d_x y x d_y y``).
    """
    _pattern(pattern, "pattern", passive=True)
    lp, lq = _material(material)
    p = _curve_points(curve_points, "curve_points")
    l, t, k = curve_frame(p)
    kg, _ = _kg_stretch(pattern, lp, lq, p, t, k)
    return l, kg


def _kg_stretch(pattern, lp, lq, p, t, k):
    """Geodesic curvature (eq. 4.4, 1 / actuated length) and actuated stretch ``sqrt(t.a t)`` of the curve
    in the region of ``pattern``; a :class:`Passive` region: the plane curvature ``k`` and stretch 1."""
    if isinstance(pattern, Passive):
        return k, np.ones_like(k)
    n, m, g, btp, stp = _local(pattern, p, t)
    tat = _tat(lp, lq, n, m, t)
    dphi = k - np.sum(t * g, 1)
    kg = lp * lq / tat ** 1.5 * dphi + ((lp / lq) * btp - (lq / lp) * stp) / np.sqrt(tat)
    return kg, np.sqrt(tat)


# ----------------------------------------------------------------------------------------------
# crease Gaussian curvature (eq. 4.5, 4.7)
# ----------------------------------------------------------------------------------------------
def interface_kind(pattern1, pattern2, material, interface, tol: float = 1e-4) -> str:
    """``"continuous"`` if ``n1 = +-n2`` along the whole interface (``max |n1 x n2| <= tol``),
    ``"twinning"`` if ``| |n1.t| - |n2.t| | <= tol`` everywhere (eq. 2.8); with a :class:`~morphsim.Passive`
    region on one side ``"active_passive"`` if ``| |U t| - 1 | <= tol`` everywhere (eq. 2.10); ValueError
    otherwise."""
    _pair(pattern1, pattern2)
    lp, lq = _material(material)
    p = _curve_points(interface, "interface")
    _, t, _ = curve_frame(p)
    return _kind(pattern1, pattern2, p, t, tol, lp, lq)


def _kind(pattern1, pattern2, p, t, tol, lp, lq):
    if isinstance(pattern1, Passive) or isinstance(pattern2, Passive):
        return _kind_active_passive(pattern2 if isinstance(pattern1, Passive) else pattern1, p, t, tol, lp, lq)
    n1 = pattern1.director(p)
    n2 = pattern2.director(p)
    cross = _finite(np.abs(n1[:, 0] * n2[:, 1] - n1[:, 1] * n2[:, 0]))
    if cross.max() <= tol:
        return "continuous"
    twin = np.abs(np.abs(np.sum(n1 * t, 1)) - np.abs(np.sum(n2 * t, 1)))
    if twin.max() <= tol:
        return "twinning"
    i = int(np.argmax(twin))
    _incompatible(p, i, f"| |n1.t| - |n2.t| | = {twin[i]:.3g} and |n1 x n2| = {cross[i]:.3g} exceed tol = {tol:g}",
                  "a twinning interface (|n1.t| = |n2.t|) or a continuous-metric one (n1 = +-n2)")


def _kind_active_passive(active, p, t, tol, lp, lq):
    n = active.director(p)
    stretch = _finite(np.sqrt(_tat(lp, lq, n, np.stack([-n[:, 1], n[:, 0]], 1), t)))
    dev = np.abs(stretch - 1.0)
    if dev.max() <= tol:
        return "active_passive"
    i = int(np.argmax(dev))
    _incompatible(p, i, f"the active stretch |U t| = {stretch[i]:.6g} differs from 1 by more than tol = {tol:g}",
                  "an active/passive interface (|U t| = 1, eq. 2.10)")


def _finite(values):
    if not np.all(np.isfinite(values)):
        raise ValueError("interface: passes through a pattern centre (director undefined); allowed: curves "
                         "avoiding the singular points")
    return values


def _incompatible(p, i, what, allowed):
    raise ValueError(f"interface: not metric-compatible: at point {i} ({p[i].tolist()}) {what}; allowed: {allowed}, "
                     "sampled finely enough for the spline tangent")


def crease_gc(pattern1, pattern2, material, interface, kind: Optional[str] = None, tol: float = 1e-4):
    """Gaussian curvature concentrated on a metric-compatible interface, per unit reference length
    (eq. 4.5 twinning / eq. 4.7 continuous metric, sign of the ``xi'`` term corrected; eq. 4.3 on an
    active/passive interface; see the module doc).

    Parameters
    ----------
    pattern1, pattern2 : director patterns, or one of them :class:`~morphsim.Passive`; **pattern1 is the
        region on the left** of the interface traversed in its point order, pattern2 the region on the right.
    material : :class:`~morphsim.LCE` shared by both regions (a Passive region keeps ``U = I``).
    interface : ``(N, 2)`` ordered polyline or an object with ``.points`` (``N >= 3``), interpolated by a
        spline for the tangents (:func:`curve_frame`).
    kind : ``None`` (detect: ``"continuous"`` if ``n1 = +-n2`` within ``tol`` along the whole curve, else
        ``"twinning"`` if ``| |n1.t| - |n2.t| | <= tol``; ValueError if neither), or force one.  With a
        :class:`~morphsim.Passive` pattern on one side the kind is ``"active_passive"`` (detected: ValueError
        unless ``| |U t| - 1 | <= tol`` along the curve, eq. 2.10; forced: no check), see the module doc.

    Returns ``(l, dOmega_dl)``: reference arc length at the points and ``dOmega/dl`` (1/length), so
    that ``total_gc(l, dOmega_dl)`` is the total Gaussian curvature (radians) on that stretch of crease.
    """
    passive = _pair(pattern1, pattern2)
    lp, lq = _material(material)
    p = _curve_points(interface, "interface")
    check_positive("tol", tol)
    l, t, k = curve_frame(p)
    detected = _kind(pattern1, pattern2, p, t, tol, lp, lq) if kind is None else kind
    allowed = ("active_passive",) if passive else ("twinning", "continuous")
    if detected not in allowed:
        raise ValueError(f"kind = {kind!r}: expected None or " + " or ".join(repr(a) for a in allowed)
                         + (" (a Passive pattern on one side)" if passive else ""))
    if passive:
        kg1, st1 = _kg_stretch(pattern1, lp, lq, p, t, k)
        kg2, st2 = _kg_stretch(pattern2, lp, lq, p, t, k)
        stretch = st2 if isinstance(pattern1, Passive) else st1     # the active side's |U t| (1 if compatible)
        return l, (kg1 - kg2) * stretch
    n1, m1, g1, b1, s1 = _local(pattern1, p, t)
    _, _, g2, b2, s2 = _local(pattern2, p, t)
    out = (lp / lq) * (b1 - b2) - (lq / lp) * (s1 - s2)
    if detected == "twinning":
        xi_prime = np.sum(t * (g2 - g1), 1)
        out = out + lp * lq / _tat(lp, lq, n1, m1, t) * xi_prime
    return l, out


def total_gc(l, dOmega_dl) -> float:
    """Total concentrated Gaussian curvature (radians): trapezoid rule of ``dOmega_dl`` over ``l``."""
    l = np.asarray(l, float)
    f = np.asarray(dOmega_dl, float)
    if l.shape != f.shape or l.ndim != 1 or len(l) < 2:
        raise ValueError(f"l, dOmega_dl: expected two 1-D arrays of equal length >= 2, got shapes {l.shape}, "
                         f"{f.shape}")
    return float(np.trapezoid(f, l) if hasattr(np, "trapezoid") else np.trapz(f, l))


# ----------------------------------------------------------------------------------------------
# closed forms of section 4.3
# ----------------------------------------------------------------------------------------------
def spiral_twinning_gc_example(l, alpha, c, material):
    """Eq. 4.9: ``dOmega/dl`` on the twinning interface ``x = 0`` between log spirals.

    Configuration (the paper's "standard configuration", centres at ``(+-c, 0)``): the pattern centred at
    ``(-c, 0)`` with angle ``alpha`` occupies ``x < 0`` (pattern 1, on the left of the upward traversal),
    the one centred at ``(+c, 0)`` with angle ``-alpha`` occupies ``x > 0``; ``l = y``.  With
    ``phi = pi/2 - alpha - arctan(l / c)``,

    ``dOmega/dl = -l_par l_perp / (l_perp^2 sin^2 phi + l_par^2 cos^2 phi) 2c / (c^2 + l^2)
                 + 2 [(l_par/l_perp) sin(alpha) cos(phi) + (l_perp/l_par) cos(alpha) sin(phi)] / sqrt(c^2 + l^2)``.

    Valid for any ``alpha`` (the paper takes the flat spiral, whose correct value is
    :func:`morphsim.flat_spiral_alpha`, not ``arctan(1/sqrt(l_par l_perp))``).  Units 1/length.
    """
    lp, lq = _material(material)
    c = check_positive("c", c)
    l = np.asarray(l, float)
    phi = math.pi / 2 - alpha - np.arctan(l / c)
    R = np.sqrt(c ** 2 + l ** 2)
    return (-lp * lq / (lq ** 2 * np.sin(phi) ** 2 + lp ** 2 * np.cos(phi) ** 2) * 2 * c / R ** 2
            + 2 * ((lp / lq) * math.sin(alpha) * np.cos(phi) + (lq / lp) * math.cos(alpha) * np.sin(phi)) / R)


def spiral_continuous_gc_example(l, alpha, c, material):
    """Eq. 4.10: ``dOmega/dl = (l_par/l_perp - l_perp/l_par) c sin(2 alpha) / (c^2 - l^2)`` on the
    continuous-metric interface ``y = 0`` between two identical spirals (angle ``alpha``) centred at
    ``(+-c, 0)``; ``l = x``.

    The printed sign holds when the spiral centred at ``(-c, 0)`` occupies ``y > 0`` (pattern 1, on the
    left of the traversal towards ``+x``) and the one centred at ``(+c, 0)`` occupies ``y < 0``; with the
    regions swapped the sign flips (the paper does not say which; derived and checked in the tests).
    Diverges at the centres ``l = +-c``.  Units 1/length.
    """
    lp, lq = _material(material)
    c = check_positive("c", c)
    l = np.asarray(l, float)
    with np.errstate(divide="ignore"):
        return (lp / lq - lq / lp) * c * math.sin(2 * alpha) / (c ** 2 - l ** 2)
