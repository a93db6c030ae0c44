"""Two-level start (``solver.coarse``): the dynamic ramp on a coarser mesh of the same sheet, the Newton
finish there, then the shape carried onto the scene's mesh for the last Newton finish.

Why.  With ``finish: newton`` on the scene's mesh the ramp (0.1 bending periods, at least 2000 explicit
steps) and the Newton iterations from its end are the whole run.  On a mesh of f times the edge the
ramp has its (at least 2000) steps on 1/f^2 of the triangles, and a Newton iteration costs about as much
less; carried onto the scene's mesh (linear interpolation in the reference plane,
:func:`morphsim.io.restart.interpolate_shape`) the shape needs few iterations (measured before this
module, as two runs: spirals.yaml 9 iterations from the carried shape against 48 from the ramp's end,
to the same minimum).  Dynamic relaxation still carries the sheet from flat to actuated and picks the
branch, on the coarse mesh, and the recording shows it.

``solver.coarse``: ``auto`` (default) ramps on a mesh of ``f`` times ``mesh.edge``, ``f = min(COARSE_FACTOR,
sqrt(triangles / COARSE_TRIANGLES))``, so that the coarse mesh keeps about ``COARSE_TRIANGLES`` triangles or
more, and at most ``COARSE_MAX_EDGE_H`` thicknesses, and only where ``f >= COARSE_MIN_FACTOR`` (a smaller
scene's own ramp is cheap); ``off`` ramps on the
scene's mesh; a number is the coarse mesh's edge length.  Only with ``finish: newton``, a ramp from flat
(not ``ramp_steps: 0``) and no ``--start``.  Measured (Intel Xeon, 2 cores, Warp, recording on, in one
process): cone.yaml (19,655 triangles) 4.4-4.7 s at f = 2, 3.8 s at f = 3 (2,179 coarse triangles; 6 fine
Newton iterations), 4.7 s at f = 4 (11); spirals.yaml 6.8 / 5.3 / 5.5 s (fine iterations 7 / 9 / 11); the
same energies to 9 digits.  Units: the scene's lengths.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Optional

import numpy as np

__all__ = ["coarse_edge", "auto_factor", "coarse_scene", "ramp_fits", "carry_shape", "COARSE_FACTOR",
           "COARSE_TRIANGLES", "COARSE_MIN_FACTOR", "COARSE_MAX_EDGE_H", "CARRIED_MAX_ITER", "COARSE_RETRY_P95",
           "COARSE_RETRY_RAMP"]

COARSE_FACTOR = 3.0            # at most this many times the scene's edge
COARSE_TRIANGLES = 2000        # the coarse mesh keeps about this many triangles or more
COARSE_MIN_FACTOR = 1.5        # below this a coarse level does not pay (scenes under ~4,500 triangles)
#: the coarse edge is at most this many thicknesses (the width of the blunted zones: the coarse mesh still
#: resolves a tip's or a crease's bending layer with one element).  Measured: scenes/stability/thin.yaml
#: (h 0.001, edge 0.04) ramped at 63 h did not converge from the carried shape in 300 iterations;
#: spirals_pm125_twinning (h 0.005) at 12 h stopped at residual 3.8e-4 after 40 (and ramped again: 46 s),
#: at 10 h it converges in 16 (9.5 s, the same energy 6.282934e-7); h = 0.01 scenes ramp at 6 h
COARSE_MAX_EDGE_H = 10.0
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


def coarse_edge(scene, n_triangles: int) -> Optional[float]:
    """The coarse mesh's edge length for ``scene`` (whose mesh has ``n_triangles``), or None: ramp on the
    scene's own mesh."""
    sv = scene.solver
    if sv["finish"] != "newton" or sv["coarse"] == "off" or sv["ramp_steps"] == 0:
        return None
    if sv["coarse"] == "auto":
        f = auto_factor(n_triangles, scene.edge, scene.material.thickness)
        return f * scene.edge if f is not None else None
    return float(sv["coarse"])


def auto_factor(n_triangles: int, edge: float, thickness: float) -> Optional[float]:
    """``solver.coarse: auto``'s edge factor for a scene mesh of ``n_triangles`` and ``edge`` for a sheet of
    ``thickness``, or None (no coarse level)."""
    f = min(COARSE_FACTOR, math.sqrt(n_triangles / COARSE_TRIANGLES), COARSE_MAX_EDGE_H * thickness / edge)
    return f if f >= COARSE_MIN_FACTOR else None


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
