"""Multilevel start (``solver.coarse``): the dynamic ramp on the coarsest of a few coarser meshes of the same
sheet and the Newton finish there, then the shape carried onto each finer mesh in turn for its Newton finish,
the scene's mesh last.

Why.  With ``finish: newton`` on the scene's mesh the ramp (0.1 bending periods, at least 2000 explicit
steps) and the Newton iterations from its end are the whole run.  On a mesh of f times the edge the
ramp has its (at least 2000) steps on 1/f^2 of the triangles, and a Newton iteration costs about as much
less; carried onto the scene's mesh (linear interpolation in the reference plane,
:func:`morphsim.io.restart.interpolate_shape`) the shape needs few iterations (measured before this
module, as two runs: spirals.yaml 9 iterations from the carried shape against 48 from the ramp's end,
to the same minimum).  Dynamic relaxation still carries the sheet from flat to actuated and picks the
branch, on the coarsest mesh, and the recording shows it.

Levels.  ``solver.coarse: auto`` (default): with ``F = sqrt(triangles / COARSE_TRIANGLES)``, one coarse level
of ``F`` times ``mesh.edge`` up to ``F = COARSE_FACTOR``; beyond, levels of 3, 9, 27 ... times the edge up to
F, and the coarsest at F times the edge where that is 1.5 times the largest power or more, so that the ramp
runs on about ``COARSE_TRIANGLES`` triangles and each level's edge is at most 3 times the next one's; none
where ``F < COARSE_MIN_FACTOR`` (a smaller scene's own ramp is cheap).  Measured (AMD EPYC, 2 cores, the cone
at lambda_par 0.85, h 0.004): at edge 0.007 (161,462 triangles, F = 8.9) one coarse level of 3 edges (17,960
triangles) took 31 Newton iterations there and 47 on the scene's mesh, 305 s; levels of 8.9 and 3 edges 6, 11
and 10, 66 s, the same energy to 10 digits; at edge 0.01 (F = 6.3) both 36 s.  ``off`` ramps on the scene's
mesh; a number is the one coarse level's edge length.  Only with ``finish: newton``, a ramp from flat (not
``ramp_steps: 0``) and no ``--start``.  Units: the scene's lengths.

Thickness.  A coarse level's sheet is at least ``edge / LEVEL_EDGE_H`` thick (:meth:`Model.thickened`: the
springs, membrane and mass scale with h, the hinges with h^3; the programmed metric and curvature are the
sheet's own), so thin sheets keep their coarse levels: a mesh cannot bend on a scale below its edge, and a
coarse mesh of a thin sheet lands in a crumpled state its finer meshes do not carry (measured before this
rule, when the coarse edge was capped at 10 thicknesses instead: scenes/stability/thin.yaml, h 0.001,
ramped at 63 h, did not converge from the carried shape in 300 iterations; h 0.002 sheets at edge 0.02 got
no coarse level and spirals.yaml ramped on its own mesh, then Newton crept for 300 iterations without
converging).  With loads or contact, whose balance with bending depends on the thickness (a weight
deflects a sheet as 1/h^2), the coarse levels keep the sheet's thickness and the coarse edge stays within
``LEVEL_EDGE_H`` thicknesses.  Where a level of ``LEVEL_EDGE_H`` thicknesses is from ``COARSE_MIN_FACTOR`` to
``COARSE_FACTOR`` times the scene's edge and below the coarsest (F at least ``COARSE_MIN_FACTOR`` times it), it
is the finest coarse level (the others 3, 9 ... times it, the coarsest at F), so the
shape carried onto the scene's mesh is the scene's sheet's own equilibrium: a strongly actuated sheet's shape
depends on its thickness.  Measured (AMD EPYC, 2 cores): the off-centre spiral at lambda_par 0.45, h 0.002,
edge 0.01 (55,335 triangles, neo-Hookean), levels 0.053 (2.63 times as thick) and 0.03 (1.5 times): the scene
mesh's Newton from the 0.03 shape crept (the fixed step cap, then uncapped steps of ~0.005, the energy falling
1e-10 a step, not converged in 150 iterations); levels 0.053 and 0.02 (its own thickness): 77 Newton
iterations there and 34 on the scene's mesh, 73 s.

Measured (Intel Xeon, 2 cores, Warp, recording on, in one process, the two-level start): cone.yaml (19,655
triangles) 4.4-4.7 s at f = 2, 3.8 s at f = 3 (2,179 coarse triangles; 6 fine Newton iterations), 4.7 s at
f = 4 (11); spirals.yaml 6.8 / 5.3 / 5.5 s (fine iterations 7 / 9 / 11); the same energies to 9 digits.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import List, Optional

import numpy as np

__all__ = ["Level", "coarse_levels", "auto_factors", "thickens", "coarse_scene", "ramp_fits", "carry_shape",
           "COARSE_FACTOR", "COARSE_TRIANGLES", "COARSE_MIN_FACTOR", "LEVEL_EDGE_H", "CARRIED_MAX_ITER",
           "COARSE_RETRY_P95", "COARSE_RETRY_RAMP"]

COARSE_FACTOR = 3.0            # a level's edge is at most this many times the next finer level's
COARSE_TRIANGLES = 2000        # the coarse mesh keeps about this many triangles or more
COARSE_MIN_FACTOR = 1.5        # below this a coarse level does not pay (scenes under ~4,500 triangles)
#: a coarse level's sheet is at least its edge over this thick (thickened where the sheet is thinner; with loads
#: or contact the coarse edge is capped at this many thicknesses instead).  Measured, as the cap it was
#: before: scenes/stability/thin.yaml (h 0.001, edge 0.04) ramped at 63 h did not converge from the carried
#: shape in 300 iterations; spirals_pm125_twinning (h 0.005) at 12 h stopped at residual 3.8e-4 after 40 (and
#: ramped again: 46 s), at 10 h it converges in 16 (9.5 s, the same energy 6.282934e-7); h = 0.01 scenes ramp
#: at 6 h.  As the thickness rule: spirals.yaml at lambda_par 0.85, h 0.002, edge 0.02 (AMD EPYC, by hand):
#: levels 0.06 (h 0.006, ramp + 70 Newton iterations) and 0.04 (h 0.004, 15), then 19 on the scene's mesh,
#: 9.0 s; without a coarse level it stopped after 300 iterations at residual 1.2e-3 (86 s)
LEVEL_EDGE_H = 10.0
#: Newton iterations on the scene's mesh from the carried shape before the single-level path takes over
#: (a ramp on the scene's mesh, then its own Newton finish).  Measured (AMD EPYC, 2 cores): from carried
#: shapes near the scene mesh's minimum 5-17 iterations; spirals_pm125_twinning (coarse edge 10 h) 46 and
#: axisym_continuous 73, where the former limit of 40 threw the carried shape away and ramped again (21 s
#: and 17 s against 13.8 s and 13.4 s; the fallback's own Newton then took 49 and 101 iterations to the same
#: energies, 6.2417e-7 and 6.7208e-7); the cone at lambda_par 0.85, h 0.004, edge 0.02 from a coarse
#: equilibrium 10 times the final energy: 131 iterations to the same minimum as its single-level run
#: (1.6510e-7; 19.7 s of Newton against 26 s for the second ramp).  scenes/stability/thin.yaml (h 0.001,
#: coarse edge 63 h, before COARSE_MAX_EDGE_H) was at residual 2.6e-3 after 300
CARRIED_MAX_ITER = 150


#: a coarse equilibrium whose strain p95 outside the blunted zones exceeds this ramps again on the coarse
#: mesh over COARSE_RETRY_RAMP times the steps, and the lower-energy equilibrium is carried.  Measured (AMD
#: EPYC): the coarse equilibria of the shipped scenes have p95 2.1e-4 - 3.67e-3 (anticone_spirals the
#: highest, a good state); the cone at lambda_par 0.85, h 0.004 ramped on edge 0.04 (10 h) over 0.1 bending
#: periods lands in a state of 10 times the energy with p95 5.7e-3 (twice the ramp: p95 2.4e-4, the
#: scene mesh's minimum after 11 Newton iterations instead of 131)
COARSE_RETRY_P95 = 4.5e-3
COARSE_RETRY_RAMP = 2.0


@dataclass(frozen=True)
class Level:
    """One coarse level: its mesh's ``edge`` (the scene's length unit) and ``thickening``, its sheet's elastic
    thickness over the scene's (>= 1, :meth:`morphsim.sim.model.Model.thickened`)."""

    edge: float
    thickening: float = 1.0


def thickens(model) -> bool:
    """Whether coarse levels may thicken ``model``'s sheet: not where loads or contact act (their balance with
    bending depends on the thickness)."""
    return model.f_ext is None and not model.pressure and not model.has_contact


def coarse_levels(scene, model) -> List[Level]:
    """The coarse levels for ``scene`` whose mesh gave ``model``, coarsest first; [] to ramp on the scene's
    own mesh (see the module docstring)."""
    sv = scene.solver
    if sv["finish"] != "newton" or sv["coarse"] == "off" or sv["ramp_steps"] == 0:
        return []
    h, thick = model.thickness, thickens(model)
    if sv["coarse"] != "auto":
        edges = [float(sv["coarse"])]
    else:
        factors = auto_factors(model.n_triangles, scene.edge, None if thick else h, h if thick else None)
        edges = [f * scene.edge for f in reversed(factors)]
    return [Level(e, max(1.0, e / (LEVEL_EDGE_H * h)) if thick else 1.0) for e in edges]


def auto_factors(n_triangles: int, edge: float, thickness: Optional[float] = None,
                 thin: Optional[float] = None) -> List[float]:
    """``solver.coarse: auto``'s edge factors (finest first) for a scene mesh of ``n_triangles`` and ``edge``:
    with ``F = sqrt(n_triangles / COARSE_TRIANGLES)``, ``[F]`` up to ``F = COARSE_FACTOR``, else the factors
    f1, 3 f1, 9 f1 ... up to F and F itself where it is ``COARSE_MIN_FACTOR`` times the largest of them or
    more (the ramp always on about ``COARSE_TRIANGLES`` triangles).  ``f1`` is ``COARSE_FACTOR``, or, for a
    sheet whose levels thicken (``thin``: its thickness), the factor of ``LEVEL_EDGE_H`` thicknesses where that
    lies from ``COARSE_MIN_FACTOR`` to ``COARSE_FACTOR`` and F is ``COARSE_MIN_FACTOR`` times it or more (a
    level of its own below the coarsest): the finest coarse level then has the sheet's own
    thickness, and the shape carried onto the scene's mesh is an equilibrium of the scene's sheet (the module
    docstring's "Thickness").  ``thickness``: the sheet's, where the coarse edge is capped at
    ``LEVEL_EDGE_H`` thicknesses (loads or contact), else None."""
    F = math.sqrt(n_triangles / COARSE_TRIANGLES)
    cap = math.inf if thickness is None else LEVEL_EDGE_H * thickness / edge
    if F <= COARSE_FACTOR:
        f = min(F, cap)
        return [f] if f >= COARSE_MIN_FACTOR else []
    f1 = COARSE_FACTOR
    own = math.inf if thin is None else LEVEL_EDGE_H * thin / edge
    if COARSE_MIN_FACTOR <= own < COARSE_FACTOR and F >= COARSE_MIN_FACTOR * own:
        f1 = own
    k = int(math.floor(math.log(F / f1) / math.log(COARSE_FACTOR) + 1e-9))
    factors = [f1 * COARSE_FACTOR ** j for j in range(k + 1)]
    if F >= COARSE_MIN_FACTOR * factors[-1]:
        factors.append(F)
    factors = [f for f in factors if f <= cap]
    if not factors and min(COARSE_FACTOR, cap) >= COARSE_MIN_FACTOR:
        factors = [min(COARSE_FACTOR, cap)]
    return factors


def coarse_scene(scene, edge: float):
    """The same scene on a mesh of edge length ``edge`` (for a sheet from ``mesh.file``: a mesh of the
    file's boundary polygon, its programmed data read from the file's cells)."""
    return replace(scene, edge=float(edge), mesh_file=None)


def ramp_fits(settings: dict, model) -> bool:
    """Whether the scene's own ramp fits in ``max_steps``; where its automatic ramp does not (slivers), there
    is no coarse level and the single-level path stops at once and says why.  The coarse level ramps with
    the scene's ``ramp_steps`` (``auto``: the coarse mesh's own automatic ramp, at least 2000 steps).

    Measured (Intel Xeon, 2 cores, Warp): a coarse ramp as long in simulated time as the scene mesh's ramp
    (cone 929 steps, spirals 900, against 2000) saved 0.3-0.5 s of dynamics and cost as much in Newton
    iterations (cone 10 + 6 against 6 + 6, spirals 47 + 9 against 41 + 9; 4.9 s and 6.9 s wall, no gain),
    so the coarse mesh keeps its own, longer ramp."""
    from morphsim.solvers.relax import auto_ramp_steps, max_dt

    return settings["ramp_steps"] != "auto" or auto_ramp_steps(model, max_dt(model, settings)) <= settings["max_steps"]


def carry_shape(model_from, x_from: np.ndarray, model_to) -> tuple:
    """``(x (n, 3), extrapolated)``: the deformed shape ``x_from`` of ``model_from``'s mesh at the reference
    vertices of ``model_to`` (linear on the old triangles; vertices outside them extrapolated, see
    :mod:`morphsim.io.restart`)."""
    from morphsim.io.restart import Start, interpolate_shape

    start = Start(X=np.asarray(model_from.X)[:, :2], x=np.asarray(x_from, dtype=np.float64),
                  T=np.asarray(model_from.T), path="the coarse mesh")
    size = float(np.sum(model_to.area_ref)) ** 0.5
    return interpolate_shape(start, np.asarray(model_to.X)[:, :2], size)
