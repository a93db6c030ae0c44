"""Metric-compatible interfaces between two patterns (paper sections 2.2 and 3, eq. 2.3-2.10, 3.1-3.4).

An interface is a reference curve ``x(l)`` (``l`` reference arc length) whose unit tangent is, at every
point, a direction along which both regions give the same actuated length, ``t.a1 t = t.a2 t``
(eq. 2.3).  :func:`trace_interface` integrates eq. 2.9, ``x'(l) = t(x)``, for any pair of patterns and
materials; the rest of the module gives the closed forms of section 3 for axisymmetric patterns, each
checked against the general tracer in ``tests/test_interface.py``.

Conventions
-----------
* Points are ``(N, 2)`` arrays in the reference plane, lengths in the scene's unit, angles in radians.
* ``psi_i = pattern_i.angle(x)`` is the absolute director angle; for axisymmetric patterns
  ``psi = theta + alpha(r)`` about the pattern's own centre, i.e. ``n = cos(alpha) e_r + sin(alpha) e_theta``.
* "Pattern 1" is the first pattern argument.  In the closed forms its centre is ``(c, 0)`` and pattern 2's
  is ``(-c, 0)`` (as in the text of section 3.1).

Families of interfaces
----------------------
The family is chosen at the start point; after that the curve follows the compatible direction
continuously (see "Continuity of the direction" below), so a family names a whole curve.

==========================================  ===================  ==============================================
pair (material of pattern 1 / pattern 2)     family               tangent line at x
==========================================  ===================  ==============================================
LCE / LCE, equal stretches (sec. 2.2.2)      ``"bisector"``       ``n1 + n2``, angle ``(psi1 + psi2) / 2``
                                             ``"orthogonal"``     ``n1 - n2``, angle ``(psi1 + psi2) / 2 + pi/2``
                                             ``"continuous"``     the line ``n1 = +-n2``: zero set of
                                                                  ``f = sin(psi1 - psi2)``, ``t`` perp. grad f
Gel / Gel (sec. 2.2.1), Gel / passive        ``"continuous"``     the line ``lambda1 = lambda2``: zero set of
                                                                  ``f = ln lambda1 - ln lambda2``
LCE / passive (sec. 2.2.3)                   ``"plus"``           director of the active side rotated by
                                                                  ``+theta_c`` (anticlockwise), eq. 2.10
                                             ``"minus"``          rotated by ``-theta_c``
any other pair (LCEs of different            ``"first"``          the two roots of eq. 2.3 (``compat``), at
stretches: case 1 or 2; Gel / LCE)           ``"second"``         the start ordered by their angle in [0, pi)
                                                                  anticlockwise from the reference director
                                                                  (pattern 1's if it is an LCE, else pattern
                                                                  2's): "first" is the smaller
==========================================  ===================  ==============================================

**Bisector / orthogonal labels.**  ``n1 + n2`` is formed with each director taken with the sign its pattern
gives it (``pattern.director``, i.e. the ``alpha`` convention above), *not* after flipping ``n2`` to make
``n1.n2 >= 0``.  Written with the half-angle identities ``n1 + n2 = 2 cos(D/2) (cos m, sin m)`` and
``n1 - n2 = 2 sin(D/2) (-sin m, cos m)`` (``m = (psi1 + psi2)/2``, ``D = psi1 - psi2``), the two lines are the
smooth fields ``m`` and ``m + pi/2``: they stay defined where ``n1 = +-n2`` (there every direction is
compatible), so the families cross continuous-metric lines without a break.  With these labels, for two
concentric-circle patterns the bisector curves are the **ellipses** and the orthogonal curves the
**hyperbolae** with foci at the centres, everywhere (checked in the tests), and the labels agree with
eq. 3.1 / 3.3 (``t1`` bisects ``n1, n2``) and eq. 3.4 ("bisects ``-n1`` and ``n2``").  The acute-angle rule
``n1.n2 >= 0`` cannot label whole curves: it swaps the two families across the curves where ``n1`` is
perpendicular to ``n2`` (for two circles: the circle ``|x| = c`` through both centres, inside which the
acute bisector is the hyperbola).

Continuity of the direction
---------------------------
A compatible direction is a *line* (``t`` and ``-t``), and where two families exist the tracer must not
jump from one to the other.  ``solve_ivp`` needs a right-hand side that depends on ``x`` only, so the curve
is integrated in **short segments**: within a segment the reference direction ``d`` (the tangent at the
segment's start) is frozen, and the velocity is the candidate line nearest to ``d`` (largest ``|t.d|``),
oriented so that ``t.d > 0``.  That is a smooth function of ``x`` as long as the tangent turns by less than
half the angle between the two candidate lines within a segment, which the segment length guarantees: it
is at most ``0.25 / kappa`` (``kappa`` the turning rate of the tangent, estimated at the segment start; scaled
down by the angle between the two lines when they approach each other), at most half the distance to the
nearest pattern centre, and at most ``SEGMENT_MAX`` x the length scale; a segment whose end tangent turned by
more than 1 rad is redone four times shorter.  Each segment's dense output is kept (:meth:`Interface.at`).
Compared with carrying the reference direction as extra ODE state, this keeps the ODE two-dimensional
and exact (no relaxation term) and the selection rule is explicit.

Stop reasons: ``"boundary"`` (``domain.level(x) = 0``, located by the event root finder, so the end point is
on the boundary to round-off), ``"closed"`` (the curve comes back through the start after having gone
away; the last point is then set exactly to the first), ``"lost"`` (compatibility lost: the two directions
merge, the level-set gradient of a continuous line vanishes, or the curve reaches ``CENTRE_CUTOFF`` x the
length scale of a pattern centre, where the director is singular) and ``"max_length"``.

Corrections to the paper (section 3, derivations in the function docstrings; checked in the tests)
-------------------------------------------------------------------------------------------------
* Focal distances: with ``(x, y) = c (cosh u cos v, sinh u sin v)`` and ``c1 = (c, 0)``,
  ``r1 = |x - c1| = c (cosh u - cos v)`` and ``r2 = c (cosh u + cos v)``; the paper prints them swapped.
* Eq. 3.1, orthogonal family: ``dv/du = -cot((alpha1 + alpha2)/2)`` (the paper has ``+cot``; the two
  families must be orthogonal and the map is conformal, so the slopes multiply to -1).  Eq. 3.4 as printed
  is consistent with ``-cot``.  The bisector family ``dv/du = tan((alpha1 + alpha2)/2)`` and eq. 3.3 are right.
* Eq. 3.2 with ``c1 = (c, 0)``: ``(sinh^2 u - sin^2 v) sin(alpha1 - alpha2) + 2 sinh u sin v cos(alpha1 - alpha2)
  = 0``; the paper's sign of the first term corresponds to pattern 1 at ``(-c, 0)`` (its swapped ``r1, r2``).
* The circle of continuous metric for two log-spirals (sec. 3.3): radius ``c / |sin(alpha1 - alpha2)|`` as in
  the paper; centre ``(0, -c cot(alpha1 - alpha2))``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional, Tuple

import numpy as np

from morphsim.theory.compat import active_passive_angle, canonical_line, compatibility, metric_from_stretches
from morphsim.theory.patterns import LCE, Gel, LogSpiral, Passive, PassiveMaterial, Pattern, Uniform
from morphsim.base.checks import as_points, check_positive

__all__ = [
    "Interface", "trace_interface", "allowed_families", "interface_net",
    "elliptic_coordinates", "cartesian_from_elliptic", "focal_distances",
    "axisymmetric_twinning_ode", "continuous_condition", "log_spiral_twinning",
    "log_spiral_continuous_circle", "concentric_twinning",
]

REASONS = ("boundary", "closed", "lost", "max_length")
DIRECTIONS = ("both", "forward", "backward")

#: sampling of the dense output, per unit of the length scale (0.005 for a unit disc)
SPACING = 0.005
#: longest integration segment, per unit of the length scale
SEGMENT_MAX = 0.5
#: the tracer stops ("lost") at this distance from a pattern centre, per unit of the length scale
CENTRE_CUTOFF = 1e-6
#: a "continuous" start must lie this close to the line (per unit of the length scale)
SNAP_DISTANCE = 1e-2
#: a "continuous" line is lost where |grad f| x length scale falls below this
GRADIENT_FLOOR = 1e-6


# ----------------------------------------------------------------------------------------------
# the traced curve
# ----------------------------------------------------------------------------------------------
@dataclass
class Interface:
    """A traced interface.

    ``points``: ``(N, 2)`` reference points ordered along the curve (backward end first), at most
    ``spacing`` apart (dense output of the integrator).  ``s``: ``(N,)`` signed reference arc length from the
    start point (negative on the backward branch), increasing.  ``start_index``: index of the start point.
    ``reason`` / ``start_reason``: why the forward / backward end stopped (``"boundary"``, ``"closed"``,
    ``"lost"``, ``"max_length"``; ``start_reason`` is ``None`` for ``direction="forward"``).  ``length``: total
    reference arc length.  ``closed``: the curve is a loop (then ``points[-1] == points[0]``, so that
    polyline consumers see a closed curve).  With ``direction="backward"`` the points run from the backward
    end to the start (``start_index = N - 1``) and ``reason`` is the backward end's.

    :meth:`at` evaluates the integrator's dense output at any ``s`` in range.  For ``"continuous"`` lines the
    returned points are additionally moved onto the level set (two Newton steps; a boundary end solves
    ``f = 0`` and ``level = 0`` together), so they satisfy ``n1 = +-n2`` (or ``lambda1 = lambda2``) to round-off
    while :meth:`at` is within the integration tolerance of them.
    """

    points: np.ndarray
    reason: str
    start_reason: Optional[str]
    family: str
    length: float
    closed: bool
    s: np.ndarray
    start_index: int
    _pieces: list = field(default_factory=list, repr=False)

    @property
    def start(self) -> np.ndarray:
        return self.points[self.start_index]

    def at(self, s) -> np.ndarray:
        """Points at signed arc lengths ``s`` (``s[0] <= s <= s[-1]``) from the integrator's dense output,
        ``(M, 2)``; accurate to the integration tolerance (not the polyline's chords)."""
        q = np.atleast_1d(np.asarray(s, dtype=np.float64))
        lo, hi = self.s[0], self.s[-1]
        if np.any(q < lo - 1e-12 * (1 + abs(lo))) or np.any(q > hi + 1e-12 * (1 + abs(hi))):
            raise ValueError(f"s: outside the traced range [{lo}, {hi}]")
        out = np.full((len(q), 2), np.nan)
        for s0, s1, sol, sign in self._pieces:
            m = (q >= min(s0, s1) - 1e-13) & (q <= max(s0, s1) + 1e-13) & np.isnan(out[:, 0])
            if np.any(m):
                out[m] = sol(np.clip(sign * q[m], min(sign * s0, sign * s1), max(sign * s0, sign * s1))).T
        return out


# ----------------------------------------------------------------------------------------------
# the pair of patterns and its families
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Side:
    pattern: object
    material: object
    kind: str  # "lce", "gel" or "passive"


def _side(pattern, material, which: int) -> _Side:
    if not isinstance(pattern, Pattern):
        raise ValueError(f"pattern{which} = {pattern!r}: expected a morphsim pattern (Circle, Radial, LogSpiral, "
                         "Axisymmetric, Uniform, Passive)")
    if not isinstance(material, (LCE, Gel, PassiveMaterial)):
        raise ValueError(f"material (side {which}) = {material!r}: expected morphsim.LCE, morphsim.Gel or "
                         "morphsim.PassiveMaterial")
    if isinstance(pattern, Passive) or isinstance(material, PassiveMaterial):
        return _Side(pattern, PassiveMaterial(), "passive")
    return _Side(pattern, material, "gel" if isinstance(material, Gel) else "lce")


def _sides(pattern1, pattern2, material) -> Tuple[_Side, _Side]:
    if isinstance(material, (tuple, list)):
        if len(material) != 2:
            raise ValueError(f"material = {material!r}: expected one material or a pair (material1, material2)")
        m1, m2 = material
    else:
        m1 = m2 = material
    return _side(pattern1, m1, 1), _side(pattern2, m2, 2)


def _pair_kind(s1: _Side, s2: _Side) -> str:
    kinds = {s1.kind, s2.kind}
    if kinds == {"passive"}:
        raise ValueError("material: both sides are passive (U = I on both), so every direction is compatible "
                         "everywhere and there is no interface to trace")
    if kinds == {"lce"}:
        a, b = s1.material, s2.material
        same = math.isclose(a.lambda_par, b.lambda_par, rel_tol=1e-12) and \
            math.isclose(a.lambda_perp, b.lambda_perp, rel_tol=1e-12)
        return "twin" if same else "general"
    if kinds == {"lce", "passive"}:
        return "active_passive"
    if kinds <= {"gel", "passive"}:
        return "gel"
    return "general"


_FAMILIES = {
    "twin": ("bisector", "orthogonal", "continuous"),
    "active_passive": ("plus", "minus"),
    "gel": ("continuous",),
    "general": ("first", "second"),
}
_PAIR_NAMES = {
    "twin": "LCE/LCE with equal stretches",
    "active_passive": "LCE/passive",
    "gel": "gel/gel or gel/passive",
    "general": "a general pair of metrics (different LCE stretches, or gel/LCE)",
}


def allowed_families(pattern1, pattern2, material) -> tuple:
    """The family names :func:`trace_interface` accepts for this pair (see the module's table)."""
    return _FAMILIES[_pair_kind(*_sides(pattern1, pattern2, material))]


# ----------------------------------------------------------------------------------------------
# direction fields: each gives the candidate unit lines at a point (row 0 = the family's own line at
# the start), an optional drift correction and an optional compatibility margin (> 0 while compatible)
# ----------------------------------------------------------------------------------------------
def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _angle_at(pattern, x) -> float:
    """``pattern.angle`` at one point; plain ``math`` for log-spirals and uniform patterns (the tracer's
    hot path: same formula as :meth:`Axisymmetric.angle`, ``atan2 + alpha``)."""
    if isinstance(pattern, LogSpiral):
        cx, cy = pattern.center
        return math.atan2(x[1] - cy, x[0] - cx) + pattern.alpha_const
    if isinstance(pattern, Uniform):
        return float(pattern.theta)
    return float(pattern.angle(x[None])[0])


class _TwinField:
    """LCE/LCE with equal stretches (eq. 2.8): lines at ``m = (psi1 + psi2)/2`` and ``m + pi/2``."""

    margin = None
    polish = None

    def __init__(self, p1, p2, family):
        self.p1, self.p2, self.family = p1, p2, family

    def lines(self, x):
        m = 0.5 * (_angle_at(self.p1, x) + _angle_at(self.p2, x))
        b, o = _unit(m), _unit(m + 0.5 * math.pi)
        return np.array([b, o]) if self.family == "bisector" else np.array([o, b])

    def correction(self, x):
        return None


class _ActivePassiveField:
    """Active/passive (eq. 2.10): the active director rotated by ``sign * theta_c``."""

    margin = None
    polish = None

    def __init__(self, active: _Side, sign: float):
        m = active.material
        try:
            self.theta_c = active_passive_angle(m.lambda_par, m.lambda_perp)
        except ValueError as exc:
            raise ValueError(f"material = {m!r}: no compatible direction with passive material anywhere ({exc})") \
                from None
        self.pattern, self.sign = active.pattern, sign

    def lines(self, x):
        return _unit(_angle_at(self.pattern, x) + self.sign * self.theta_c)[None]

    def correction(self, x):
        return None


def _metric_at(side: _Side, x) -> np.ndarray:
    """``a = U^T U`` (eq. 2.2) at one point; same values as :func:`morphsim.theory.patterns.metric`, fewer layers."""
    if side.kind == "passive":
        return np.eye(2)
    if side.kind == "gel":
        return float(side.material.stretch(x[None])[0]) ** 2 * np.eye(2)
    m = side.material
    return metric_from_stretches(m.lambda_par, m.lambda_perp, _angle_at(side.pattern, x))


class _GeneralField:
    """Any pair of metrics (eq. 2.3): ``t.(a1 - a2) t = 0``.  With ``a1 - a2 = w0 v0 v0 + w1 v1 v1``
    (``w0 < 0 < w1``) the two lines are ``v0 +- sqrt(-w0 / w1) v1``; they merge where ``det(a1 - a2) = 0``."""

    polish = None

    def __init__(self, s1: _Side, s2: _Side, family):
        self.s1, self.s2, self.family = s1, s2, family
        ref = s1 if s1.kind == "lce" else (s2 if s2.kind == "lce" else None)
        self.ref = ref.pattern if ref is not None else None

    def _metrics(self, x):
        return _metric_at(self.s1, x), _metric_at(self.s2, x)

    def lines(self, x):
        a1, a2 = self._metrics(x)
        w, v = np.linalg.eigh(a1 - a2)
        r = math.sqrt(max(-w[0], 0.0) / max(w[1], 1e-300))
        t = np.array([v[:, 0] + r * v[:, 1], v[:, 0] - r * v[:, 1]])
        t /= np.linalg.norm(t, axis=1)[:, None]
        ref = 0.0 if self.ref is None else _angle_at(self.ref, x)
        ang = np.mod(np.arctan2(t[:, 1], t[:, 0]) - ref, math.pi)
        order = np.argsort(ang)
        t = t[order]
        return t if self.family == "first" else t[::-1]

    def margin(self, x):
        a1, a2 = self._metrics(x)
        scale = 0.5 * (np.trace(a1) + np.trace(a2))
        return -float(np.linalg.det(a1 - a2)) / scale ** 2

    def correction(self, x):
        return None


class _ContinuousField:
    """A continuous-metric line: the zero set of ``f`` (``sin(psi1 - psi2)`` for LCE/LCE, ``ln lambda1 -
    ln lambda2`` for gels), tangent ``R(pi/2) grad f / |grad f|``, plus the drift correction
    ``-f grad f / (L |grad f|^2)`` that makes ``f = 0`` attracting (``f' = -f / L``, zero on the line)."""

    def __init__(self, s1: _Side, s2: _Side, L: float):
        self.s1, self.s2, self.L = s1, s2, L
        self.lce = s1.kind == "lce"
        self._last = (None, None)                       # one-entry cache: the RHS asks twice per point

    def _log_stretch(self, side, p):
        if side.kind == "passive":
            return np.zeros(len(p))
        return np.log(side.material.stretch(p))

    def f_grad(self, x) -> Tuple[float, np.ndarray]:
        key = (float(x[0]), float(x[1]))
        if key != self._last[0]:
            self._last = (key, self._f_grad(x))
        return self._last[1]

    def _f_grad(self, x) -> Tuple[float, np.ndarray]:
        f, g = self.f_grad_many(np.asarray(x, dtype=np.float64)[None])
        return float(f[0]), g[0]

    def f_grad_many(self, p) -> Tuple[np.ndarray, np.ndarray]:
        """``f`` ``(N,)`` and ``grad f`` ``(N, 2)`` at points ``(N, 2)``: analytic for LCE/LCE (``angle_gradient``),
        central differences (step ``1e-6 L``) of ``ln lambda`` for gels."""
        if self.lce:
            d = self.s1.pattern.angle(p) - self.s2.pattern.angle(p)
            g = self.s1.pattern.angle_gradient(p) - self.s2.pattern.angle_gradient(p)
            return np.sin(d), np.cos(d)[:, None] * g
        h = 1e-6 * self.L
        offs = np.array([[0.0, 0.0], [h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]])
        q = (p[:, None, :] + offs[None]).reshape(-1, 2)
        f = (self._log_stretch(self.s1, q) - self._log_stretch(self.s2, q)).reshape(len(p), 5)
        return f[:, 0], np.stack([f[:, 1] - f[:, 2], f[:, 3] - f[:, 4]], axis=-1) / (2 * h)

    def lines(self, x):
        _, g = self.f_grad(x)
        n = np.linalg.norm(g)
        if not np.isfinite(n) or n == 0.0:
            return np.array([[1.0, 0.0]])
        return np.array([[-g[1], g[0]]]) / n

    def correction(self, x):
        f, g = self.f_grad(x)
        gg = float(g @ g)
        if not np.isfinite(gg) or gg == 0.0:
            return None
        return -f * g / (self.L * gg)

    def margin(self, x):
        _, g = self.f_grad(x)
        n = np.linalg.norm(g)
        return float(n) * self.L - GRADIENT_FLOOR if np.isfinite(n) else -1.0

    def project(self, x0, rtol):
        """Newton steps ``x <- x - f grad f / |grad f|^2`` onto ``f = 0``."""
        x = np.array(x0, dtype=np.float64)
        for _ in range(60):
            f, g = self.f_grad(x)
            gg = float(g @ g)
            if not np.isfinite(gg) or gg * self.L ** 2 < GRADIENT_FLOOR ** 2:
                return None
            step = f * g / gg
            x = x - step
            if np.linalg.norm(step) <= 1e-14 * self.L:
                break
        f, g = self.f_grad(x)
        if not abs(f) <= (1e-2 * rtol + 1e-14) * self.L * np.linalg.norm(g):
            return None
        return x

    def polish(self, pts, domain=None, last_on_boundary=False):
        """Move sampled points onto ``f = 0`` (two Newton steps each; they move by about the integration
        error).  A last point on the domain boundary solves ``f = 0, level = 0`` together instead."""
        out = pts.copy()
        n = len(out) - 1 if last_on_boundary else len(out)
        for _ in range(2):
            f, g = self.f_grad_many(out[:n])
            gg = np.sum(g * g, axis=1)
            ok = np.isfinite(gg) & (gg > 0)
            out[:n][ok] -= (f[ok] / gg[ok])[:, None] * g[ok]
        if last_on_boundary:
            x, h = out[-1], 1e-7 * self.L
            for _ in range(3):
                f, g = self.f_grad(x)
                lev = domain.level(x + np.array([[0.0, 0.0], [h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]]))
                J = np.array([g, [(lev[1] - lev[2]) / (2 * h), (lev[3] - lev[4]) / (2 * h)]])
                if not np.all(np.isfinite(J)) or abs(np.linalg.det(J)) < 1e-12 * float(np.abs(J).max()) ** 2:
                    break
                x = x - np.linalg.solve(J, [f, lev[0]])
            out[-1] = x
        return out


def _make_field(s1, s2, kind, family, L):
    if family == "continuous":
        return _ContinuousField(s1, s2, L)
    if kind == "twin":
        return _TwinField(s1.pattern, s2.pattern, family)
    if kind == "active_passive":
        return _ActivePassiveField(s1 if s1.kind == "lce" else s2, +1.0 if family == "plus" else -1.0)
    return _GeneralField(s1, s2, family)


def _oriented(field_, x, d) -> np.ndarray:
    """The candidate line nearest to ``d``, oriented along ``d``."""
    lines = field_.lines(x)
    t = lines[int(np.argmax(np.abs(lines @ d)))] if len(lines) > 1 else lines[0]
    return t if t @ d >= 0 else -t


def _velocity(field_, x, d) -> np.ndarray:
    t = _oriented(field_, x, d)
    c = field_.correction(x)
    return t if c is None else t + c


def _angle_between(a, b) -> float:
    return math.atan2(abs(a[0] * b[1] - a[1] * b[0]), float(a @ b))


# ----------------------------------------------------------------------------------------------
# the tracer
# ----------------------------------------------------------------------------------------------
@dataclass
class _Branch:
    s: np.ndarray
    x: np.ndarray
    reason: str
    pieces: list


class _Tracer:
    def __init__(self, field_, domain, centres, L, rtol, spacing):
        self.field, self.domain, self.centres = field_, domain, centres
        self.L, self.rtol, self.spacing = L, rtol, spacing
        self.r_min = CENTRE_CUTOFF * L
        self.close_tol = max(1e-6, 1e3 * rtol) * L

    # events -----------------------------------------------------------------------------------
    def _events(self, x0, t0, closure: bool):
        evs, names = [], []
        if self.domain is not None:
            dom = self.domain

            def boundary(l, y):
                return float(dom.level(y[None])[0])
            boundary.terminal, boundary.direction = True, -1
            evs.append(boundary)
            names.append("boundary")
        for c in self.centres:
            def centre(l, y, c=c):
                return math.hypot(y[0] - c[0], y[1] - c[1]) - self.r_min
            centre.terminal, centre.direction = True, -1
            evs.append(centre)
            names.append("lost")
        if self.field.margin is not None:
            def margin(l, y):
                return self.field.margin(y)
            margin.terminal, margin.direction = True, -1
            evs.append(margin)
            names.append("lost")
        if closure:
            def close(l, y):
                return float((y - x0) @ t0)
            close.terminal, close.direction = False, 1
            evs.append(close)
            names.append("closed")
        return evs, names

    def _segment_length(self, x, d) -> float:
        L = self.L
        dc = min((math.hypot(x[0] - c[0], x[1] - c[1]) for c in self.centres), default=math.inf)
        h = SEGMENT_MAX * L
        probe = min(1e-3 * L, 0.01 * dc)
        t = _oriented(self.field, x, d)
        t2 = _oriented(self.field, x + probe * t, t)
        kappa = _angle_between(t, t2) / probe
        lines = self.field.lines(x)
        factor = 1.0
        if len(lines) > 1:
            factor = min(1.0, _angle_between(lines[0], lines[1]) / (0.5 * math.pi),
                         _angle_between(lines[0], -lines[1]) / (0.5 * math.pi))
        if kappa > 0:
            h = min(h, 0.25 * factor / kappa)
        return min(h, 0.5 * dc)

    # one way ------------------------------------------------------------------------------------
    def branch(self, x0, t0, max_length, closure: bool) -> _Branch:
        from scipy.integrate import solve_ivp

        x, d, s = x0.copy(), t0.copy(), 0.0
        ss, xs, pieces = [np.zeros(1)], [x0[None]], []
        far, nseg, reason = 0.0, 0, None
        while reason is None:
            remaining = max_length - s
            if remaining <= 1e-12 * max_length:
                reason = "max_length"
                break
            h = self._segment_length(x, d)
            if not h > 1e-9 * self.L:
                reason = "lost"
                break
            h = min(h, remaining)
            armed = closure and nseg >= 1 and far > 10 * self.close_tol
            evs, names = self._events(x0, t0, armed)
            while True:
                dref = d.copy()
                sol = solve_ivp(lambda l, y: _velocity(self.field, y, dref), (s, s + h), x, method="DOP853",
                                rtol=self.rtol, atol=self.rtol * self.L, dense_output=True, events=evs)
                end = float(sol.t[-1])
                turned = _angle_between(dref, _oriented(self.field, sol.y[:, -1], dref))
                if sol.status == -1 or turned <= 1.0 or h < 1e-6 * self.L:
                    break
                h *= 0.25                                        # the tangent turned too much: shorter
            if sol.status == -1:
                reason = "lost"
            elif sol.status == 1:
                for i, name in enumerate(names):
                    if name != "closed" and len(sol.t_events[i]):
                        reason = name
                        break
            if armed:
                ci = names.index("closed")
                for te, ye in zip(sol.t_events[ci], sol.y_events[ci]):
                    if te > s and np.linalg.norm(ye - x0) < self.close_tol and te <= end:
                        end, reason = float(te), "closed"
                        break
            pieces.append((s, end, sol.sol))
            n = max(1, int(math.ceil((end - s) / self.spacing)))
            ls = np.linspace(s, end, n + 1)[1:]
            pts = sol.sol(ls).T
            if self.field.polish is not None:
                pts = self.field.polish(pts, self.domain, reason == "boundary")
            if reason == "closed":
                pts[-1] = x0
            ss.append(ls)
            xs.append(pts)
            far = max(far, float(np.max(np.linalg.norm(pts - x0, axis=1))))
            x, s = pts[-1].copy(), end
            d = _oriented(self.field, x, dref)
            nseg += 1
            if reason is None and end >= max_length * (1 - 1e-12):
                reason = "max_length"
        return _Branch(np.concatenate(ss), np.concatenate(xs), reason, pieces)


def _length_scale(domain) -> float:
    return 0.5 * float(domain.size) if domain is not None else 1.0


def trace_interface(pattern1, pattern2, material, start, family, domain=None, max_length=None,
                    direction="both", rtol=1e-9, *, heading=None, spacing=None) -> Interface:
    """Trace a metric-compatible interface through ``start`` by integrating eq. 2.9, ``x'(l) = t(x)``.

    Parameters
    ----------
    pattern1, pattern2 : patterns (``Passive()`` for a passive region).
    material : one material for both patterns, or a pair ``(material1, material2)``.
    start : ``(2,)`` reference point, inside ``domain`` if given.  For ``"continuous"`` it is first projected
        onto the line (Newton); it must lie within ``SNAP_DISTANCE`` x the length scale of it.
    family : see the module's table; :func:`allowed_families` lists those of a pair.
    domain : optional :mod:`morphsim.geometry.domain` domain; the curve stops on its boundary.
    max_length : reference arc length of each branch (default 20 x ``domain.size``, or 10 without domain).
    direction : ``"both"`` (backward then forward, joined), ``"forward"`` or ``"backward"``.
    rtol : relative tolerance of the integrator (DOP853); the absolute one is ``rtol`` x the length scale
        (half the domain's size, or 1).
    heading : optional ``(2,)``: the forward tangent at the start is the family's line oriented with a
        positive component along it (default: positive x component, or positive y if vertical).
    spacing : largest distance between returned points (default ``SPACING`` x the length scale).
    """
    s1, s2 = _sides(pattern1, pattern2, material)
    kind = _pair_kind(s1, s2)
    allowed = _FAMILIES[kind]
    if family not in allowed:
        raise ValueError(f"family = {family!r}: not available for {_PAIR_NAMES[kind]}; allowed: {', '.join(allowed)}")
    if direction not in DIRECTIONS:
        raise ValueError(f"direction = {direction!r}: allowed: {', '.join(DIRECTIONS)}")
    rtol = check_positive("rtol", rtol)
    if rtol > 1e-3:
        raise ValueError(f"rtol = {rtol!r}: must be <= 1e-3")
    x0 = as_points(start, "start")
    if len(x0) != 1:
        raise ValueError(f"start = {start!r}: expected one point (x, y)")
    x0 = x0[0]
    L = _length_scale(domain)
    if max_length is None:
        max_length = 20.0 * float(domain.size) if domain is not None else 10.0
    max_length = check_positive("max_length", max_length)
    spacing = SPACING * L if spacing is None else check_positive("spacing", spacing)
    if domain is not None:
        lev = float(domain.level(x0[None])[0])
        if lev < -1e-12 * L:
            raise ValueError(f"start = {x0.tolist()}: outside the domain (level {lev:.3g}); allowed: a point inside "
                             "the domain or on its boundary")
    centres = [np.asarray(c, dtype=np.float64) for side in (s1, s2) if side.kind != "passive"
               for c in side.pattern.centers]
    for c in centres:
        if np.linalg.norm(x0 - c) <= 10 * CENTRE_CUTOFF * L:
            raise ValueError(f"start = {x0.tolist()}: at the pattern centre {c.tolist()}, where the director is "
                             "singular; allowed: a point away from the centres")

    fld = _make_field(s1, s2, kind, family, L)
    if family == "continuous":
        xp = fld.project(x0, rtol)
        if xp is None or np.linalg.norm(xp - x0) > SNAP_DISTANCE * L:
            what = "n1 = +-n2" if kind == "twin" else "lambda1 = lambda2"
            raise ValueError(f"start = {x0.tolist()}: not on (or within {SNAP_DISTANCE * L:.3g} of) a "
                             f"continuous-metric line ({what}); allowed: a point on such a line")
        x0 = xp
    elif kind == "general":
        a1, a2 = fld._metrics(x0)
        comp = compatibility(a1, a2)
        if len(comp.directions) < 2 or fld.margin(x0) <= 0:
            raise ValueError(f"start = {x0.tolist()}: no pair of compatible directions there (case {comp.case} of "
                             f"section 2.1, {len(comp.directions)} direction(s)); allowed: a point where eq. 2.3 has "
                             "two roots")

    t0 = fld.lines(x0)[0]
    if heading is not None:
        hd = np.asarray(heading, dtype=np.float64).reshape(-1)
        if hd.shape != (2,) or not np.all(np.isfinite(hd)) or not np.any(hd):
            raise ValueError(f"heading = {heading!r}: expected a non-zero vector (x, y)")
        t0 = t0 if t0 @ hd >= 0 else -t0
    else:
        t0 = canonical_line(t0)

    tracer = _Tracer(fld, domain, centres, L, rtol, spacing)
    fwd = bwd = None
    if direction in ("both", "forward"):
        fwd = tracer.branch(x0, t0, max_length, closure=True)
    if direction == "backward" or (direction == "both" and fwd.reason != "closed"):
        bwd = tracer.branch(x0, -t0, max_length, closure=direction == "backward")
    return _join(fwd, bwd, family, direction)


def _join(fwd: Optional[_Branch], bwd: Optional[_Branch], family: str, direction: str) -> Interface:
    pieces = []
    if bwd is not None:
        bs, bx = -bwd.s[::-1], bwd.x[::-1]
        pieces += [(-a, -b, sol, -1.0) for a, b, sol in bwd.pieces]
    else:
        bs, bx = np.zeros(0), np.zeros((0, 2))
    if fwd is not None:
        fs, fx = fwd.s, fwd.x
        pieces += [(a, b, sol, 1.0) for a, b, sol in fwd.pieces]
        if len(bs):
            bs, bx = bs[:-1], bx[:-1]                   # the start point is in both branches
    else:
        fs, fx = np.zeros(0), np.zeros((0, 2))
    s = np.concatenate([bs, fs])
    x = np.concatenate([bx, fx])
    start_index = len(bs)
    if fwd is None:                                     # backward only: report its end as "reason"
        start_index = len(s) - 1
        reason, start_reason = bwd.reason, None
    else:
        reason = fwd.reason
        start_reason = None if direction == "forward" else ("closed" if fwd.reason == "closed" else bwd.reason)
    return Interface(points=x, reason=reason, start_reason=start_reason, family=family,
                     length=float(s[-1] - s[0]), closed=reason == "closed", s=s, start_index=start_index,
                     _pieces=pieces)


# ----------------------------------------------------------------------------------------------
# a net of both families (like fig. 4a bottom)
# ----------------------------------------------------------------------------------------------
def interface_net(pattern1, pattern2, material, domain, n: int = 7, families=None, max_length=None,
                  rtol: float = 1e-7) -> dict:
    """Interfaces of each family through an ``n x n`` grid of seeds in ``domain``: ``{family: [Interface]}``.

    A seed within a third of the grid spacing of a curve already traced in the same family is skipped,
    and so is a seed where the family does not start (``ValueError``).  ``families`` defaults to the pair's
    two twinning-like families (not ``"continuous"``, which exists only on isolated lines); ``max_length``
    defaults to 4 x ``domain.size``.
    """
    from scipy.spatial import cKDTree

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n = {n!r}: expected an integer >= 1 (seeds per side)")
    fams = [f for f in allowed_families(pattern1, pattern2, material) if f != "continuous"] \
        if families is None else list(families)
    size = float(domain.size)
    b = domain.boundary(size / 64)
    lo, hi = b.min(axis=0), b.max(axis=0)
    gx = np.linspace(lo[0], hi[0], n + 2)[1:-1]
    gy = np.linspace(lo[1], hi[1], n + 2)[1:-1]
    seeds = np.array([(x, y) for y in gy for x in gx])
    seeds = seeds[domain.level(seeds) > 1e-3 * size]
    gap = max(hi - lo) / (n + 1) / 3
    ml = 4 * size if max_length is None else max_length
    out = {}
    for fam in fams:
        curves, tree = [], None
        for p in seeds:
            if tree is not None and tree.query(p)[0] < gap:
                continue
            try:
                itf = trace_interface(pattern1, pattern2, material, p, fam, domain=domain, max_length=ml, rtol=rtol)
            except ValueError:
                continue
            curves.append(itf)
            tree = cKDTree(np.concatenate([c.points for c in curves]))
        out[fam] = curves
    return out


# ----------------------------------------------------------------------------------------------
# closed forms of section 3: elliptic coordinates focused on c1 = (c, 0) (pattern 1), c2 = (-c, 0)
# ----------------------------------------------------------------------------------------------
def _alpha_fn(alpha, name) -> Callable[[np.ndarray], np.ndarray]:
    if callable(alpha):
        return lambda r: np.broadcast_to(np.asarray(alpha(np.asarray(r, dtype=np.float64)), dtype=np.float64),
                                         np.shape(r))
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {alpha!r}: expected an angle in radians or a function of r") from None
    if not math.isfinite(a):
        raise ValueError(f"{name} = {alpha!r}: must be finite")
    return lambda r: np.full(np.shape(r), a)


def _const_alpha(alpha, name) -> float:
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {alpha!r}: expected a constant angle in radians (log-spiral)") from None
    if not math.isfinite(a):
        raise ValueError(f"{name} = {alpha!r}: must be finite")
    return a


def elliptic_coordinates(points, c: float) -> Tuple[np.ndarray, np.ndarray]:
    """``(u, v)`` with ``(x, y) = c (cosh u cos v, sinh u sin v)``, i.e. ``x + i y = c cosh(u + i v)`` (sec. 3.2).

    Returned with ``u >= 0`` and ``v`` in ``(-pi, pi]``; ``(u, v)``, ``(-u, -v)`` and ``v + 2 pi k`` are the same
    point.  ``u`` = const are the ellipses (v-lines) and ``v`` = const the hyperbolae (u-lines) with foci
    ``(+-c, 0)``.
    """
    p = as_points(points)
    c = check_positive("c", c)
    w = np.arccosh((p[:, 0] + 1j * p[:, 1]) / c)
    u, v = w.real.copy(), w.imag.copy()
    neg = u < 0
    u[neg], v[neg] = -u[neg], -v[neg]
    v = np.where(v <= -math.pi, v + 2 * math.pi, v)
    v = np.where(v > math.pi, v - 2 * math.pi, v)
    return u, v


def cartesian_from_elliptic(u, v, c: float) -> np.ndarray:
    """Inverse of :func:`elliptic_coordinates`: ``(N, 2)`` points ``c (cosh u cos v, sinh u sin v)``."""
    c = check_positive("c", c)
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    return np.stack([c * np.cosh(u) * np.cos(v), c * np.sinh(u) * np.sin(v)], axis=-1).reshape(-1, 2)


def focal_distances(u, v, c: float) -> Tuple[np.ndarray, np.ndarray]:
    """``r1 = |x - (c, 0)| = c (cosh u - cos v)`` and ``r2 = |x + (c, 0)| = c (cosh u + cos v)``.

    Derivation: ``|c cosh u cos v - c|^2 + c^2 sinh^2 u sin^2 v = c^2 (cosh u - cos v)^2`` using
    ``sinh^2 = cosh^2 - 1``.  The paper (sec. 3.2) prints ``r1 = c (cos v + cosh u)``, ``r2 = c (cosh u - cos v)``,
    which belongs to pattern 1 at ``(-c, 0)``.
    """
    c = check_positive("c", c)
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    return c * (np.cosh(u) - np.cos(v)), c * (np.cosh(u) + np.cos(v))


def _frame(u, v, c):
    """Unit vectors ``e_u, e_v`` (Cartesian) and scale factor ``h = c sqrt(sinh^2 u + sin^2 v)``."""
    h = c * math.sqrt(math.sinh(u) ** 2 + math.sin(v) ** 2)
    eu = np.array([math.sinh(u) * math.cos(v), math.cosh(u) * math.sin(v)]) * c / h
    return eu, np.array([-eu[1], eu[0]]), h


def axisymmetric_twinning_ode(alpha1, alpha2, c: float, start, family: str, length: float = 1.0, *,
                              s=None, heading=None, rtol: float = 1e-11) -> np.ndarray:
    """Twinning interface between axisymmetric patterns, eq. 3.1 integrated in elliptic coordinates.

    Pattern 1 (``alpha1(r1)``) is centred at ``(c, 0)``, pattern 2 (``alpha2(r2)``) at ``(-c, 0)``; ``alpha`` is a
    constant or a function of the radius (radians, from ``e_r`` to the director).

    Derivation: with ``e_u, e_v`` the unit coordinate vectors (``e_v = R(pi/2) e_u``, the map ``c cosh(u + iv)``
    is conformal), ``r1_hat = cos(phi) e_u + sin(phi) e_v`` and ``r2_hat = cos(phi) e_u - sin(phi) e_v`` with
    ``tan(phi) = sin v / sinh u`` (from ``grad(r1 + r2) = 2 c sinh u grad u`` and
    ``grad(r2 - r1) = -2 c sin v grad v``).
    So ``n1`` is at angle ``phi + alpha1`` and ``n2`` at ``-phi + alpha2`` from ``e_u``: the bisector line makes the
    angle ``beta = (alpha1 + alpha2)/2`` with ``e_u`` (the local hyperbola) and the orthogonal line ``beta + pi/2``:

        bisector:    dv/du = tan(beta)            (eq. 3.1, as printed)
        orthogonal:  dv/du = -cot(beta)           (eq. 3.1 prints +cot: not orthogonal to the bisector)

    Integrated as ``(u, v)' = (cos beta, sin beta) / h`` (bisector) or ``(-sin beta, cos beta) / h``
    (orthogonal), ``h = c sqrt(sinh^2 u + sin^2 v)``, so the parameter is the reference arc length and
    ``beta = pi/2`` (circles) is no special case.  ``(u, v)`` runs over the whole plane (``u < 0`` allowed), where
    the field is smooth except at the foci.

    Returns the points at arc lengths ``s`` (default ``linspace(0, length, ...)``, 0.005 apart), ``(M, 2)``;
    the initial tangent is oriented like :func:`trace_interface`'s (positive on ``heading``, default positive
    x component).  Stops early (fewer points) within ``1e-9 c`` of a focus.
    """
    from scipy.integrate import solve_ivp

    if family not in ("bisector", "orthogonal"):
        raise ValueError(f"family = {family!r}: allowed: bisector, orthogonal")
    c = check_positive("c", c)
    length = check_positive("length", length)
    a1, a2 = _alpha_fn(alpha1, "alpha1"), _alpha_fn(alpha2, "alpha2")
    u0, v0 = elliptic_coordinates(start, c)
    u0, v0 = float(u0[0]), float(v0[0])
    s_eval = np.linspace(0.0, length, int(math.ceil(length / 0.005)) + 1) if s is None \
        else np.asarray(s, dtype=np.float64)
    if s_eval.ndim != 1 or np.any(np.diff(s_eval) < 0) or np.any(s_eval < 0):
        raise ValueError("s: expected increasing arc lengths >= 0")

    def direction(u, v):
        r1, r2 = focal_distances(u, v, c)
        beta = 0.5 * (float(a1(r1)) + float(a2(r2)))
        return (math.cos(beta), math.sin(beta)) if family == "bisector" else (-math.sin(beta), math.cos(beta))

    eu, ev, _ = _frame(u0, v0, c)
    du, dv = direction(u0, v0)
    t0 = du * eu + dv * ev
    if heading is None:
        sign = -1.0 if canonical_line(t0) @ t0 < 0 else 1.0
    else:
        sign = 1.0 if t0 @ np.asarray(heading, dtype=np.float64) >= 0 else -1.0

    def rhs(l, y):
        u, v = y
        h = c * math.sqrt(math.sinh(u) ** 2 + math.sin(v) ** 2)
        du, dv = direction(u, v)
        return [sign * du / h, sign * dv / h]

    def focus(l, y):
        return math.sinh(y[0]) ** 2 + math.sin(y[1]) ** 2 - 1e-18
    focus.terminal, focus.direction = True, -1

    end = float(s_eval[-1]) if len(s_eval) else 0.0
    sol = solve_ivp(rhs, (0.0, end), [u0, v0], method="DOP853", rtol=rtol, atol=rtol, dense_output=True,
                    events=focus)
    keep = s_eval[s_eval <= sol.t[-1]]
    uv = sol.sol(keep)
    return cartesian_from_elliptic(uv[0], uv[1], c)


def continuous_condition(points, alpha1, alpha2, c: float) -> np.ndarray:
    """Left-hand side of eq. 3.2 (corrected sign), zero on continuous-metric lines of two axisymmetric
    patterns (pattern 1 at ``(c, 0)``, pattern 2 at ``(-c, 0)``):

        (sinh^2 u - sin^2 v) sin(alpha1(r1) - alpha2(r2)) + 2 sinh u sin v cos(alpha1(r1) - alpha2(r2)).

    Derivation: ``n1 = +-n2`` iff ``psi1 - psi2 = 2 phi + alpha1 - alpha2 = 0 (mod pi)`` (``phi`` as in
    :func:`axisymmetric_twinning_ode`), i.e. ``sin(2 phi + delta) = 0``; multiplying by
    ``sinh^2 u + sin^2 v`` gives the expression above.  The paper's ``(sin^2 v - sinh^2 u)`` is right only
    for pattern 1 at ``(-c, 0)``.  The expression is ``(sinh^2 u + sin^2 v) sin(psi1 - psi2)`` (dimensionless).
    """
    u, v = elliptic_coordinates(points, c)
    r1, r2 = focal_distances(u, v, c)
    d = _alpha_fn(alpha1, "alpha1")(r1) - _alpha_fn(alpha2, "alpha2")(r2)
    return (np.sinh(u) ** 2 - np.sin(v) ** 2) * np.sin(d) + 2 * np.sinh(u) * np.sin(v) * np.cos(d)


def log_spiral_twinning(alpha1: float, alpha2: float, c: float, u0_or_v0: float, family: str, param) -> np.ndarray:
    """Twinning interfaces between two log-spirals (constant ``alpha1`` at ``(c, 0)``, ``alpha2`` at ``(-c, 0)``),
    the closed forms eq. 3.3 / 3.4, as ``(M, 2)`` points at the curve parameters ``param``.

    With ``beta = (alpha1 + alpha2) / 2`` (eq. 3.1 with constant alphas):

    * ``"bisector"`` (eq. 3.3): ``v = u tan(beta) + v0``; ``param`` = ``u``, ``u0_or_v0`` = ``v0``.
    * ``"orthogonal"`` (eq. 3.4): ``u = -v tan(beta) + u0``; ``param`` = ``v``, ``u0_or_v0`` = ``u0``.

    Both hold for ``cos(beta) != 0``.  When ``cos(beta) = 0`` (``alpha1 + alpha2 = pi``, e.g. two circles) the
    families are the coordinate lines: bisector = ellipse ``u = u0_or_v0`` (``param`` = ``v``), orthogonal =
    hyperbola ``v = u0_or_v0`` (``param`` = ``u``).  ``u`` may be negative (``(u, v)`` and ``(-u, -v)`` are one point).
    """
    a1, a2 = _const_alpha(alpha1, "alpha1"), _const_alpha(alpha2, "alpha2")
    if family not in ("bisector", "orthogonal"):
        raise ValueError(f"family = {family!r}: allowed: bisector, orthogonal")
    q = np.atleast_1d(np.asarray(param, dtype=np.float64))
    k = float(u0_or_v0)
    beta = 0.5 * (a1 + a2)
    if abs(math.cos(beta)) < 1e-12:
        u, v = (np.full_like(q, k), q) if family == "bisector" else (q, np.full_like(q, k))
    elif family == "bisector":
        u, v = q, q * math.tan(beta) + k
    else:
        u, v = -q * math.tan(beta) + k, q
    return cartesian_from_elliptic(u, v, c)


def log_spiral_continuous_circle(alpha1: float, alpha2: float, c: float):
    """The continuous-metric interface of two log-spirals (``alpha1`` at ``(c, 0)``, ``alpha2`` at ``(-c, 0)``),
    sec. 3.3: ``(center, radius)`` of the circle through both centres,

        radius = c / |sin(alpha1 - alpha2)|,   center = (0, -c cot(alpha1 - alpha2)).

    Derivation: ``n1 = +-n2`` iff ``theta1 - theta2 = alpha2 - alpha1 (mod pi)``, a constant inscribed angle
    over the chord between the centres; on the y axis ``(0, Y)`` it gives ``Y = c tan(delta/2)`` or
    ``Y = -c cot(delta/2)`` (``delta = alpha1 - alpha2``), the top and bottom of the circle.  When
    ``sin(delta) = 0`` the line is the x axis: returns ``(None, inf)``.
    """
    a1, a2 = _const_alpha(alpha1, "alpha1"), _const_alpha(alpha2, "alpha2")
    c = check_positive("c", c)
    d = a1 - a2
    if abs(math.sin(d)) < 1e-12:
        return None, math.inf
    return np.array([0.0, -c * math.cos(d) / math.sin(d)]), c / abs(math.sin(d))


def concentric_twinning(alpha1: float, alpha2: float, start, family: str, theta, center=(0.0, 0.0)) -> np.ndarray:
    """Twinning interfaces of two log-spirals with the same centre (sec. 3.3, fig. "spirals" (c)-(d)).

    Both directors are at ``theta + alpha_i`` from the x axis, so the bisector is at the constant angle
    ``beta = (alpha1 + alpha2)/2`` from ``e_r`` (orthogonal: ``beta + pi/2``): the curves are log-spirals
    ``r(theta) = r0 exp((theta - theta0) cot(beta))`` through ``start = (r0, theta0)``, returned at the polar
    angles ``theta`` (unwrapped, radians) as ``(M, 2)`` points.  ``sin(beta) = 0`` (a radial line) raises.
    """
    a1, a2 = _const_alpha(alpha1, "alpha1"), _const_alpha(alpha2, "alpha2")
    if family not in ("bisector", "orthogonal"):
        raise ValueError(f"family = {family!r}: allowed: bisector, orthogonal")
    beta = 0.5 * (a1 + a2) + (0.0 if family == "bisector" else 0.5 * math.pi)
    if abs(math.sin(beta)) < 1e-12:
        raise ValueError(f"alpha1 + alpha2 = {a1 + a2!r}: this {family} family is the radial lines, not a spiral")
    c0 = np.asarray(center, dtype=np.float64)
    p = as_points(start, "start")[0] - c0
    r0, th0 = math.hypot(*p), math.atan2(p[1], p[0])
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    r = r0 * np.exp((th - th0) * math.cos(beta) / math.sin(beta))
    return c0 + np.stack([r * np.cos(th), r * np.sin(th)], axis=-1)
