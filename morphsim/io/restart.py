"""Start a run from an earlier result: the deformed shape of a ``final.vtu``, interpolated onto another
mesh of the same reference sheet (typically finer), to be relaxed at full actuation.

The shape is carried in the reference plane: each new vertex ``X`` takes the deformed position of the
point ``X`` of the old sheet, interpolated linearly on the old triangle that contains it; a vertex outside
every old triangle (a curved boundary discretised differently: a finer boundary polygon bulges beyond a
coarser one) is extrapolated linearly from the old triangle, among those at its nearest old vertex, whose
barycentric coordinates are least negative (the nearest vertex's position alone maps neighbouring boundary
vertices onto one point: zero-length edges).  Units: those of the scene (positions in domain lengths).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from morphsim.base.errors import StartError

__all__ = ["Start", "read_start", "interpolate_shape"]




@dataclass
class Start:
    X: np.ndarray           # (n, 2) reference positions of the earlier result
    x: np.ndarray           # (n, 3) its deformed positions
    T: np.ndarray           # (m, 3) its triangles
    path: str


def read_start(path: str) -> Start:
    """Read a ``final.vtu`` written by morphsim (points: deformed; point data ``reference``: (X, Y, 0))."""
    from morphsim.io.data import read_mesh

    if not os.path.isfile(path):
        raise StartError(f"--start = {path!r}: no such file (give the final.vtu of an earlier run)")
    try:
        m = read_mesh(path)
    except ValueError as exc:
        raise StartError(f"--start = {path!r}: not a readable VTU file ({exc})") from None
    if "reference" not in m.point_data or "triangle" not in m.cells_dict:
        raise StartError(f"--start = {path!r}: not a morphsim result (expected triangles and the point data "
                         "'reference' of a final.vtu)")
    x = np.asarray(m.points, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise StartError(f"--start = {path!r}: the shape holds non-finite positions (a run that blew up)")
    return Start(X=np.asarray(m.point_data["reference"], dtype=np.float64)[:, :2], x=x,
                 T=np.asarray(m.cells_dict["triangle"], dtype=np.int64), path=path)


def interpolate_shape(start: Start, X_new: np.ndarray, size: float) -> tuple:
    """``(x_new (k, 3), outside)``: the start's shape at the reference points ``X_new`` (k, 2); ``outside``
    counts the points outside every old triangle (extrapolated from a triangle at the nearest old vertex).  Raises
    :class:`StartError` when the two sheets do not cover each other (a point farther than 5 % of ``size``,
    the domain size, from every old vertex)."""
    from scipy.spatial import cKDTree

    x = _linear_on_triangles(start, X_new)
    bad = ~np.all(np.isfinite(x), axis=1)
    if bad.any():
        dist, j = cKDTree(start.X).query(X_new[bad])
        if np.max(dist) > 0.05 * size:
            raise StartError(f"--start = {start.path!r}: another sheet (a vertex of this mesh is "
                             f"{np.max(dist):.3g} from every vertex of the start, more than 5 % of the domain size "
                             f"{size:.3g})")
        x[bad] = [_extrapolate(start, X_new[i], v) for i, v in zip(np.nonzero(bad)[0], j)]
    return x, int(bad.sum())


def _linear_on_triangles(start: Start, P: np.ndarray, k: int = 8) -> np.ndarray:
    """The start's shape at the points ``P`` (k, 2), linear on the old triangle that contains each point
    (:func:`morphsim.geometry.locate.locate_triangles`); NaN rows where none contains it."""
    from morphsim.geometry.locate import locate_triangles

    t, bc, found = locate_triangles(start.X, start.T, P, k=k)
    x = np.einsum("nj,njd->nd", bc, start.x[start.T[t]])
    x[~found] = np.nan
    return x


def _extrapolate(start: Start, p: np.ndarray, vertex: int) -> np.ndarray:
    """Linear extrapolation to ``p`` from the old triangle at ``vertex`` whose smallest barycentric
    coordinate of ``p`` is largest."""
    best, bc_best = None, -np.inf
    for t in np.nonzero(np.any(start.T == vertex, axis=1))[0]:
        a, b, c = start.X[start.T[t]]
        M = np.array([b - a, c - a]).T
        det = np.linalg.det(M)
        if abs(det) < 1e-300:
            continue
        l1, l2 = np.linalg.solve(M, p - a)
        bc = np.array([1.0 - l1 - l2, l1, l2])
        if bc.min() > bc_best:
            best, bc_best = (t, bc), bc.min()
    if best is None:
        return start.x[vertex]
    t, bc = best
    return bc @ start.x[start.T[t]]
