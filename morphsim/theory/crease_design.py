"""Crease design: the twinned pair of log-spiral (or circle) patterns whose crease carries a target total
Gaussian curvature, or a target curvature profile, along the interface.

Configuration (the paper's standard one, section 4.3): pattern A, angle ``alpha``, centred at ``(-c, 0)``,
fills ``x < 0``; pattern B, angle ``-alpha``, centred at ``(c, 0)``, fills ``x > 0``; they are mirror images,
so the axis ``x = 0`` is a twinning interface (the ``bisector`` family) for every ``alpha``.  ``c`` (the
half-spacing of the centres) is fixed or free.  ``alpha = pi/2`` is the pair of circle patterns.

The crease curvature per unit reference length is :func:`morphsim.crease_gc` (eq. 4.5 with the sign of the
``xi'`` term corrected; equal to eq. 4.9 here, checked in the tests), with A on the left of the upward
traversal; the target is its integral over the segment ``|y| <= half_length`` of the interface (radians).
Swapping ``alpha -> -alpha`` mirrors the sheet in the x axis, so the total over a symmetric segment is
even in ``alpha``: the design returns ``alpha > 0``.

``cones_only`` (default) keeps ``|alpha|`` at or above the flat-spiral angle (:func:`morphsim.flat_spiral_alpha`),
where each pattern makes a cone; below it each centre is an anticone (excess angle), which buckles into
wrinkled e-cones, not a clean reference.  Lengths in the scene's unit, angles in radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np
from scipy.optimize import brentq, least_squares

from morphsim.theory.cones import flat_spiral_alpha
from morphsim.theory.curvature import crease_gc, total_gc
from morphsim.theory.patterns import LCE, LogSpiral
from morphsim.base.checks import check_positive
from morphsim.base.errors import CreaseDesignError

__all__ = ["CreaseDesign", "crease", "crease_profile_of", "crease_total"]

_SAMPLES = 401
_GRID = 91




def _segment(half_length: float, n: int = _SAMPLES) -> np.ndarray:
    y = np.linspace(-half_length, half_length, n)
    return np.stack([np.zeros_like(y), y], -1)


def crease_profile_of(alpha: float, spacing: float, material: LCE, y) -> np.ndarray:
    """``dOmega/dl`` (rad / length) at heights ``y`` (an increasing array of >= 3 values) of the interface
    ``x = 0`` between spirals ``alpha`` at ``(-c, 0)`` and ``-alpha`` at ``(c, 0)`` (:func:`morphsim.crease_gc`)."""
    y = np.asarray(y, float)
    P = np.stack([np.zeros_like(y), y], -1)
    return crease_gc(LogSpiral(alpha, (-spacing, 0.0)), LogSpiral(-alpha, (spacing, 0.0)), material, P,
                     kind="twinning")[1]


def crease_total(alpha: float, spacing: float, material: LCE, y0: float, y1: float) -> float:
    """Total crease curvature (radians) on ``y0 <= y <= y1`` of the interface (trapezoid rule on 401 points of
    the spline-interpolated crease_gc; error ~1e-6 rad)."""
    y = np.linspace(y0, y1, _SAMPLES)
    return total_gc(y, crease_profile_of(alpha, spacing, material, y))


@dataclass
class CreaseDesign:
    """A designed twinned pair: ``alpha`` (A at ``(-spacing, 0)``; B has ``-alpha`` at ``(spacing, 0)``),
    ``spacing`` (``c``), the segment ``|y| <= half_length``, the achieved ``total`` (radians) against
    ``target`` (a total, or None for a profile target), ``reachable`` ``(min, max)`` of the total over the
    allowed angles at this spacing, ``residual`` (profile targets: rms of the fit, rad / length; 0 for a
    total), ``why`` (text: how it was found, or why the target is not met exactly)."""

    material: LCE
    alpha: float
    spacing: float
    half_length: float
    total: float
    target: Optional[float]
    reachable: Tuple[float, float]
    alpha_range: Tuple[float, float]
    residual: float = 0.0
    why: str = ""
    roots: List[float] = field(default_factory=list)

    @property
    def patterns(self):
        return (LogSpiral(self.alpha, (-self.spacing, 0.0)), LogSpiral(-self.alpha, (self.spacing, 0.0)))

    def profile(self, y) -> np.ndarray:
        return crease_profile_of(self.alpha, self.spacing, self.material, y)

    def scene(self, name: str, disc_radius: float = 1.0, edge: float = 0.02, thickness: float = 0.005,
              solver: Optional[dict] = None) -> dict:
        """The scene mapping (for :func:`morphsim.load_scene`) of this pair on a disc, both tips buckled up."""
        m = {"lambda_par": self.material.lambda_par, "thickness": thickness}
        if abs(self.material.lambda_perp - self.material.lambda_par ** -0.5) > 1e-15:
            m["lambda_perp"] = self.material.lambda_perp
        r = float(disc_radius)
        return {"name": name, "material": m, "domain": {"disc": {"radius": r}}, "mesh": {"edge": edge},
                "patterns": {"A": {"kind": "log_spiral", "center": [-self.spacing, 0.0], "alpha": float(self.alpha),
                                   "buckle": "up"},
                             "B": {"kind": "log_spiral", "center": [self.spacing, 0.0], "alpha": -float(self.alpha),
                                   "buckle": "up"}},
                "interfaces": [{"between": ["A", "B"], "family": "bisector", "through": [0.0, 0.0]}],
                "regions": {"A": [-0.5 * (r + self.spacing), 0.0], "B": [0.5 * (r + self.spacing), 0.0]},
                "solver": dict(solver or {"precision": "f64"}), "output": {"record": False}}


def _alpha_range(material, cones_only):
    lo = flat_spiral_alpha(material) if cones_only else 0.0
    return lo, math.pi / 2


def _totals(grid, spacing, material, L):
    return np.array([crease_total(a, spacing, material, -L, L) for a in grid])


def crease(material: LCE, total: Optional[float] = None, profile=None, half_length: float = 0.6,
           spacing: Optional[float] = 0.4, spacing_range: Tuple[float, float] = (0.15, 0.9), cones_only: bool = True,
           path: str = "crease") -> CreaseDesign:
    """Design the twinned pair (module doc) for a target ``total`` crease curvature (radians) on ``|y| <=
    half_length``, or a target ``profile``: ``(N, 2)`` samples ``(y, dOmega/dl)`` (rad / length), fitted by
    least squares over ``alpha`` (and the spacing when ``spacing`` is None, within ``spacing_range``).

    A total: roots of ``total(alpha) - target`` by brentq on the sign changes of a 91-point scan of the
    allowed angles; with ``spacing`` None the spacing is scanned too (the reachable one nearest 0.4 is kept).
    Raises :class:`CreaseDesignError` with the reachable range when no allowed pair reaches the target.
    """
    if not isinstance(material, LCE):
        raise CreaseDesignError(f"material = {material!r}: expected a morphsim.LCE")
    L = check_positive(f"{path}.half_length", half_length)
    if (total is None) == (profile is None):
        raise CreaseDesignError(f"{path}: give exactly one of total (radians) or profile ((y, dOmega/dl) samples)")
    a_lo, a_hi = _alpha_range(material, cones_only)
    grid = np.linspace(a_lo, a_hi, _GRID)
    where = "cone-making angles" if cones_only else "angles"
    if total is not None:
        try:
            target = float(total)
        except (TypeError, ValueError):
            target = math.nan
        if not math.isfinite(target):
            raise CreaseDesignError(f"{path}.total = {total!r}: expected a finite number (radians)")
        spacings = [check_positive(f"{path}.spacing", spacing)] if spacing is not None else \
            sorted(np.linspace(*spacing_range, 16), key=lambda c: abs(c - 0.4))
        ranges = []
        for c in spacings:
            T = _totals(grid, c, material, L)
            ranges.append((c, float(T.min()), float(T.max())))
            s = np.sign(T - target)
            idx = np.nonzero(s[:-1] * s[1:] <= 0)[0]
            if not len(idx):
                continue
            roots = []
            for i in idx:
                g = lambda a: crease_total(a, c, material, -L, L) - target
                if g(grid[i]) == 0:
                    roots.append(float(grid[i]))
                elif g(grid[i + 1]) != 0:
                    roots.append(brentq(g, grid[i], grid[i + 1], xtol=1e-13))
            roots = sorted(set(round(r, 12) for r in roots))
            a = roots[-1]
            return CreaseDesign(material, a, float(c), L, crease_total(a, c, material, -L, L), target,
                                (float(T.min()), float(T.max())), (a_lo, a_hi), 0.0,
                                f"brentq on total(alpha) = {target:g} rad at spacing {c:g} (roots {roots})", roots)
        lo = min(r[1] for r in ranges)
        hi = max(r[2] for r in ranges)
        sp = (f"spacing {spacings[0]:g}" if spacing is not None else
              f"any spacing in [{spacing_range[0]:g}, {spacing_range[1]:g}]")
        raise CreaseDesignError(
            f"{path}.total = {target:g}: not reachable by twinned log-spiral pairs (alpha, -alpha) with "
            f"{where} (|alpha| in [{a_lo:.4g}, {a_hi:.4g}]), {sp} and lambda_par {material.lambda_par:g}: their crease "
            f"carries between {lo:.4g} and {hi:.4g} rad on |y| <= {L:g}" +
            ("; free the spacing (spacing: null)" if spacing is not None else "") +
            ("; or allow anticone centres (cones_only: false)" if cones_only else ""))
    # a target profile
    prof = np.asarray(profile, dtype=float)
    if prof.ndim != 2 or prof.shape[1] != 2 or len(prof) < 3 or not np.all(np.isfinite(prof)):
        raise CreaseDesignError(f"{path}.profile: expected an (N, 2) array of finite (y, dOmega/dl) samples, N >= 3")
    y, target_f = prof[:, 0], prof[:, 1]
    if np.any(np.diff(y) <= 0):
        raise CreaseDesignError(f"{path}.profile: the heights y must increase strictly")
    free_c = spacing is None
    c0 = 0.4 if free_c else check_positive(f"{path}.spacing", spacing)

    def resid(v):
        a, c = (v[0], v[1]) if free_c else (v[0], c0)
        return crease_profile_of(a, c, material, y) - target_f

    best = None
    for a_start in np.linspace(a_lo, a_hi, 7)[1:-1]:
        x0 = [a_start, c0] if free_c else [a_start]
        lb = [a_lo, spacing_range[0]] if free_c else [a_lo]
        ub = [a_hi, spacing_range[1]] if free_c else [a_hi]
        sol = least_squares(resid, x0, bounds=(lb, ub), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if best is None or sol.cost < best.cost:
            best = sol
    a = float(best.x[0])
    c = float(best.x[1]) if free_c else c0
    rms = float(np.sqrt(np.mean(resid(best.x) ** 2)))
    scale = float(np.sqrt(np.mean(target_f ** 2)))
    T = _totals(grid, c, material, L)
    exact = rms <= 1e-6 * max(scale, 1e-12)
    why = (f"least squares over alpha{' and the spacing' if free_c else ''}: rms residual {rms:.3g} rad/length "
           f"({rms / max(scale, 1e-300):.3g} of the target's rms)")
    if not exact:
        why += ("; not reachable exactly: the closest twinned pair" +
                (" hits a bound of alpha or the spacing" if np.any(best.active_mask != 0) else
                 " leaves this residual (the family has only "
                 f"{2 if free_c else 1} parameter{'s' if free_c else ''})"))
    return CreaseDesign(material, a, c, L, crease_total(a, c, material, -L, L), None,
                        (float(T.min()), float(T.max())), (a_lo, a_hi), rms, why)




