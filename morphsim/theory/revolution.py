"""Surfaces of revolution made by rotationally symmetric programmed metrics: the forward map (pattern ->
meridian profile and the 3D surface) and its inverse (target profile -> pattern), for an LCE director
``alpha(r)`` and for an isotropic gel stretch ``lam(r)``.

Conventions
-----------
* Reference polar coordinates ``(r, theta)`` about the pattern's centre; ``alpha`` is the angle from ``e_r``
  to the director (radians), ``n = cos(alpha) e_r + sin(alpha) e_theta`` (as in :mod:`morphsim.theory.patterns`).
* A **profile** is the meridian of the actuated surface: ``rho`` its arc length from the pole (or from the
  innermost parallel), ``f(rho)`` the radius of the parallel there (distance from the axis), ``z(rho)`` the
  height.  Lengths in the scene's unit.  The surface is embedded with the pole on top:
  ``dz/drho = -sqrt(1 - f'(rho)^2)`` (``z(0) = 0``, ``z <= 0`` elsewhere), the simulator's ``buckle: up``
  (the mirror ``z -> -z`` is the other branch).  Possible only where ``|df/drho| <= 1``.
* The 3D point of the reference point ``(r, theta)`` is ``(f cos(phi), f sin(phi), z)`` with
  ``phi = theta + twist(r)``.

Derivation (from first principles; each step is checked numerically in ``tests/test_design.py``)
---------------------------------------------------------------------------------------------------
LCE, ``a = l_par^2 n n + l_perp^2 n_perp n_perp``.  In the orthonormal polar frame ``(e_r, e_theta)``

    A = a_rr = l_par^2 cos^2 alpha + l_perp^2 sin^2 alpha,    B = a_r theta = (l_par^2 - l_perp^2) sin alpha cos alpha,
    C = a_theta theta = l_par^2 sin^2 alpha + l_perp^2 cos^2 alpha,   AC - B^2 = det a = (l_par l_perp)^2,

so ``ds^2 = A dr^2 + 2 B r dr dtheta + C r^2 dtheta^2``.  Completing the square in ``dtheta``:

    ds^2 = (l_par l_perp)^2 / C dr^2 + C r^2 (dtheta + B / (C r) dr)^2,

and with ``phi = theta + twist(r)``, ``twist' = B / (C r)``, this is ``drho^2 + f^2 dphi^2``:

    f = r sqrt(C),     drho/dr = l_par l_perp / sqrt(C),     df/drho = (C + r B alpha') / (l_par l_perp).

``twist`` diverges like ``(B(0) / C(0)) ln r`` at the centre when ``B(0) != 0`` (a log-spiral's twist,
``-b ln r`` in :mod:`morphsim.theory.cones`); it is integrated as that logarithm plus a regular remainder, and
only defined up to a rigid rotation.  Constant ``alpha`` gives the exact cone of :func:`morphsim.cone`.

Inverse.  Eliminating ``C`` between the two relations: ``f drho = l_par l_perp r dr``, so

    r(rho)^2 = r_in^2 + (2 / (l_par l_perp)) int_0^rho f(rho') drho',     C = (f / r)^2,
    sin^2 alpha = (C - l_perp^2) / (l_par^2 - l_perp^2),

with ``r_in = 0`` for a profile through a pole (``f(0) = 0``).  The parallel stretch ``f / r = sqrt(C)``
must lie between ``min(l_par, l_perp)`` and ``max(l_par, l_perp)``; the **reachable radius** is the
reference radius where it first leaves that range.  At a smooth pole (``f'(0) = 1``) ``f / r -> sqrt(l_par
l_perp)``, always inside, so every smooth cap is reachable on some disc.  The sign of ``alpha`` is free
(``-alpha`` gives the mirror twist); :func:`design_lce` returns ``alpha`` in ``[0, pi/2]`` times
``handedness``.

Gel, ``a = lam^2 I`` (``B = 0``, no twist): ``f = lam r``, ``drho = lam dr``, hence ``dr / r = drho / f``:

    ln r = ln rho + int_0^rho (1/f - 1/rho') drho' - ln lam(0),     lam = f / r,

defined for a smooth pole (``f'(0) = 1``; at a cone tip ``lam`` would vanish or diverge).  ``lam(0)`` is
free (a conformal factor is fixed only up to scale).  The sphere of radius ``R`` gives ``r = 2 R
tan(rho / 2R) / lam(0)`` and ``lam = lam(0) / (1 + (lam(0) r / 2R)^2)``, the stereographic projection.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional, Tuple

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline
from scipy.optimize import brentq

from morphsim.theory.patterns import LCE, Axisymmetric, Gel
from morphsim.base.checks import as_points, check_positive
from morphsim.base.errors import ProfileError

__all__ = ["Profile", "profile_from_points", "sphere", "paraboloid", "gaussian", "cone_profile", "catenoid",
           "Surface", "forward_lce", "forward_gel", "LCEDesign", "GelDesign", "design_lce", "design_gel"]

_RTOL, _ATOL = 1e-12, 1e-14
_NODES = 3001                 # tabulation nodes of the inverse (quintic spline: interpolation error ~1e-13)




# ----------------------------------------------------------------------------------------------
# target profiles
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Profile:
    """A target meridian ``(f(t), z(t))``, ``t`` in ``[0, t_max]`` (any increasing parameter; ``rho(t)`` is
    its arc length, computed by quadrature).  ``f``: distance from the axis (> 0 after ``t = 0``), ``z``:
    height with ``z(0) = 0``; ``df``, ``dz`` their ``t`` derivatives.  ``text`` names it in messages (``"a
    sphere of radius 1.5"``)."""

    text: str
    f: Callable[[np.ndarray], np.ndarray]
    df: Callable[[np.ndarray], np.ndarray]
    z: Callable[[np.ndarray], np.ndarray]
    dz: Callable[[np.ndarray], np.ndarray]
    t_max: float
    sphere_radius: Optional[float] = None     # set for a sphere (distances to it are then exact)

    @property
    def f0(self) -> float:
        return float(self.f(np.array([0.0]))[0])

    def speed(self, t):
        return np.hypot(self.df(t), self.dz(t))

    def slope(self, t):
        """``df/drho`` (the cosine of the meridian's angle to the axis's normal plane)."""
        return self.df(t) / self.speed(t)


def sphere(radius: float) -> Profile:
    """Sphere of radius ``R`` from its top pole: ``t = rho``, ``f = R sin(rho/R)``, ``z = -R (1 - cos(rho/R))``."""
    R = check_positive("radius", radius)
    return Profile(f"a sphere of radius {R:g}", lambda t: R * np.sin(t / R), lambda t: np.cos(t / R),
                   lambda t: -R * (1 - np.cos(t / R)), lambda t: -np.sin(t / R), math.pi * R, R)


def paraboloid(curvature: float, extent: Optional[float] = None) -> Profile:
    """Paraboloid ``z = -k s^2 / 2`` (``k``: the normal curvature at the apex, 1/length; ``t = s`` the distance
    from the axis, up to ``extent``, default ``20 / k``)."""
    k = check_positive("curvature", curvature)
    return Profile(f"a paraboloid of apex curvature {k:g}", lambda t: np.asarray(t, float) * 1.0,
                   lambda t: np.ones_like(np.asarray(t, float)), lambda t: -0.5 * k * np.asarray(t, float) ** 2,
                   lambda t: -k * np.asarray(t, float), extent or 20.0 / k)


def gaussian(height: float, width: float) -> Profile:
    """Gaussian bump ``z = H (exp(-s^2 / (2 w^2)) - 1)`` (``t = s`` the distance from the axis, to ``8 w``);
    ``H > 0`` a bump (apex curvature ``H / w^2``), ``H < 0`` a dimple."""
    H = float(height)
    if not math.isfinite(H) or H == 0:
        raise ValueError(f"height = {height!r}: must be a finite non-zero number")
    w = check_positive("width", width)
    return Profile(f"a Gaussian bump of height {H:g} and width {w:g}", lambda t: np.asarray(t, float) * 1.0,
                   lambda t: np.ones_like(np.asarray(t, float)),
                   lambda t: H * (np.exp(-np.asarray(t, float) ** 2 / (2 * w * w)) - 1),
                   lambda t: -H * np.asarray(t, float) / (w * w) * np.exp(-np.asarray(t, float) ** 2 / (2 * w * w)),
                   8.0 * w)


def cone_profile(half_angle: float) -> Profile:
    """Cone of half-angle ``phi`` (axis to generator, radians, in (0, pi/2]): ``f = rho sin(phi)``."""
    p = float(half_angle)
    if not (0 < p <= math.pi / 2):
        raise ValueError(f"half_angle = {half_angle!r}: must be in (0, pi/2] radians")
    s, c = math.sin(p), math.cos(p)
    return Profile(f"a cone of half-angle {p:g} rad", lambda t: s * np.asarray(t, float),
                   lambda t: np.full(np.shape(t), s), lambda t: -c * np.asarray(t, float),
                   lambda t: np.full(np.shape(t), -c), 1e3)


def catenoid(neck: float, height: Optional[float] = None) -> Profile:
    """Catenoid ``f = a cosh(u / a)`` (``a``: the neck radius), from the neck downwards (``z = -u``, ``u`` to
    ``height``, default ``3 a``).  It has no pole (``f(0) = a``): it needs an annular reference domain
    (``inner_radius``), not a disc."""
    a = check_positive("neck", neck)
    return Profile(f"a catenoid of neck radius {a:g}", lambda t: a * np.cosh(np.asarray(t, float) / a),
                   lambda t: np.sinh(np.asarray(t, float) / a), lambda t: -np.asarray(t, float) * 1.0,
                   lambda t: -np.ones_like(np.asarray(t, float)), height or 3.0 * a)


def profile_from_points(samples, name: str = "profile") -> Profile:
    """A profile given as ``(N, 2)`` samples ``(rho, f)`` of arc length and parallel radius (``N >= 4``,
    ``rho`` increasing from 0, ``f >= 0``), interpolated by a cubic spline; ``z`` by quadrature of
    ``-sqrt(1 - f'^2)``.  Raises :class:`ProfileError` where ``|df/drho| > 1`` (no meridian has a parallel
    radius changing faster than its arc length)."""
    p = np.asarray(samples, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 4 or not np.all(np.isfinite(p)):
        raise ProfileError(f"{name}: expected an (N, 2) array of finite (rho, f) samples, N >= 4; got shape "
                           f"{np.shape(samples)}")
    rho, f = p[:, 0], p[:, 1]
    if abs(rho[0]) > 1e-12 or np.any(np.diff(rho) <= 0):
        raise ProfileError(f"{name}: rho must start at 0 and increase strictly (got rho[0] = {rho[0]:g})")
    if np.any(f < 0) or np.any(f[1:] <= 0):
        raise ProfileError(f"{name}: f must be >= 0, and > 0 after the first sample")
    sp = make_interp_spline(rho, f, k=3)
    dsp = sp.derivative()
    dense = np.linspace(0.0, rho[-1], 20 * len(rho))
    slope = dsp(dense)
    i = _first_steep(slope)
    if i is not None:
        raise ProfileError(f"{name}: |df/drho| = {abs(slope[i]):.4g} > 1 at rho = {dense[i]:.4g}: no surface of "
                           "revolution has this meridian (a parallel's radius cannot change faster than the arc "
                           "length along the meridian); allowed: |df/drho| <= 1")
    dz = lambda t: -np.sqrt(np.clip(1.0 - dsp(t) ** 2, 0.0, None))
    zs = solve_ivp(lambda t, y: dz(t), (0.0, rho[-1]), [0.0], rtol=_RTOL, atol=_ATOL, dense_output=True)
    return Profile(f"the profile of {len(rho)} samples", lambda t: sp(t), lambda t: dsp(t),
                   lambda t: zs.sol(np.asarray(t, float)).reshape(np.shape(t)), dz, float(rho[-1]))


# ----------------------------------------------------------------------------------------------
# the forward map
# ----------------------------------------------------------------------------------------------
@dataclass
class Surface:
    """A surface of revolution made by a rotationally symmetric metric, as functions of the reference radius
    ``r`` in ``[0, radius]``: ``rho(r)`` (meridian arc length), ``f(r)`` (parallel radius), ``z(r)`` (height,
    pole on top), ``twist(r)`` (radians) and ``slope(r) = df/drho``.  ``map(points)`` is the 3D surface of
    reference points ``(N, 2)`` -> ``(N, 3)``, the centre going to the origin."""

    center: Tuple[float, float]
    radius: float
    rho: Callable
    f: Callable
    z: Callable
    twist: Callable
    slope: Callable

    def map(self, points) -> np.ndarray:
        p = as_points(points) - np.asarray(self.center)
        r = np.hypot(p[:, 0], p[:, 1])
        th = np.arctan2(p[:, 1], p[:, 0])
        ph = th + np.where(r > 0, self.twist(np.where(r > 0, r, 1.0)), 0.0)
        f = self.f(r)
        return np.stack([f * np.cos(ph), f * np.sin(ph), self.z(r)], axis=-1)


def _abc(alpha, lp, lq):
    s, c = np.sin(alpha), np.cos(alpha)
    return (lp * lp * c * c + lq * lq * s * s, (lp * lp - lq * lq) * s * c, lp * lp * s * s + lq * lq * c * c)


def _first_steep(slope) -> Optional[int]:
    """The first index where ``|df/drho| > 1`` (beyond rounding): no surface of revolution there; or None."""
    bad = np.abs(slope) > 1 + 1e-9
    return int(np.argmax(bad)) if np.any(bad) else None


def _embed_check(slope, r, what):
    i = _first_steep(slope)
    if i is not None:
        raise ProfileError(f"{what}: |df/drho| = {abs(slope[i]):.4g} > 1 at reference radius r = {r[i]:.4g}: the "
                           "metric has no embedding as a surface of revolution there (too much length along the "
                           "parallels: an excess angle, like an anticone)")


def forward_lce(pattern: Axisymmetric, material: LCE, radius: float) -> Surface:
    """The surface of revolution of the LCE pattern ``pattern`` (an :class:`~morphsim.Axisymmetric`,
    ``alpha(r)`` and ``alpha'(r)``) out to reference radius ``radius`` (module doc: ``f = r sqrt(C)``,
    ``rho' = l_par l_perp / sqrt(C)``, ``twist' = B / (C r)``, ``z' = -sqrt(1 - (df/drho)^2) rho'``), by
    ``solve_ivp`` (DOP853, rtol 1e-12).  Raises :class:`ProfileError` where ``|df/drho| > 1``."""
    if not isinstance(material, LCE):
        raise ValueError(f"material = {material!r}: expected a morphsim.LCE")
    R = check_positive("radius", radius)
    lp, lq = material.lambda_par, material.lambda_perp
    m = lp * lq
    _, B0, C0 = _abc(float(pattern.alpha(np.array([0.0]))[0]), lp, lq)
    k0 = B0 / C0
    eps = 1e-7 * R

    def slope(r):
        r = np.asarray(r, float)
        _, B, C = _abc(pattern.alpha(r), lp, lq)
        return (C + r * B * pattern.dalpha(r)) / m

    def twist_rate(r):            # (B/C - B0/C0) / r, regular at r = 0
        rr = max(r, eps)
        _, B, C = _abc(pattern.alpha(np.array([rr]))[0], lp, lq)
        return (B / C - k0) / rr

    def rhs(r, y):
        _, _, C = _abc(pattern.alpha(np.array([r]))[0], lp, lq)
        drho = m / math.sqrt(C)
        g = slope(np.array([r]))[0]
        return [drho, -math.sqrt(max(1.0 - g * g, 0.0)) * drho, twist_rate(r)]

    sol = solve_ivp(rhs, (0.0, R), [0.0, 0.0, 0.0], method="DOP853", rtol=_RTOL, atol=_ATOL, dense_output=True)
    rr = np.linspace(0.0, R, 2001)
    _embed_check(slope(rr), rr, "pattern")

    def col(i):
        return lambda r: sol.sol(np.asarray(r, float).reshape(-1))[i].reshape(np.shape(r))

    def f(r):
        r = np.asarray(r, float)
        return r * np.sqrt(_abc(pattern.alpha(r), lp, lq)[2])

    def twist(r):
        r = np.asarray(r, float)
        with np.errstate(divide="ignore"):
            return k0 * np.log(r) + col(2)(r)

    return Surface(tuple(pattern.center), R, col(0), f, col(1), twist, slope)


def forward_gel(lam: Callable, dlam: Callable, radius: float, center=(0.0, 0.0)) -> Surface:
    """The surface of revolution of an isotropic stretch ``lam(r)`` (metric ``lam^2 I``; ``dlam`` its
    derivative) out to ``radius``: ``f = lam r``, ``rho' = lam``, ``df/drho = 1 + r lam' / lam``, no twist."""
    R = check_positive("radius", radius)

    def slope(r):
        r = np.asarray(r, float)
        return 1.0 + r * dlam(r) / lam(r)

    def rhs(r, y):
        L = float(lam(np.array([r]))[0])
        g = float(slope(np.array([r]))[0])
        return [L, -math.sqrt(max(1.0 - g * g, 0.0)) * L]

    sol = solve_ivp(rhs, (0.0, R), [0.0, 0.0], method="DOP853", rtol=_RTOL, atol=_ATOL, dense_output=True)
    rr = np.linspace(0.0, R, 2001)
    _embed_check(slope(rr), rr, "gel stretch")

    def col(i):
        return lambda r: sol.sol(np.asarray(r, float).reshape(-1))[i].reshape(np.shape(r))

    return Surface(tuple(float(v) for v in center), R, col(0), lambda r: np.asarray(r, float) * lam(np.asarray(r, float)),
                   col(1), lambda r: np.zeros(np.shape(r)), slope)


# ----------------------------------------------------------------------------------------------
# the inverse maps
# ----------------------------------------------------------------------------------------------
def _tabulate(profile: Profile, rates, y0, t_end=None):
    """``solve_ivp`` of ``y' = rates(t, y)`` over ``[0, t_end]`` (DOP853, rtol 1e-12), dense."""
    return solve_ivp(rates, (0.0, t_end or profile.t_max), y0, method="DOP853", rtol=_RTOL, atol=_ATOL,
                     dense_output=True)


def _check_embeddable(profile: Profile, t):
    g = profile.slope(t)
    bad = np.abs(g) > 1 + 1e-9
    if np.any(bad):             # cannot happen for a parametrised meridian; kept for user-built profiles
        i = int(np.argmax(bad))
        raise ProfileError(f"target: |df/drho| = {abs(g[i]):.4g} > 1 at t = {t[i]:.4g}")


@dataclass
class LCEDesign:
    """The axisymmetric LCE pattern that makes a target surface of revolution (:func:`design_lce`).

    ``pattern``: the :class:`~morphsim.Axisymmetric` (``alpha(r)`` a quintic spline, ``alpha`` constant past
    the reachable radius); ``reachable_radius``: the largest reference radius (scene length unit) the target
    is realised out to; ``limit``: why it ends there (text, e.g. ``where the parallel stretch ...``); ``r_of_t`` / ``t_of_r``: reference radius
    against the profile parameter; ``stretch_range``: ``(min, max)`` of ``f/r`` the material allows."""

    profile: Profile
    material: LCE
    pattern: Axisymmetric
    reachable_radius: float
    limit: str
    inner_radius: float
    stretch_range: Tuple[float, float]
    r_of_t: Callable
    t_of_r: Callable
    rho_of_t: Callable
    handedness: int = 1
    text: str = ""                         # the target and material in words (for messages)
    _surface: Optional[Surface] = field(default=None, repr=False)

    def predicted(self, radius: Optional[float] = None) -> Surface:
        """The forward map of the designed pattern (:func:`forward_lce`) out to ``radius`` (default: the
        reachable radius)."""
        R = self.reachable_radius if radius is None else radius
        if self._surface is None or self._surface.radius < R or (radius is None and self._surface.radius != R):
            self._surface = forward_lce(self.pattern, self.material, R)
        return self._surface

    def target_map(self, points) -> np.ndarray:
        """The target surface at reference points ``(N, 2)``: ``(f cos(phi), f sin(phi), z)`` of the target
        profile at the parameter ``t(r)``, with the designed pattern's twist."""
        p = as_points(points) - np.asarray(self.pattern.center)
        r = np.hypot(p[:, 0], p[:, 1])
        t = self.t_of_r(r)
        s = self.predicted(max(float(r.max()), 1e-9))       # the twist, from the forward map out to r
        ph = np.arctan2(p[:, 1], p[:, 0]) + np.where(r > 0, s.twist(np.where(r > 0, r, 1.0)), 0.0)
        f = self.profile.f(t)
        return np.stack([f * np.cos(ph), f * np.sin(ph), self.profile.z(t)], axis=-1)


def _first_exit(q, lo, hi, t_end):
    """First ``t`` in ``(0, t_end]`` where ``q(t)`` leaves ``[lo, hi]`` (brentq on the sampled bracket), with
    the bound it crosses, or ``(t_end, None)``."""
    ts = np.linspace(0.0, t_end, 4001)[1:]
    qs = q(ts)
    out = (qs < lo) | (qs > hi)
    if not np.any(out):
        return t_end, None
    j = int(np.argmax(out))
    bound = lo if qs[j] < lo else hi
    a = ts[j - 1] if j > 0 else 1e-12 * t_end
    if (q(np.array([a]))[0] - bound) * (qs[j] - bound) > 0:       # already outside at the first sample
        return a, bound
    return brentq(lambda t: q(np.array([t]))[0] - bound, a, ts[j], xtol=1e-14 * t_end, rtol=1e-14), bound


def design_lce(profile: Profile, material: LCE, center=(0.0, 0.0), inner_radius: float = 0.0,
               handedness: int = 1) -> LCEDesign:
    """Invert the forward map: the director ``alpha(r)`` whose metric is isometric to ``profile`` (module doc:
    ``r^2 = r_in^2 + (2 / (l_par l_perp)) int f drho``, ``C = (f/r)^2``), out to the reachable radius.

    ``inner_radius``: ``r_in`` for a profile without a pole (``f(0) > 0``, e.g. a catenoid: an annular
    reference domain), default ``f(0) / sqrt(l_par l_perp)``; must be 0 for a profile with a pole.
    ``handedness``: +1 or -1, the sign of ``alpha`` (the mirror twist).
    """
    if not isinstance(material, LCE):
        raise ValueError(f"material = {material!r}: expected a morphsim.LCE")
    if handedness not in (1, -1):
        raise ValueError(f"handedness = {handedness!r}: allowed: 1 or -1")
    lp, lq = material.lambda_par, material.lambda_perp
    if abs(lp - lq) < 1e-12:
        raise ProfileError(f"material: lambda_par = lambda_perp = {lp:g} is an isotropic stretch: its metric is "
                           "flat (a scaled plane) whatever the director; use a Gel for curved targets")
    m = lp * lq
    lo, hi = min(lp, lq), max(lp, lq)
    f0 = profile.f0
    if f0 > 0:
        r_in = f0 / math.sqrt(m) if not inner_radius else check_positive("inner_radius", inner_radius)
    else:
        if inner_radius:
            raise ValueError(f"inner_radius = {inner_radius!r}: {profile.text} has a pole (f(0) = 0): its reference "
                             "domain is a disc; allowed: 0")
        r_in = 0.0
    sol = _tabulate(profile, lambda t, y: [profile.speed(t), profile.f(t) * profile.speed(t)], [0.0, 0.0])
    _check_embeddable(profile, np.linspace(0.0, profile.t_max, 2001))
    rho_of_t = lambda t: sol.sol(np.asarray(t, float))[0]
    r_of_t = lambda t: np.sqrt(r_in ** 2 + 2.0 * sol.sol(np.asarray(t, float))[1] / m)
    sigma0 = float(profile.slope(np.array([0.0]))[0])

    def q(t):                          # parallel stretch f / r; its limit sqrt(m f'(0)) at a pole
        t = np.asarray(t, float)
        r = r_of_t(t)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = profile.f(t) / r
        return np.where(r > 0, v, math.sqrt(m * max(sigma0, 0.0)))

    q0 = float(q(np.array([0.0]))[0])
    if not (lo - 1e-12 <= q0 <= hi + 1e-12):
        what = (f"at the inner radius {r_in:.4g} the parallel stretch f/r = {q0:.4g}" if r_in else
                f"at the pole the parallel stretch f/r = sqrt(lambda_par lambda_perp df/drho) = {q0:.4g}")
        raise ProfileError(f"target: {profile.text} is not reachable with lambda_par {lp:g}, lambda_perp {lq:g}: "
                           f"{what} lies outside [{lo:.4g}, {hi:.4g}]")
    t_end, bound = _first_exit(q, lo - 1e-12, hi + 1e-12, profile.t_max)
    R_reach = float(r_of_t(np.array([t_end]))[0])
    if bound is None:
        limit = f"the end of {profile.text}: the whole target is reachable"
    else:
        which = "lambda_par" if abs(bound - lp) < abs(bound - lq) else "lambda_perp"
        limit = (f"where the parallel stretch f/r reaches {which} = {bound:.4g} (a "
                 f"{'circumferential' if which == 'lambda_par' else 'radial'} director); farther out f/r would have "
                 f"to leave [{lo:.4g}, {hi:.4g}]")
    # tabulate alpha against r, nodes clustered towards the centre and the edge
    u = 0.5 * (1 - np.cos(np.linspace(0.0, math.pi, _NODES)))
    ts = u * t_end
    rs = r_of_t(ts)
    C = np.clip(q(ts) ** 2, lo * lo, hi * hi)
    s2 = np.clip((C - lq * lq) / (lp * lp - lq * lq), 0.0, 1.0)
    alpha = handedness * np.arcsin(np.sqrt(s2))
    keep = np.r_[True, np.diff(rs) > 1e-13 * max(R_reach, 1.0)]
    rs, alpha, ts = rs[keep], alpha[keep], ts[keep]
    a_sp = make_interp_spline(rs, alpha, k=5)
    da_sp = a_sp.derivative()
    t_sp = make_interp_spline(rs, ts, k=5)
    r_lo, r_hi = float(rs[0]), float(rs[-1])
    a_end, a_start = float(alpha[-1]), float(alpha[0])

    def alpha_of_r(r):
        r = np.asarray(r, float)
        return np.where(r > r_hi, a_end, np.where(r < r_lo, a_start, a_sp(np.clip(r, r_lo, r_hi))))

    def dalpha_dr(r):
        r = np.asarray(r, float)
        return np.where((r > r_hi) | (r < r_lo), 0.0, da_sp(np.clip(r, r_lo, r_hi)))

    def t_of_r(r):
        r = np.asarray(r, float)
        return t_sp(np.clip(r, r_lo, r_hi))

    pattern = Axisymmetric(alpha_of_r, center, dalpha_dr)
    return LCEDesign(profile=profile, material=material, pattern=pattern, reachable_radius=R_reach, limit=limit,
                     inner_radius=r_in, stretch_range=(lo, hi), r_of_t=r_of_t, t_of_r=t_of_r, rho_of_t=rho_of_t,
                     handedness=handedness)


@dataclass
class GelDesign:
    """The isotropic swelling field ``lam(r)`` (linear stretch; metric ``lam^2 I``) that makes a target
    surface of revolution (:func:`design_gel`): ``gel`` (a :class:`~morphsim.Gel` whose ``lam`` is a function
    of points about ``center``), ``lam`` / ``dlam`` (functions of the radius), ``reachable_radius`` (where
    ``lam`` leaves ``lam_range``, or the end of the target), ``limit`` (why)."""

    profile: Profile
    gel: Gel
    lam: Callable
    dlam: Callable
    center: Tuple[float, float]
    reachable_radius: float
    limit: str
    lam_range: Tuple[float, float]
    t_of_r: Callable
    text: str = ""                         # the target and gel in words (for messages)

    def predicted(self, radius: Optional[float] = None) -> Surface:
        return forward_gel(self.lam, self.dlam, self.reachable_radius if radius is None else radius, self.center)

    def target_map(self, points) -> np.ndarray:
        p = as_points(points) - np.asarray(self.center)
        r = np.hypot(p[:, 0], p[:, 1])
        t = self.t_of_r(r)
        th = np.arctan2(p[:, 1], p[:, 0])
        f = self.profile.f(t)
        return np.stack([f * np.cos(th), f * np.sin(th), self.profile.z(t)], axis=-1)


def design_gel(profile: Profile, lam_center: float = 1.0, lam_range: Optional[Tuple[float, float]] = None,
               center=(0.0, 0.0)) -> GelDesign:
    """The conformal factor of a target with a smooth pole (``f(0) = 0``, ``f'(0) = 1``): ``lam(r)`` with
    ``lam(0) = lam_center`` (module doc: ``d ln r = drho / f``).  ``lam_range``: ``(lo, hi)``, the linear
    stretches the gel can reach (default: any positive); the reachable radius is where ``lam`` first leaves
    it."""
    lam0 = check_positive("lam_center", lam_center)
    lo, hi = (0.0, math.inf) if lam_range is None else (float(lam_range[0]), float(lam_range[1]))
    if not (0 <= lo < hi):
        raise ValueError(f"lam_range = {lam_range!r}: expected (lo, hi) with 0 <= lo < hi")
    if not (lo <= lam0 <= hi):
        raise ValueError(f"lam_center = {lam0:g}: must lie in lam_range = [{lo:g}, {hi:g}]")
    if profile.f0 > 0 or abs(float(profile.slope(np.array([0.0]))[0]) - 1) > 1e-9:
        raise ProfileError(f"target: {profile.text} has no smooth pole (f(0) = 0, df/drho(0) = 1); an isotropic "
                           "stretch makes only smooth surfaces (at a cone tip lam would vanish or diverge)")
    # a closed target (a whole sphere) ends at a second pole, the image of r = infinity: stop where f has
    # fallen back to 1e-3 of its largest value
    probe = np.linspace(0.0, profile.t_max, 4001)
    fp = profile.f(probe)
    after = (probe > probe[int(np.argmax(fp))]) & (fp <= 1e-3 * fp.max())
    t_stop = float(probe[int(np.argmax(after)) - 1]) if np.any(after) else profile.t_max
    rho = _tabulate(profile, lambda t, y: [profile.speed(t)], [0.0], t_stop)
    eps = 1e-6 * profile.t_max

    def rate(t, y):                  # d/dt [ln r - ln rho] = speed (1/f - 1/rho), -> 0 at a smooth pole
        tt = max(t, eps)
        sp = float(profile.speed(np.array([tt]))[0])
        return [sp * (1.0 / float(profile.f(np.array([tt]))[0]) - 1.0 / float(rho.sol(tt)[0]))]

    J = _tabulate(profile, rate, [0.0], t_stop)

    def r_of_t(t):
        t = np.asarray(t, float)
        return rho.sol(t)[0] * np.exp(J.sol(t)[0]) / lam0

    def lam_t(t):
        t = np.asarray(t, float)
        r = r_of_t(t)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(r > 0, profile.f(t) / r, lam0)

    t_end, bound = _first_exit(lam_t, lo, hi, t_stop)
    R_reach = float(r_of_t(np.array([t_end]))[0])
    limit = (f"the end of {profile.text}" + (" (its far pole is the image of r = infinity)" if t_stop < profile.t_max
                                            else "") if bound is None else
             f"where the stretch lam reaches {'the lower' if bound == lo else 'the upper'} bound {bound:g} of lam_range")
    u = 0.5 * (1 - np.cos(np.linspace(0.0, math.pi, _NODES)))
    ts = u * t_end
    rs = r_of_t(ts)
    lams = lam_t(ts)
    keep = np.r_[True, np.diff(rs) > 1e-13 * max(R_reach, 1.0)]
    rs, lams, ts = rs[keep], lams[keep], ts[keep]
    l_sp = make_interp_spline(rs, lams, k=5)
    dl_sp = l_sp.derivative()
    t_sp = make_interp_spline(rs, ts, k=5)
    r_hi = float(rs[-1])

    def lam(r):
        r = np.asarray(r, float)
        return np.where(r > r_hi, float(lams[-1]), l_sp(np.clip(r, 0.0, r_hi)))

    def dlam(r):
        r = np.asarray(r, float)
        return np.where(r > r_hi, 0.0, dl_sp(np.clip(r, 0.0, r_hi)))

    c = np.asarray(center, float)
    gel = Gel(lambda p, c=c: lam(np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])))
    return GelDesign(profile=profile, gel=gel, lam=lam, dlam=dlam, center=(float(c[0]), float(c[1])),
                     reachable_radius=R_reach, limit=limit, lam_range=(lo, hi),
                     t_of_r=lambda r: t_sp(np.clip(np.asarray(r, float), 0.0, r_hi)))
