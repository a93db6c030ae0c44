"""The model's constraint mask and external forces from the scene's ``constraints`` and ``loads``
(:mod:`morphsim.scene.experiment`), on a given mesh.

* A side of a rectangle takes its vertices and those of every triangle touching them (:data:`SIDE_TOL`); a point the
  nearest vertex; a box every vertex inside (boundary included).  A selection that takes no vertex is an
  error naming the constraint.
* Gravity ``g`` gives each vertex ``m_i g`` (``model.mass``: density x thickness x reference area / 3 per
  triangle corner, the lumped mass the dynamics uses); a point force goes to the nearest vertex.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from morphsim.base.errors import SceneError

__all__ = ["experiment_arrays", "select_vertices", "clamp_reaction", "table_penalty", "table_reaction", "contact_fields",
           "slide_forces", "boundary_vertices", "SIDE_TOL"]

#: a named side holds its own vertices (within ``SIDE_TOL`` edge lengths of the side) and every vertex of a
#: triangle that touches them: the triangles along the side are held whole, so the clamp holds the slope
#: too along one unbroken line (one row of held vertices is a line of pins about which the hinges let the
#: sheet turn: measured, a strip "clamped" by its end row alone swung down under gravity).  The former
#: rule, every vertex within one edge of the side, left the irregular second row with holes: a wide
#: cantilever's shape then fitted Euler-Bernoulli clamped 0.01 (2 % of its length) beyond the held band
#: (tools/cantilever.py)
SIDE_TOL = 1e-6


def select_vertices(select: Tuple, X: np.ndarray, edge: float, path: str,
                    T: Optional[np.ndarray] = None) -> np.ndarray:
    """Indices of the vertices (reference positions ``X`` (n, 2)) a selection takes; a side or the boundary
    needs the triangles ``T`` (m, 3): the boundary's vertices, and the ring of triangles along a side or the
    boundary (held whole, so a clamp holds the slope)."""
    kind, v = select
    if kind == "point":
        return np.array([int(np.argmin(np.sum((X - np.asarray(v)) ** 2, axis=1)))])
    if kind == "box":
        (x0, y0), (x1, y1) = v
        idx = np.nonzero((X[:, 0] >= x0) & (X[:, 0] <= x1) & (X[:, 1] >= y0) & (X[:, 1] <= y1))[0]
    else:
        if v == "boundary":
            on = np.zeros(len(X), bool)
            on[boundary_vertices(np.asarray(T))] = True
        else:
            lo, hi = X.min(axis=0), X.max(axis=0)
            axis, end = {"left": (0, lo), "right": (0, hi), "bottom": (1, lo), "top": (1, hi)}[v]
            on = np.abs(X[:, axis] - end[axis]) <= SIDE_TOL * edge
        if T is not None:
            T = np.asarray(T)
            on = on.copy()
            on[np.unique(T[np.any(on[T], axis=1)])] = True
        idx = np.nonzero(on)[0]
    if not len(idx):
        raise SceneError(f"{path}: selects no vertex of the mesh")
    return idx


def boundary_vertices(T: np.ndarray) -> np.ndarray:
    """The vertices on edges that only one triangle of ``T`` (m, 3) has."""
    e = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    u, c = np.unique(e, axis=0, return_counts=True)
    return np.unique(u[c == 1])


def experiment_arrays(scene, mesh, model) -> Tuple[Optional[np.ndarray], Optional[np.ndarray]]:
    """``(f_ext (n, 3) or None, free (n, 3) or None)`` for ``model`` on ``mesh``."""
    X = np.asarray(mesh.V, dtype=float)[:, :2]
    free = None
    if scene.constraints:
        free = np.ones((len(X), 3))
        for i, c in enumerate(scene.constraints):
            idx = select_vertices(c.select, X, scene.edge, f"constraints[{i}].clamp", np.asarray(mesh.T))
            if c.fix == "all":
                free[idx] = 0.0
            else:
                free[idx, 2] = 0.0
    f_ext = None
    loads = scene.loads
    if loads is not None and (loads.gravity is not None or loads.forces):
        f_ext = np.zeros((len(X), 3))
        if loads.gravity is not None:
            f_ext += np.asarray(model.mass)[:, None] * np.asarray(loads.gravity)[None, :]
        for j, (p, f) in enumerate(loads.forces):
            i = select_vertices(("point", p), X, scene.edge, f"loads.forces[{j}].point")[0]
            f_ext[i] += np.asarray(f)
    return f_ext, free


def clamp_reaction(model, x: np.ndarray, s: float = 1.0) -> Optional[list]:
    """The total force the constraints exert on the sheet at ``x`` (``[Fx, Fy, Fz]``: the sum over the held
    coordinates of ``dE/dx - f_ext``; at equilibrium minus the total load), or None without constraints."""
    if model.free is None:
        return None
    from morphsim.sim.terms.assembly import gradient

    g = gradient(model, x, s) - model.external_forces()
    if model.has_contact:
        g[:, 2] -= model.contact_force_z(x, s)
    if model.pressure:
        g -= model.pressure_follower(x)      # a held rim carries the pressure on the sheet, not the volume's gradient
    r = g * (1.0 - model.free)
    return [float(v) for v in r.sum(axis=0)]


def table_penalty(scene, mesh, f_ext) -> float:
    """The table's penalty constant ``k`` (``E = k/3 max(0, z_table - z)^3`` per vertex): the whole downward
    load ``W`` on one vertex sinks it by ``d = penetration x size`` (``k d^2 = W``; shared by several
    vertices each sinks less), ``size`` the mesh's largest extent."""
    from morphsim.base.errors import SceneError

    load = 0.0 if f_ext is None else float(-np.sum(f_ext[:, 2]))
    if load <= 0.0:
        raise SceneError("contact.table: nothing presses the sheet on the table; give a downward load "
                         "(loads: {gravity: [0, 0, -g]} or forces)")
    d = scene.contact.penetration * _size(mesh)
    return load / (d * d)


def table_reaction(model, x: np.ndarray) -> Optional[list]:
    """The table's total force on the sheet ``[0, 0, sum k d_i^2]``, or None without a table (or with slides:
    :func:`slide_forces`)."""
    if not model.table_k or model.slide_k:
        return None
    return [0.0, 0.0, model.slide_forces(x, 1.0)[0]]


def _size(mesh) -> float:
    return float(np.max(np.ptp(np.asarray(mesh.V), axis=0)))


def contact_fields(scene, mesh, model, f_ext) -> dict:
    """The model's contact fields for ``scene.contact`` (a table or two slides), to ``dataclasses.replace``:
    the planes' heights, their penalty constants and the stated penetration as a length."""
    from morphsim.scene.experiment import SlidesSpec
    from morphsim.sim.scales import slide_soft_k

    c = scene.contact
    depth = c.penetration * _size(mesh)
    if not isinstance(c, SlidesSpec):
        return {"table_z": c.z, "table_k": table_penalty(scene, mesh, f_ext), "contact_depth": depth}
    start = _size(mesh) if c.start is None else c.start
    start = max(start, c.gap)
    k = slide_soft_k(model)
    return {"table_z": c.z, "table_k": k, "slide_z0": c.z + start, "slide_z1": c.z + c.gap, "slide_k": k,
            "contact_depth": depth}


def slide_forces(model, x: np.ndarray, s: float = 1.0) -> Optional[dict]:
    """The force each slide exerts on the sheet (``lower``: upwards, ``upper``: downwards, both ``[0, 0, Fz]``),
    the gap at ``s`` and the deepest penetration of either slide; None without slides."""
    if not model.slide_k:
        return None
    lower, upper = model.slide_forces(x, s)
    return {"lower": [0.0, 0.0, lower], "upper": [0.0, 0.0, upper],
            "gap": model.slide_z(s) - model.table_z, "penetration_max": model.deepest_penetration(x, s),
            "touching": [int(np.sum(model.table_penetration(x) > 0)), int(np.sum(model.slide_penetration(x, s) > 0))]}
