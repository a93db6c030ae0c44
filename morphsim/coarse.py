"""Two-level start (``solver.coarse``): the dynamic ramp on a coarser mesh of the same sheet, the Newton
finish there, then the shape carried onto the scene's mesh for the last Newton finish.

Why.  With ``finish: newton`` on the scene's mesh the ramp (0.1 bending periods, at least 2000 explicit
steps) and the Newton iterations from its end are the whole run.  On a mesh of twice the edge the ramp
has half the steps (the stable step grows with the edge) on a quarter of the triangles, and a Newton
iteration costs about a quarter; carried onto the scene's mesh (linear interpolation in the reference
plane, :func:`morphsim.restart.interpolate_shape`) the shape needs few iterations (measured before this
module, as two runs: spirals.yaml 9 iterations from the carried shape against 48 from the ramp's end,
to the same minimum).  Dynamic relaxation still carries the sheet from flat to actuated and picks the
branch, on the coarse mesh, and the recording shows it.

``solver.coarse``: ``auto`` (default) ramps on a mesh of ``COARSE_FACTOR`` times ``mesh.edge`` when the
scene's mesh has at least ``COARSE_MIN_TRIANGLES`` triangles (below that the scene's own ramp is cheap);
``off`` ramps on the scene's mesh; a number is the coarse mesh's edge length.  Only with ``finish:
newton``, a ramp from flat (not ``ramp_steps: 0``) and no ``--start``.  Units: the scene's lengths.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Optional

import numpy as np

__all__ = ["coarse_edge", "coarse_scene", "carry_shape", "COARSE_FACTOR", "COARSE_MIN_TRIANGLES"]

COARSE_FACTOR = 2.0
COARSE_MIN_TRIANGLES = 8000


def coarse_edge(scene, n_triangles: int) -> Optional[float]:
    """The coarse mesh's edge length for ``scene`` (whose mesh has ``n_triangles``), or None: ramp on the
    scene's own mesh."""
    sv = scene.solver
    if sv["finish"] != "newton" or sv["coarse"] == "off" or sv["ramp_steps"] == 0:
        return None
    if sv["coarse"] == "auto":
        return COARSE_FACTOR * scene.edge if n_triangles >= COARSE_MIN_TRIANGLES else None
    return float(sv["coarse"])


def coarse_scene(scene, edge: float):
    """The same scene on a mesh of edge length ``edge``."""
    return replace(scene, edge=float(edge))


def carry_shape(model_from, x_from: np.ndarray, model_to) -> tuple:
    """``(x (n, 3), extrapolated)``: the deformed shape ``x_from`` of ``model_from``'s mesh at the reference
    vertices of ``model_to`` (linear on the old triangles; vertices outside them extrapolated, see
    :mod:`morphsim.restart`)."""
    from .restart import Start, interpolate_shape

    start = Start(X=np.asarray(model_from.X)[:, :2], x=np.asarray(x_from, dtype=np.float64),
                  T=np.asarray(model_from.T), path="the coarse mesh")
    size = float(np.sum(model_to.area_ref)) ** 0.5
    return interpolate_shape(start, np.asarray(model_to.X)[:, :2], size)
