"""Director patterns, active materials, spontaneous deformations and metrics (paper section 2, eq. 2.1-2.2, 4.6).

Conventions
-----------
* Points are ``(N, 2)`` float64 arrays in the flat reference plane, in the scene's length unit.
* Angles are in radians.  For axisymmetric patterns ``alpha`` is measured from the radial direction
  ``e_r`` (about the pattern's own centre) to the director, anticlockwise:
  ``n = cos(alpha) e_r + sin(alpha) e_theta``.
* The director angle ``psi`` is the absolute angle of ``n`` from the x axis; ``n`` and ``-n`` are the
  same nematic state, so every quantity built here is invariant under ``n -> -n``.
* Bend and splay vectors (eq. 4.6): ``b = (curl n) n_perp``, ``s = (div n) n`` with the 2D scalar curl
  ``curl n = d_x n_y - d_y n_x`` and ``n_perp = R(pi/2) n``.  With ``n = (cos psi, sin psi)`` these are
  ``b = (n . grad psi) n_perp`` and ``s = (n_perp . grad psi) n``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np
from morphsim.base.checks import as_points, check_positive

__all__ = ["LCE", "Gel", "PassiveMaterial", "Uniform", "Circle", "Radial", "LogSpiral", "Axisymmetric",
           "Passive", "Isotropic", "Field", "metric", "spontaneous_deformation"]






def _center(center, name="center") -> np.ndarray:
    c = np.asarray(center, dtype=np.float64).reshape(-1)
    if c.shape != (2,) or not np.all(np.isfinite(c)):
        raise ValueError(f"{name} = {center!r}: expected two finite coordinates (x, y)")
    return c


# ----------------------------------------------------------------------------------------------
# materials
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LCE:
    """Liquid crystal elastomer: stretch ``lambda_par`` along the director, ``lambda_perp`` across it.

    ``lambda_perp`` defaults to ``lambda_par ** -0.5`` (incompressible, area-preserving in 3D).
    """

    lambda_par: float
    lambda_perp: Optional[float] = None

    def __post_init__(self):
        lp = check_positive("lambda_par", self.lambda_par)
        object.__setattr__(self, "lambda_par", lp)
        if self.lambda_perp is None:
            object.__setattr__(self, "lambda_perp", lp ** -0.5)
        else:
            object.__setattr__(self, "lambda_perp", check_positive("lambda_perp", self.lambda_perp))


@dataclass(frozen=True)
class Gel:
    """Isotropic swelling gel: ``U = lambda(x) I``; ``lam`` is a positive number or a function of points."""

    lam: Union[float, Callable[[np.ndarray], np.ndarray]]

    def __post_init__(self):
        if not callable(self.lam):
            object.__setattr__(self, "lam", check_positive("lam", self.lam))

    def stretch(self, points) -> np.ndarray:
        p = as_points(points)
        if callable(self.lam):
            v = np.broadcast_to(np.asarray(self.lam(p), dtype=np.float64), (len(p),)).copy()
            if np.any(~np.isfinite(v)) or np.any(v <= 0):
                raise ValueError("lam(points): the gel stretch must be finite and > 0 at every point")
            return v
        return np.full(len(p), self.lam)


@dataclass(frozen=True)
class PassiveMaterial:
    """Passive material: no spontaneous deformation, ``U = I``."""


# ----------------------------------------------------------------------------------------------
# director patterns
# ----------------------------------------------------------------------------------------------
class Pattern:
    """Base class of director patterns.  Subclasses give ``angle(points)`` and ``angle_gradient(points)``."""

    def angle(self, points) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def angle_gradient(self, points) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def director(self, points) -> np.ndarray:
        """Unit director ``n`` at each point, ``(N, 2)``."""
        psi = self.angle(points)
        return np.stack([np.cos(psi), np.sin(psi)], axis=-1)

    def director_perp(self, points) -> np.ndarray:
        """``n_perp = R(pi/2) n``, ``(N, 2)``."""
        psi = self.angle(points)
        return np.stack([-np.sin(psi), np.cos(psi)], axis=-1)

    def bend(self, points) -> np.ndarray:
        """Bend vector ``b = (curl n) n_perp`` (eq. 4.6), ``(N, 2)``, units 1/length."""
        g = self.angle_gradient(points)
        n = self.director(points)
        return np.sum(n * g, axis=-1)[:, None] * self.director_perp(points)

    def splay(self, points) -> np.ndarray:
        """Splay vector ``s = (div n) n`` (eq. 4.6), ``(N, 2)``, units 1/length."""
        g = self.angle_gradient(points)
        n = self.director(points)
        return np.sum(self.director_perp(points) * g, axis=-1)[:, None] * n

    @property
    def centers(self) -> list:
        """Singular points of the pattern (centres), as a list of (2,) arrays."""
        return []


@dataclass(frozen=True)
class Uniform(Pattern):
    """Uniform director at absolute angle ``theta`` (radians, from the x axis)."""

    theta: float = 0.0

    def angle(self, points) -> np.ndarray:
        return np.full(len(as_points(points)), float(self.theta))

    def angle_gradient(self, points) -> np.ndarray:
        return np.zeros((len(as_points(points)), 2))


@dataclass(frozen=True)
class Axisymmetric(Pattern):
    """Rotationally symmetric pattern: ``n = cos(alpha(r)) e_r + sin(alpha(r)) e_theta`` about ``center``.

    ``alpha_of_r`` maps an array of radii to angles (radians).  ``dalpha_dr`` (optional) is its
    derivative; without it the derivative is a central finite difference (relative step 1e-6), so
    bend and splay are then numerical.
    """

    alpha_of_r: Callable[[np.ndarray], np.ndarray]
    center: Sequence[float] = (0.0, 0.0)
    dalpha_dr: Optional[Callable[[np.ndarray], np.ndarray]] = None

    def __post_init__(self):
        if not callable(self.alpha_of_r):
            raise ValueError(f"alpha_of_r = {self.alpha_of_r!r}: expected a function of the radius r")
        object.__setattr__(self, "center", tuple(_center(self.center)))

    # polar coordinates about the centre
    def _polar(self, points):
        p = as_points(points) - np.asarray(self.center)
        r = np.hypot(p[:, 0], p[:, 1])
        th = np.arctan2(p[:, 1], p[:, 0])
        return p, r, th

    def alpha(self, r) -> np.ndarray:
        r = np.asarray(r, dtype=np.float64)
        return np.broadcast_to(np.asarray(self.alpha_of_r(r), dtype=np.float64), r.shape).copy()

    def dalpha(self, r) -> np.ndarray:
        r = np.asarray(r, dtype=np.float64)
        if self.dalpha_dr is not None:
            return np.broadcast_to(np.asarray(self.dalpha_dr(r), dtype=np.float64), r.shape).copy()
        step = 1e-6 * np.maximum(np.abs(r), 1e-3)
        return (self.alpha(r + step) - self.alpha(np.maximum(r - step, 0.0))) / (
            r + step - np.maximum(r - step, 0.0))

    def angle(self, points) -> np.ndarray:
        _, r, th = self._polar(points)
        return th + self.alpha(r)

    def angle_gradient(self, points) -> np.ndarray:
        """``grad psi = e_theta / r + alpha'(r) e_r``; infinite at the centre (returned as NaN there)."""
        _, r, th = self._polar(points)
        er = np.stack([np.cos(th), np.sin(th)], axis=-1)
        et = np.stack([-np.sin(th), np.cos(th)], axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = et / r[:, None] + self.dalpha(r)[:, None] * er
        g[r == 0] = np.nan
        return g

    @property
    def centers(self) -> list:
        return [np.asarray(self.center)]


class LogSpiral(Axisymmetric):
    """Constant-alpha log-spiral pattern (alpha in radians from ``e_r`` to the director)."""

    def __init__(self, alpha: float, center=(0.0, 0.0)):
        try:
            a = float(alpha)
        except (TypeError, ValueError):
            raise ValueError(f"alpha = {alpha!r}: expected an angle in radians") from None
        if not math.isfinite(a):
            raise ValueError(f"alpha = {alpha!r}: must be a finite angle in radians")
        object.__setattr__(self, "alpha_const", a)
        super().__init__(alpha_of_r=lambda r, a=a: np.full(np.shape(r), a),
                         center=center, dalpha_dr=lambda r: np.zeros(np.shape(r)))

    def __repr__(self):
        return f"{type(self).__name__}(alpha={self.alpha_const!r}, center={self.center!r})"

    def __eq__(self, other):
        return type(self) is type(other) and self.alpha_const == other.alpha_const and self.center == other.center

    def __hash__(self):
        return hash((type(self).__name__, self.alpha_const, self.center))


class Circle(LogSpiral):
    """Concentric circles about ``center`` (alpha = pi/2): actuates to a cone."""

    def __init__(self, center=(0.0, 0.0)):
        super().__init__(math.pi / 2, center)

    def __repr__(self):
        return f"Circle(center={self.center!r})"


class Radial(LogSpiral):
    """Radial director about ``center`` (alpha = 0): actuates to an anticone."""

    def __init__(self, center=(0.0, 0.0)):
        super().__init__(0.0, center)

    def __repr__(self):
        return f"Radial(center={self.center!r})"


@dataclass(frozen=True)
class Field(Pattern):
    """A director field given by its absolute angle ``angle_of_xy(x, y)`` (radians from the x axis, a
    vectorised function of the reference coordinates), with an optional ``center`` (a point the scene
    makes a mesh vertex and lifts first; ``None``: no singular point).  The angle gradient, and so bend and
    splay, are central finite differences (step ``1e-6`` of the coordinates' scale, at least 1e-6)."""

    angle_of_xy: Callable[[np.ndarray, np.ndarray], np.ndarray]
    center: Optional[Sequence[float]] = None

    def __post_init__(self):
        if not callable(self.angle_of_xy):
            raise ValueError(f"angle_of_xy = {self.angle_of_xy!r}: expected a function of x and y")
        if self.center is not None:
            object.__setattr__(self, "center", tuple(_center(self.center)))

    def angle(self, points) -> np.ndarray:
        p = as_points(points)
        return np.broadcast_to(np.asarray(self.angle_of_xy(p[:, 0], p[:, 1]), dtype=np.float64), len(p)).copy()

    def angle_gradient(self, points) -> np.ndarray:
        p = as_points(points)
        h = 1e-6 * np.maximum(np.abs(p), 1.0)
        g = np.empty_like(p)
        for k in range(2):
            e = np.zeros_like(p)
            e[:, k] = h[:, k]
            g[:, k] = (self.angle(p + e) - self.angle(p - e)) / (2.0 * h[:, k])
        return g

    @property
    def centers(self) -> list:
        return [] if self.center is None else [np.asarray(self.center)]


@dataclass(frozen=True)
class Passive(Pattern):
    """A region of passive material (``U = I`` whatever the sheet's active material).  No director."""

    def angle(self, points) -> np.ndarray:
        return np.full(len(as_points(points)), np.nan)

    def angle_gradient(self, points) -> np.ndarray:
        return np.full((len(as_points(points)), 2), np.nan)


@dataclass(frozen=True)
class Isotropic(Pattern):
    """A region without a director: its material (a :class:`Gel`, or passive) sets ``U``.  ``center`` is
    the origin of the radius ``r`` in a scene's swelling expression; it is no singular point (no mesh
    vertex, no blunted zone, no bump of its own)."""

    center: Sequence[float] = (0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "center", tuple(_center(self.center)))

    def angle(self, points) -> np.ndarray:
        return np.full(len(as_points(points)), np.nan)

    def angle_gradient(self, points) -> np.ndarray:
        return np.full((len(as_points(points)), 2), np.nan)


# ----------------------------------------------------------------------------------------------
# spontaneous deformation and metric
# ----------------------------------------------------------------------------------------------
def _check_material(material):
    if not isinstance(material, (LCE, Gel, PassiveMaterial)):
        raise ValueError(f"material = {material!r}: expected morphsim.LCE, morphsim.Gel or morphsim.PassiveMaterial")


def spontaneous_deformation(pattern, material, points) -> np.ndarray:
    """``U(x)`` (eq. 2.1), ``(N, 2, 2)``: ``lambda_par n n + lambda_perp n_perp n_perp`` for an LCE,
    ``lambda(x) I`` for a gel, ``I`` for passive material or a :class:`Passive` region."""
    p = as_points(points)
    _check_material(material)
    eye = np.broadcast_to(np.eye(2), (len(p), 2, 2)).copy()
    if isinstance(pattern, Passive) or isinstance(material, PassiveMaterial):
        return eye
    if isinstance(material, Gel):
        return material.stretch(p)[:, None, None] * eye
    if not isinstance(pattern, Pattern):
        raise ValueError(f"pattern = {pattern!r}: expected a morphsim pattern (Circle, Radial, LogSpiral, ...)")
    if isinstance(pattern, Isotropic):
        raise ValueError(f"pattern = {pattern!r} has no director: its material must be a Gel or passive, not {material!r}")
    n = pattern.director(p)
    m = pattern.director_perp(p)
    return (material.lambda_par * n[:, :, None] * n[:, None, :]
            + material.lambda_perp * m[:, :, None] * m[:, None, :])


def metric(pattern, material, points) -> np.ndarray:
    """Programmed (actuated) metric ``a(x) = U^T U`` (eq. 2.2), ``(N, 2, 2)``, in reference coordinates.  A
    pattern that carries its own metric (``programmed_metric(material, points)``, e.g. a data file's cells,
    :class:`morphsim.io.data.CellPattern`) gives it."""
    own = getattr(pattern, "programmed_metric", None)
    if own is not None:
        return np.asarray(own(material, as_points(points)), dtype=np.float64)
    U = spontaneous_deformation(pattern, material, points)
    return np.einsum("nki,nkj->nij", U, U)
