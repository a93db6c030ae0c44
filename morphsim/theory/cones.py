"""Exact conical isometries of constant-alpha (log-spiral) patterns, and two-cone isometries of circle
pairs stitched along a twinning interface (paper section 3.1 and supplement section 3).

Conventions
-----------
* Reference points are ``(N, 2)`` arrays in the flat reference plane; actuated points are ``(N, 3)``
  arrays in the same length unit.  Angles in radians.
* A pattern's polar coordinates ``(r, theta)`` are about its own centre; ``alpha`` is the angle from
  ``e_r`` to the director, ``n = cos(alpha) e_r + sin(alpha) e_theta``.
* ``up=True`` (the default) puts the apex **above** the rest of the surface: the apex is the origin and
  every other point has ``z <= 0`` (``z = -cot(phi) rho r``), i.e. the tip sits at ``+z`` relative to the
  rim, which is the simulator's ``buckle: up``.  ``up=False`` is the mirror image ``z -> -z`` (apex at
  the bottom).  Both are isometries of the programmed metric (the mirror reverses orientation); the
  orientation of the surface normal used elsewhere in morphsim is always the push-forward of the
  reference orientation, ``nu = d_x y x d_y y / |...|``.

Derivation (supplement section 3, rederived; see the corrections listed below)
-------------------------------------------------------------------------------
With ``c = cos(alpha)``, ``s = sin(alpha)`` the metric ``a = l_par^2 n n + l_perp^2 n_perp n_perp`` has
polar coordinate components

    a_rr = l_par^2 c^2 + l_perp^2 s^2,   a_rtheta = r (l_par^2 - l_perp^2) s c,
    a_thetatheta = r^2 (l_par^2 s^2 + l_perp^2 c^2) = r^2 rho^2.

The map ``y(r, theta) = r rho [cos T, sin T, -/+ cot(phi)]`` with ``T = theta - b ln(r / r0)`` has the
pull-back ``rho^2 (1 + cot^2 phi + b^2) dr^2 - 2 rho^2 b r dr dtheta + rho^2 r^2 dtheta^2``; matching the
three components gives

    rho^2       = l_par^2 s^2 + l_perp^2 c^2                  (base factor: circle r -> radius rho r)
    b           = (l_perp^2 - l_par^2) s c / rho^2 = (1 - q) cot(alpha) / (q + cot^2 alpha),
                  q = (l_par / l_perp)^2                       (proto-radius / twist constant)
    rho_tilde   = l_par l_perp / rho                           (slant factor: |y| = rho_tilde r)
    sin(phi)    = rho / rho_tilde = rho^2 / (l_par l_perp)

so the exact isometry exists (a cone, or the plane) iff ``sin(phi) <= 1``.  ``sin(phi) = 1`` (flat) iff
``rho^2 = l_par l_perp`` iff ``tan^2(alpha) = l_perp / l_par``.

Paper formulas found wrong (the derivation above wins; the tests check each one from the pull-back):

* supplement eq. (S-progmetric): ``a_rtheta = -r (l_perp^2 - l_par^2) sin(2 alpha)`` is missing a factor
  1/2; correct: ``a_rtheta = r (l_par^2 - l_perp^2) sin(alpha) cos(alpha)`` (the sign agrees).
* the proto-radius constant: the paper's ``b = [1 - q cot(alpha)] / [q + cot^2(alpha)]`` misplaces the
  bracket; correct: ``b = (1 - q) cot(alpha) / (q + cot^2(alpha))`` (it vanishes for circles,
  ``alpha = pi/2``, and for ``l_par = l_perp``).  The rotation of the point at radius ``r`` is
  ``-b ln(r / r0)`` as the paper says (so the proto-radii are ``theta = theta0 + b ln(r / r0)``).
* the flat-spiral angle: the paper's ``alpha_c = arctan(1 / sqrt(l_par l_perp))`` is wrong unless
  ``l_perp = 1``; correct: ``alpha_c = arctan(sqrt(l_perp / l_par))``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from morphsim.geometry.align import rigid_align
from morphsim.theory.patterns import LCE, Circle, LogSpiral
from morphsim.base.checks import as_points, check_positive

__all__ = ["Cone", "cone", "flat_spiral_alpha", "TwoConeIsometry", "two_cone_isometry"]

_FLAT_TOL = 1e-12


# ----------------------------------------------------------------------------------------------
# single cone
# ----------------------------------------------------------------------------------------------
def _check_lce(material, name="material"):
    if not isinstance(material, LCE):
        raise ValueError(f"{name} = {material!r}: expected a morphsim.LCE (conical isometries are derived "
                         "for LCE log-spiral patterns)")
    return material


def cone_factors(alpha: float, material) -> tuple:
    """``(rho, rho_tilde, sin_phi, b)`` for a constant-``alpha`` pattern (derivation in the module doc)."""
    _check_lce(material)
    lp, lq = material.lambda_par, material.lambda_perp
    s, c = math.sin(alpha), math.cos(alpha)
    rho2 = lp ** 2 * s ** 2 + lq ** 2 * c ** 2
    rho = math.sqrt(rho2)
    rho_t = lp * lq / rho
    b = (lq ** 2 - lp ** 2) * s * c / rho2
    return rho, rho_t, rho2 / (lp * lq), b


@dataclass(frozen=True)
class Cone:
    """Conical (or flat) isometry of a constant-``alpha`` pattern (supplement section 3).

    Attributes
    ----------
    alpha : angle from ``e_r`` to the director (radians).
    center : the pattern centre (reference coordinates); it maps to the apex, the 3D origin.
    rho : base factor: the reference circle of radius ``r`` becomes a circle of radius ``rho r``.
    rho_tilde : slant factor: its points lie at distance ``rho_tilde r`` from the apex.
    sin_phi : ``rho / rho_tilde``; < 1 cone, = 1 flat, > 1 anticone (excess angle, no conical isometry).
    half_angle : angle between the cone axis and a generator (radians): ``arcsin(sin_phi)``; ``pi/2``
        when flat; ``None`` for an anticone.
    kind : ``"cone"``, ``"flat"`` or ``"anticone"``.
    twist_b : proto-radius constant ``b`` (dimensionless); the proto-radii (reference curves that become
        generators) are ``theta = theta0 + b ln(r / r0)``.
    r0 : radius of the reference circle that is not rotated (same unit as the points).
    up : ``True``: apex above the rest (``z <= 0`` elsewhere); ``False``: mirror image, apex below.
    """

    alpha: float
    center: tuple
    material: LCE
    rho: float
    rho_tilde: float
    sin_phi: float
    half_angle: Optional[float]
    kind: str
    twist_b: float
    r0: float = 1.0
    up: bool = True

    @property
    def angle_deficit(self) -> float:
        """``2 pi (1 - sin_phi)`` (radians): total Gaussian curvature concentrated at the apex
        (negative for an anticone: excess angle)."""
        return 2 * math.pi * (1.0 - self.sin_phi)

    @property
    def cot_phi(self) -> float:
        """``cot(half_angle)``: height gained per unit of base radius (0 when flat)."""
        if self.kind == "anticone":
            raise ValueError(f"sin_phi = {self.sin_phi!r} > 1: an anticone has no real half angle")
        return math.sqrt(max(1.0 / self.sin_phi ** 2 - 1.0, 0.0))

    def twist(self, r) -> np.ndarray:
        """Rotation about the cone axis (radians, anticlockwise seen from +z) of the reference circle of
        radius ``r``: ``-b ln(r / r0)``."""
        r = np.asarray(r, dtype=np.float64)
        with np.errstate(divide="ignore"):
            return -self.twist_b * np.log(r / self.r0)

    def map(self, points) -> np.ndarray:
        """Exact isometry ``y(x)``, ``(N, 3)`` (supplement eq. S-cone_deformation, corrected ``b``):

        ``y = rho r [cos T, sin T, -s cot(phi)]`` with ``T = theta - b ln(r / r0)``, ``(r, theta)`` polar
        coordinates about the centre, ``s = +1`` for ``up=True`` (apex on top, ``z <= 0``), ``-1`` else.
        The centre maps to the origin.  Raises ValueError for an anticone.
        """
        if self.kind == "anticone":
            raise ValueError(
                f"alpha = {self.alpha!r} with lambda_par = {self.material.lambda_par!r}, lambda_perp = "
                f"{self.material.lambda_perp!r} gives sin_phi = {self.sin_phi:.6g} > 1: an anticone (excess "
                "angle 2 pi (sin_phi - 1) at the centre); no conical isometry exists, only non-axisymmetric "
                "wrinkled (e-cone) ones.  Allowed: sin_phi <= 1")
        p = as_points(points) - np.asarray(self.center)
        r = np.hypot(p[:, 0], p[:, 1])
        th = np.arctan2(p[:, 1], p[:, 0])
        T = th + np.where(r > 0, self.twist(np.where(r > 0, r, 1.0)), 0.0)
        sgn = 1.0 if self.up else -1.0
        R = self.rho * r
        return np.stack([R * np.cos(T), R * np.sin(T), -sgn * self.cot_phi * R], axis=-1)

    def jacobian(self, points) -> np.ndarray:
        """Analytic ``dy/dx``, ``(N, 3, 2)`` (undefined at the apex)."""
        p = as_points(points) - np.asarray(self.center)
        r = np.hypot(p[:, 0], p[:, 1])
        th = np.arctan2(p[:, 1], p[:, 0])
        T = th + self.twist(r)
        sgn = 1.0 if self.up else -1.0
        e = np.stack([np.cos(T), np.sin(T), np.zeros_like(T)], -1)
        eT = np.stack([-np.sin(T), np.cos(T), np.zeros_like(T)], -1)
        ez = np.array([0.0, 0.0, -sgn * self.cot_phi])
        dy_dr = self.rho * (e + ez - self.twist_b * eT)
        dy_dth = self.rho * r[:, None] * eT
        er = np.stack([np.cos(th), np.sin(th)], -1)
        et = np.stack([-np.sin(th), np.cos(th)], -1)
        # d r / d x = e_r,  d theta / d x = e_theta / r
        return dy_dr[:, :, None] * er[:, None, :] + (dy_dth / r[:, None])[:, :, None] * et[:, None, :]


def _constant_alpha(pattern):
    if isinstance(pattern, LogSpiral):
        return float(pattern.alpha_const)
    raise ValueError(
        f"pattern = {pattern!r}: expected a constant-alpha pattern (morphsim.LogSpiral, Circle or Radial); "
        "patterns with varying alpha (Axisymmetric, Uniform, ...) do not actuate to cones")


def cone(pattern, material, r0: float = 1.0, up: bool = True) -> Cone:
    """Conical isometry of a constant-``alpha`` pattern (supplement section 3, corrected).

    Parameters
    ----------
    pattern : :class:`~morphsim.LogSpiral`, :class:`~morphsim.Circle` or :class:`~morphsim.Radial`.
    material : :class:`~morphsim.LCE`.
    r0 : reference radius (> 0) whose circle is not rotated by the twist.
    up : ``True``: apex above the rest of the surface (``z <= 0`` off the apex); ``False``: apex below.

    Returns a :class:`Cone` (also for anticones, whose ``map`` raises ValueError).
    """
    alpha = _constant_alpha(pattern)
    _check_lce(material)
    r0 = check_positive("r0", r0)
    if not isinstance(up, (bool, np.bool_)):
        raise ValueError(f"up = {up!r}: expected True (apex on top) or False (apex below)")
    rho, rho_t, sin_phi, b = cone_factors(alpha, material)
    if abs(sin_phi - 1.0) <= _FLAT_TOL:
        kind, half = "flat", math.pi / 2
    elif sin_phi < 1.0:
        kind, half = "cone", math.asin(sin_phi)
    else:
        kind, half = "anticone", None
    return Cone(alpha=alpha, center=tuple(float(v) for v in pattern.center), material=material, rho=rho,
                rho_tilde=rho_t, sin_phi=sin_phi, half_angle=half, kind=kind, twist_b=b, r0=r0,
                up=bool(up))


def flat_spiral_alpha(material) -> float:
    """The log-spiral angle ``alpha_c`` in (0, pi/2) whose pattern actuates flat (``sin_phi = 1``):
    ``alpha_c = arctan(sqrt(lambda_perp / lambda_par))`` (radians).

    The supplement (section 3) and section 4.3 print ``arctan(1 / sqrt(lambda_par lambda_perp))``, which is
    wrong unless ``lambda_perp = 1``: ``sin_phi = 1`` iff ``rho^2 = lambda_par lambda_perp`` iff
    ``(lambda_par - lambda_perp)(lambda_par sin^2 alpha - lambda_perp cos^2 alpha) = 0``.  ``-alpha_c`` is
    flat too.  Raises ValueError when ``lambda_par == lambda_perp`` (every pattern is then flat).
    """
    _check_lce(material)
    lp, lq = material.lambda_par, material.lambda_perp
    if abs(lp - lq) <= 1e-14 * max(lp, lq):
        raise ValueError(f"material: lambda_par = lambda_perp = {lp!r}: the actuation is isotropic, every "
                         "alpha actuates flat; allowed: lambda_par != lambda_perp")
    return math.atan(math.sqrt(lq / lp))


# ----------------------------------------------------------------------------------------------
# two circle patterns stitched along a twinning interface (section 3.1)
# ----------------------------------------------------------------------------------------------
@dataclass
class TwoConeIsometry:
    """Exact isometry of two circle patterns stitched along a twinning interface (section 3.1).

    Region 1 is mapped by ``cone1.map``, region 2 by ``rotation @ cone2.map(x) + translation``, so the
    apex of cone 1 is the 3D origin.  ``family``: ``"hyperbolic"`` or ``"elliptic"``.

    Region rule (:meth:`region_of`), with ``r_i = |x - center_i|``:

    * hyperbolic, interface branch ``r1 - r2 = k`` (``|k| < |c1 - c2|``): region 1 is ``r1 - r2 < k``
      (the side containing ``center1``), region 2 is ``r1 - r2 > k`` (the side containing ``center2``).
      The result is two cones of different heights (cone 2 is translated vertically by
      ``cot(phi) lambda_par k``) meeting in a crease.
    * elliptic, interface ``r1 + r2 = K``: region 2 is the **inside** (pattern 2 "caps": it supplies the
      tip), region 1 the outside (the flank of cone 1, whose own tip is cut away).  The cap is cone 2
      turned upside down (``up2 = not up1``): a cone with its tip replaced by an inverted tip.
      Swap the centres to swap the roles.
    """

    center1: np.ndarray
    center2: np.ndarray
    material: LCE
    family: str
    through: np.ndarray
    cone1: Cone
    cone2: Cone
    rotation: np.ndarray
    translation: np.ndarray
    interface_points: np.ndarray
    interface_mismatch: float
    level: float            # k (hyperbolic: r1 - r2) or K (elliptic: r1 + r2)
    candidates: dict = field(default_factory=dict)

    @property
    def up1(self) -> bool:
        return self.cone1.up

    @property
    def up2(self) -> bool:
        return self.cone2.up

    def _level_fn(self, points):
        p = as_points(points)
        r1 = np.hypot(*(p - self.center1).T)
        r2 = np.hypot(*(p - self.center2).T)
        return r1 - r2 if self.family == "hyperbolic" else r1 + r2

    def region_of(self, points) -> np.ndarray:
        """Region (1 or 2, int array) of each reference point, by the rule in the class docstring.
        Points exactly on the interface get region 1 (both maps agree there)."""
        f = self._level_fn(points)
        if self.family == "hyperbolic":
            return np.where(f <= self.level, 1, 2)
        return np.where(f >= self.level, 1, 2)

    def map(self, points, region=None) -> np.ndarray:
        """Assembled isometry, ``(N, 3)``.  ``region``: 1 or 2 per point (or a scalar); ``None`` uses
        :meth:`region_of`.  Each point is mapped with its region's cone (extended smoothly beyond the
        interface, which is useful for one-sided finite differences)."""
        p = as_points(points)
        if region is None:
            reg = self.region_of(p)
        else:
            reg = np.broadcast_to(np.asarray(region), (len(p),))
            bad = ~np.isin(reg, (1, 2))
            if np.any(bad):
                raise ValueError(f"region = {reg[bad][:3].tolist()}...: expected 1 or 2 per point")
        out = np.empty((len(p), 3))
        m1 = reg == 1
        if np.any(m1):
            out[m1] = self.cone1.map(p[m1])
        if np.any(~m1):
            out[~m1] = self.cone2.map(p[~m1]) @ self.rotation.T + self.translation
        return out

    def jacobian(self, points, region) -> np.ndarray:
        """``dy/dx`` of region ``region``'s map (1 or 2), ``(N, 3, 2)``."""
        if region == 1:
            return self.cone1.jacobian(points)
        if region == 2:
            return np.einsum("ij,njk->nik", self.rotation, self.cone2.jacobian(points))
        raise ValueError(f"region = {region!r}: expected 1 or 2")


def _elliptic_frame(c1, c2):
    m = 0.5 * (c1 + c2)
    d = c1 - c2
    f = 0.5 * np.linalg.norm(d)
    e1 = d / (2 * f)
    e2 = np.array([-e1[1], e1[0]])
    return m, f, e1, e2


def _elliptic_uv(p, c1, c2):
    """Elliptic coordinates ``x = m + f (cosh u cos v e1 + sinh u sin v e2)``, ``e1`` towards ``c1``:
    ``r1 = f (cosh u - cos v)``, ``r2 = f (cosh u + cos v)``."""
    m, f, e1, e2 = _elliptic_frame(c1, c2)
    r1 = np.linalg.norm(p - c1)
    r2 = np.linalg.norm(p - c2)
    ch = np.clip((r1 + r2) / (2 * f), 1.0, None)
    cv = np.clip((r2 - r1) / (2 * f), -1.0, 1.0)
    u = math.acosh(ch)
    v = math.acos(cv)
    if np.dot(p - m, e2) < 0:
        v = -v
    return u, v


def _interface_polyline(c1, c2, family, through, n_points, extent):
    m, f, e1, e2 = _elliptic_frame(c1, c2)
    u0, v0 = _elliptic_uv(through, c1, c2)
    if family == "hyperbolic":
        s = math.sin(abs(v0))
        if s < 1e-9:
            raise ValueError(f"through = {through.tolist()}: lies on the line through the centres outside the "
                             "segment between them, where the hyperbola degenerates to a ray; allowed: any "
                             "other point")
        v = abs(v0)
        # extent is the largest distance from the midpoint: |x - m|^2 = f^2 (cosh^2 u - sin^2 v)
        umax = math.acosh(math.sqrt((extent / f) ** 2 + s ** 2))
        u = np.linspace(-umax, umax, n_points)
        pts = m + f * (np.cosh(u)[:, None] * math.cos(v) * e1 + np.sinh(u)[:, None] * math.sin(v) * e2)
    else:
        if u0 < 1e-9:
            raise ValueError(f"through = {through.tolist()}: lies on the segment between the centres, where the "
                             "ellipse degenerates; allowed: any point off that segment")
        v = np.linspace(0.0, 2 * math.pi, n_points)
        pts = m + f * (math.cosh(u0) * np.cos(v)[:, None] * e1 + math.sinh(u0) * np.sin(v)[:, None] * e2)
        pts[-1] = pts[0]
    return pts


def two_cone_isometry(center1, center2, material, family: str, through, up1: bool = True,
                      up2: Optional[bool] = None, n_points: int = 401, extent: Optional[float] = None,
                      tol: float = 1e-9) -> TwoConeIsometry:
    """Exact isometry of two :class:`~morphsim.Circle` patterns (centres ``center1``, ``center2``) stitched
    along a twinning interface: a hyperbola branch (``family="hyperbolic"``) or an ellipse
    (``family="elliptic"``) with foci at the centres through the reference point ``through``
    (section 3.1; the interfaces are "conically consistent").

    Construction: each region is mapped by its pattern's exact cone (:func:`cone`, apex at the origin);
    cone 2 is then moved by the proper rigid motion (Kabsch fit) that best matches its interface images
    to cone 1's.  A candidate is *valid* when its mismatch is below ``tol`` (relative to the size of the
    interface image) and it does not fold back onto itself (at 7 samples the two half-sheets leave the
    crease in different directions: cosine of the dihedral angle < 1 - 1e-6).

    The crease image is a planar conic, so generically **both** orientations of cone 2 are valid: the
    second is the first with sheet 2 reflected through the crease plane (composed with ``z -> -z`` this
    is a proper rigid motion).  With ``up2=None`` the valid candidate with the smallest rotation angle is
    kept; that is the rotation-free placement (cone axes parallel, only a translation) described in
    section 3.1: ``up2 = up1`` for hyperbolic interfaces (two cones of different heights) and
    ``up2 = not up1`` for elliptic ones (a cone whose tip is replaced by an inverted tip of cone 2).
    Pass ``up2`` explicitly to get the other embedding (for the symmetric line ``r1 = r2`` the
    reflected one coincides with cone 1 and is rejected as folded).  ``.candidates`` records the
    mismatch, fold check and rotation angle of each orientation tried.  An explicit ``up2`` with no
    valid placement raises ValueError.

    ``n_points``: samples of the interface (``.interface_points``, ordered: increasing ``u`` along the
    hyperbola, anticlockwise around the ellipse with the first point repeated at the end); ``extent``:
    largest distance of hyperbola samples from the midpoint of the centres (default 4 x the half focal
    distance).  The region rule is documented in :class:`TwoConeIsometry`.
    """
    c1, c2, p, f, extent = _check_two_cone_args(center1, center2, material, family, through, up1, up2, n_points,
                                                extent)
    k1 = cone(Circle(tuple(c1)), material, up=bool(up1))
    if k1.kind == "anticone":
        raise ValueError(f"material: lambda_par = {material.lambda_par!r} > lambda_perp = "
                         f"{material.lambda_perp!r}: circle patterns actuate to anticones (sin_phi = "
                         f"{k1.sin_phi:.6g} > 1) with no conical isometry; allowed: lambda_par <= lambda_perp")
    pts = _interface_polyline(c1, c2, family, p, int(n_points), extent)
    r1 = np.hypot(*(pts - c1).T)
    r2 = np.hypot(*(pts - c2).T)
    level = float(np.mean(r1 - r2) if family == "hyperbolic" else np.mean(r1 + r2))
    Y1 = k1.map(pts)
    scale = max(1.0, float(np.abs(Y1).max()))

    # reference tangents / normals at a few samples, to check for folding back
    n_pts = len(pts) - 1 if family == "elliptic" else len(pts)
    idx = np.unique(np.linspace(1, n_pts - 2, 7).round().astype(int))
    tan = pts[idx + 1] - pts[idx - 1]
    tan /= np.linalg.norm(tan, axis=1)[:, None]
    nrm = np.stack([-tan[:, 1], tan[:, 0]], 1)

    candidates = {}
    valid = []
    for u2 in ([bool(up2)] if up2 is not None else [bool(up1), not bool(up1)]):
        k2 = cone(Circle(tuple(c2)), material, up=u2)
        R, t, _ = rigid_align(k2.map(pts), Y1)
        Y2 = k2.map(pts) @ R.T + t
        mis = float(np.max(np.linalg.norm(Y2 - Y1, axis=1)))
        iso = TwoConeIsometry(center1=c1, center2=c2, material=material, family=family, through=p, cone1=k1,
                              cone2=k2, rotation=R, translation=t, interface_points=pts,
                              interface_mismatch=mis, level=level)
        cosd = _crease_dihedral_cos(iso, pts[idx], tan, nrm, 1e-4 * f)
        folded = bool(np.any(cosd > 1.0 - 1e-6))
        angle = float(math.acos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
        candidates[u2] = {"mismatch": mis, "folded": folded, "max_cos_dihedral": float(cosd.max()),
                          "rotation_angle": angle}
        if mis <= tol * scale and not folded:
            valid.append((angle, iso))
    if not valid:
        raise ValueError(
            f"up1 = {up1!r}, up2 = {up2!r}: no consistent rigid placement of cone 2 (mismatch / fold-back per "
            f"up2 choice: {candidates}); allowed: up2=None to choose automatically")
    best = min(valid, key=lambda ai: ai[0])[1]
    best.candidates = candidates
    return best


def _check_two_cone_args(center1, center2, material, family, through, up1, up2, n_points, extent):
    """Validated ``(c1, c2, through, half focal distance, extent)`` of :func:`two_cone_isometry`."""
    c1 = np.asarray(center1, float).reshape(-1)
    c2 = np.asarray(center2, float).reshape(-1)
    for nm, c, raw in (("center1", c1, center1), ("center2", c2, center2)):
        if c.shape != (2,) or not np.all(np.isfinite(c)):
            raise ValueError(f"{nm} = {raw!r}: expected two finite coordinates (x, y)")
    if np.linalg.norm(c1 - c2) == 0:
        raise ValueError(f"center1 = center2 = {c1.tolist()}: the centres must differ (foci of the interface)")
    _check_lce(material)
    if family not in ("hyperbolic", "elliptic"):
        raise ValueError(f"family = {family!r}: expected 'hyperbolic' or 'elliptic'")
    p = np.asarray(through, float).reshape(-1)
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise ValueError(f"through = {through!r}: expected two finite coordinates (x, y)")
    if not isinstance(n_points, (int, np.integer)) or n_points < 3:
        raise ValueError(f"n_points = {n_points!r}: expected an integer >= 3")
    f = 0.5 * np.linalg.norm(c1 - c2)
    extent = 4.0 * f if extent is None else check_positive("extent", extent)
    if not isinstance(up1, (bool, np.bool_)):
        raise ValueError(f"up1 = {up1!r}: expected True (apex of cone 1 on top) or False")
    if up2 is not None and not isinstance(up2, (bool, np.bool_)):
        raise ValueError(f"up2 = {up2!r}: expected True, False or None (choose automatically)")

    return c1, c2, p, f, extent


def _crease_dihedral_cos(iso, pts, tan, nrm, h) -> np.ndarray:
    """Cosine of the angle between the two half-sheets leaving the crease at ``pts`` (reference tangents
    ``tan``, normals ``nrm``): the images of a step ``h`` into each region, projected normal to the crease
    image; 1 where the sheet folds back onto itself."""
    side = iso.region_of(pts + h * nrm)
    step1 = np.where((side == 1)[:, None], nrm, -nrm)
    J1 = iso.jacobian(pts, 1)
    J2 = iso.jacobian(pts, 2)
    T3 = np.einsum("nij,nj->ni", J1, tan)
    T3 /= np.linalg.norm(T3, axis=1)[:, None]
    w1 = np.einsum("nij,nj->ni", J1, step1)
    w2 = np.einsum("nij,nj->ni", J2, -step1)
    w1 -= T3 * np.sum(w1 * T3, 1)[:, None]
    w2 -= T3 * np.sum(w2 * T3, 1)[:, None]
    return np.sum(w1 * w2, 1) / (np.linalg.norm(w1, axis=1) * np.linalg.norm(w2, axis=1))
