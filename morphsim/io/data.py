"""Programmed data from files: per-cell director, stretches or metric on a mesh (any format meshio reads:
VTU, VTK, ...), and a director angle sampled on a regular grid (``.npy`` or ``.csv``).

Mesh files (``read_cell_data``)
-------------------------------
Points ``(x, y)`` or ``(x, y, z)`` with ``z = 0``: the flat reference sheet, in the scene's length unit.
Cells: triangles (other cell blocks of dimension 0 or 1, e.g. vertices or lines, are ignored; quads and
3D cells are an error).  Cell data, one value per triangle (case-sensitive names, :data:`CELL_NAMES`):

* ``director_angle``: the director's absolute angle from the x axis, radians (``n`` and ``-n`` alike);
  optionally ``lambda_par`` and ``lambda_perp`` per cell (else the region's LCE material gives them);
* or the programmed metric ``a = U^T U`` in reference coordinates (dimensionless): ``a11``, ``a12``,
  ``a22``, or one three-component array ``metric`` ``(a11, a12, a22)``.  The metric wins when both are
  present;
* optionally the programmed curvature, the second fundamental form ``bbar`` in reference coordinates
  (1 / length; positive curves the sheet towards +z, as ``patterns.<P>.curvature``): ``b11``, ``b12``,
  ``b22``, or one three-component array ``curvature`` ``(b11, b12, b22)`` (MorphoShell's per-triangle bbar).

A point's programmed metric is that of the cell holding it (:func:`morphsim.geometry.locate.locate_triangles`):
piecewise constant, as in MorphoShell's input files.  On the file's own mesh (``mesh: {file: ...}``) each
triangle takes its own cell's metric (the scene's metric is sampled at centroids).

Grid files (``grid_angle``)
---------------------------
A 2-D array ``values[j, i]``: the director angle (radians from the x axis) at ``(x_i, y_j)``, ``x_i``
evenly spaced from ``x[0]`` to ``x[1]`` over the columns, ``y_j`` from ``y[0]`` to ``y[1]`` over the rows
(row 0 at ``y[0]``).  ``.npy`` (``numpy.save``) or ``.csv`` (comma separated, no header).  Between
samples the director is interpolated bilinearly through ``(cos 2 psi, sin 2 psi)``, the nematic order
tensor's components, so an angle jump of pi between samples (the same director) is no jump.

Every failure raises :class:`DataError` naming the scene key (``key = value: what is wrong; allowed``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Dict, Optional

import numpy as np

from morphsim.theory.patterns import LCE, Pattern
from morphsim.base.checks import as_points
from morphsim.base.errors import DataError

__all__ = ["CellData", "CellPattern", "read_cell_data", "read_mesh", "grid_angle", "CELL_NAMES"]

CELL_NAMES = ("director_angle", "lambda_par", "lambda_perp", "a11", "a12", "a22", "metric",
              "b11", "b12", "b22", "curvature")
#: the three-component cell arrays: (a11, a12, a22) and (b11, b12, b22)
_TRIPLES = ("metric", "curvature")
PLANAR_TOL = 1e-9          # |z| / size below which a point lies in the reference plane
OUTSIDE_TOL = 1e-6         # a point whose barycentric coordinates in the nearest cells are below -this is outside




@dataclass(eq=False)
class CellData:
    """Triangles read from a mesh file: ``V`` (n, 2), ``T`` (m, 3) (the file's order), ``cells``: the cell
    data named in :data:`CELL_NAMES` that the file holds, each ``(m,)`` (``metric``: ``(m, 3)``); ``path``,
    ``key`` (the scene key that named the file)."""

    V: np.ndarray
    T: np.ndarray
    cells: Dict[str, np.ndarray]
    path: str
    key: str
    _tree: object = field(default=None, repr=False)

    def has_metric(self) -> bool:
        return "metric" in self.cells or all(k in self.cells for k in ("a11", "a12", "a22"))

    def has_curvature(self) -> bool:
        return "curvature" in self.cells or all(k in self.cells for k in ("b11", "b12", "b22"))

    def curvature(self, points) -> np.ndarray:
        """Programmed curvature ``bbar (N, 2, 2)`` (1 / length) at ``points``: the holding cell's."""
        t = self.cell_of(points)
        c = self.cells
        b11, b12, b22 = ((c["curvature"][t, k] for k in range(3)) if "curvature" in c
                         else (c["b11"][t], c["b12"][t], c["b22"][t]))
        return np.stack([np.stack([b11, b12], -1), np.stack([b12, b22], -1)], -2)

    def cell_of(self, points) -> np.ndarray:
        """The cell holding each point (N,); DataError where a point lies outside the mesh."""
        from scipy.spatial import cKDTree

        from morphsim.geometry.locate import locate_triangles

        p = as_points(points)
        if self._tree is None:
            self._tree = cKDTree(self.V[self.T].mean(axis=1))
        t, bc, found = locate_triangles(self.V, self.T, p, tree=self._tree)
        if not np.all(found):
            # a point just outside (a boundary sample, within OUTSIDE_TOL in barycentric terms) takes the
            # nearest cell; one farther out is an error
            lost = np.nonzero(~found)[0]
            outside = lost[np.min(bc[lost], axis=1) < -OUTSIDE_TOL]
            if len(outside):
                q = p[outside[0]]
                raise DataError(f"{self.key} = {self.path!r}: the sheet reaches ({q[0]:.4g}, {q[1]:.4g}), outside "
                                f"the file's mesh; allowed: a data mesh covering the whole domain")
        return t

    def metric(self, points, material=None) -> np.ndarray:
        """Programmed metric ``(N, 2, 2)`` at ``points``: the holding cell's (see the module docstring)."""
        t = self.cell_of(points)
        c = self.cells
        if "metric" in c:
            a11, a12, a22 = (c["metric"][t, k] for k in range(3))
        elif all(k in c for k in ("a11", "a12", "a22")):
            a11, a12, a22 = c["a11"][t], c["a12"][t], c["a22"][t]
        else:
            psi = c["director_angle"][t]
            lp = c["lambda_par"][t] if "lambda_par" in c else np.full(len(t), _lce(material, self.key).lambda_par)
            if "lambda_perp" in c:
                lq = c["lambda_perp"][t]
            elif "lambda_par" in c:
                lq = lp ** -0.5
            else:
                lq = np.full(len(t), _lce(material, self.key).lambda_perp)
            cs, sn = np.cos(psi), np.sin(psi)
            a11 = lp ** 2 * cs * cs + lq ** 2 * sn * sn
            a12 = (lp ** 2 - lq ** 2) * cs * sn
            a22 = lp ** 2 * sn * sn + lq ** 2 * cs * cs
        return np.stack([np.stack([a11, a12], -1), np.stack([a12, a22], -1)], -2)


def _lce(material, key):
    if not isinstance(material, LCE):
        raise DataError(f"{key}: the file gives director angles without lambda_par, so the region's material must "
                        f"be an LCE (it is {type(material).__name__}); add lambda_par (and lambda_perp) cell data or "
                        "give the pattern material: {kind: lce, lambda_par: ...}")
    return material


@dataclass(eq=False)
class CellPattern(Pattern):
    """A region whose programmed metric comes from a mesh file's cells (:class:`CellData`).  ``center``:
    an optional point (the initial bump, a blunted zone), e.g. a circle pattern's centre.  ``angle`` is the
    holding cell's ``director_angle`` (NaN without one); no gradient (piecewise constant data)."""

    data: CellData
    center: Optional[tuple] = None

    def angle(self, points) -> np.ndarray:
        if "director_angle" not in self.data.cells:
            return np.full(len(as_points(points)), np.nan)
        return self.data.cells["director_angle"][self.data.cell_of(points)]

    def angle_gradient(self, points) -> np.ndarray:
        return np.full((len(as_points(points)), 2), np.nan)

    def programmed_metric(self, material, points) -> np.ndarray:
        return self.data.metric(points, material)

    @property
    def centers(self) -> list:
        return [] if self.center is None else [np.asarray(self.center, dtype=np.float64)]


_CACHE: Dict[tuple, CellData] = {}


def read_mesh(path: str):
    """``meshio.read(path)``, quietly; ValueError with meshio's reason where it cannot read the file (meshio
    prints and calls ``sys.exit`` for some unreadable files)."""
    import contextlib
    import io

    import meshio

    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
            return meshio.read(path)
    except (Exception, SystemExit) as exc:   # meshio raises several types, or exits
        said = " ".join(out.getvalue().split())
        raise ValueError(said or f"{type(exc).__name__}: {exc}") from None


def read_cell_data(path: str, key: str) -> CellData:
    """Read a mesh file's triangles and cell data (module docstring); ``key`` is the scene key naming the
    file (for messages).  Cached by path and modification time: a file named by two keys (``mesh.file`` and
    its pattern) is read once."""

    if not os.path.isfile(path):
        raise DataError(f"{key} = {path!r}: file not found")
    stamp = (os.path.abspath(path), os.path.getmtime(path))
    if stamp in _CACHE:
        return replace(_CACHE[stamp], key=key)
    try:
        m = read_mesh(path)
    except ValueError as exc:
        raise DataError(f"{key} = {path!r}: not a mesh file meshio can read ({exc}); "
                        "allowed: VTU, VTK and the other formats meshio reads") from None
    pts = np.asarray(m.points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or not np.all(np.isfinite(pts)):
        raise DataError(f"{key} = {path!r}: expected finite (x, y) or (x, y, 0) points")
    size = float(np.max(np.ptp(pts[:, :2], axis=0))) if len(pts) else 0.0
    if pts.shape[1] == 3 and np.max(np.abs(pts[:, 2]), initial=0.0) > PLANAR_TOL * max(size, 1e-300):
        raise DataError(f"{key} = {path!r}: points with z != 0 (up to {np.max(np.abs(pts[:, 2])):.3g}); allowed: the "
                        "flat reference sheet in the plane z = 0")
    tris, rows = [], []
    for i, b in enumerate(m.cells):
        if b.type == "triangle":
            tris.append(np.asarray(b.data, dtype=np.int64))
            rows.append(i)
        elif b.type not in ("vertex", "line", "line3"):
            raise DataError(f"{key} = {path!r}: holds cells of type {b.type!r}; allowed: triangle (plus vertex and "
                            "line cells, which are ignored)")
    if not tris:
        raise DataError(f"{key} = {path!r}: holds no triangles")
    T = np.concatenate(tris)
    cells = {}
    for name in CELL_NAMES:
        if name not in m.cell_data:
            continue
        vals = np.concatenate([np.asarray(m.cell_data[name][i], dtype=np.float64) for i in rows])
        want = (len(T), 3) if name in _TRIPLES else (len(T),)
        if vals.shape == (len(T), 1) and name not in _TRIPLES:
            vals = vals[:, 0]
        if vals.shape != want:
            triple = {"metric": "(a11, a12, a22) triple", "curvature": "(b11, b12, b22) triple"}.get(name, "value")
            raise DataError(f"{key} = {path!r}: cell data {name!r} has shape {vals.shape}; allowed: {want} (one "
                            f"{triple} per triangle)")
        if not np.all(np.isfinite(vals)):
            raise DataError(f"{key} = {path!r}: cell data {name!r} holds NaN or Inf; allowed: finite values")
        cells[name] = vals
    data = CellData(V=pts[:, :2].copy(), T=T, cells=cells, path=path, key=key)
    if not data.has_metric() and "director_angle" not in cells:
        have = ", ".join(sorted(m.cell_data)) or "none"
        raise DataError(f"{key} = {path!r}: no programmed data among its cell data (it has: {have}); allowed: "
                        "director_angle [with lambda_par, lambda_perp], or a11, a12, a22, or metric")
    partial = [k for k in ("b11", "b12", "b22") if k in cells]
    if partial and len(partial) < 3 and "curvature" not in cells:
        raise DataError(f"{key} = {path!r}: cell data {', '.join(partial)} without "
                        f"{', '.join(k for k in ('b11', 'b12', 'b22') if k not in cells)}; allowed: all three of "
                        "b11, b12, b22, or one curvature array")
    for name in ("lambda_par", "lambda_perp"):
        if name in cells and np.any(cells[name] <= 0):
            raise DataError(f"{key} = {path!r}: cell data {name!r} must be > 0 (min {cells[name].min():.4g})")
    if data.has_metric():
        c = cells
        a11, a12, a22 = ((c["metric"][:, k] for k in range(3)) if "metric" in c else (c["a11"], c["a12"], c["a22"]))
        bad = ~((a11 > 0) & (a11 * a22 - a12 * a12 > 0))
        if np.any(bad):
            raise DataError(f"{key} = {path!r}: the metric of cell {int(np.argmax(bad))} is not positive definite; "
                            "allowed: a11 > 0 and a11 a22 - a12^2 > 0")
    _CACHE[stamp] = data
    return data


def grid_angle(path: str, x_range, y_range, key: str):
    """A director angle sampled on a regular grid (module docstring) as a vectorised ``angle(x, y)``
    (radians).  Points outside the grid's rectangle raise DataError."""
    from scipy.interpolate import RegularGridInterpolator

    if not os.path.isfile(path):
        raise DataError(f"{key} = {path!r}: file not found")
    ext = os.path.splitext(path)[1].lower()
    try:
        if ext == ".npy":
            vals = np.load(path, allow_pickle=False)
        elif ext == ".csv":
            vals = np.loadtxt(path, delimiter=",", ndmin=2)
        else:
            raise DataError(f"{key} = {path!r}: unknown grid format {ext!r}; allowed: .npy, .csv (or a mesh file)")
    except DataError:
        raise
    except Exception as exc:
        raise DataError(f"{key} = {path!r}: cannot be read as a {ext} array ({type(exc).__name__}: {exc})") from None
    vals = np.asarray(vals, dtype=np.float64)
    if vals.ndim != 2 or min(vals.shape) < 2:
        raise DataError(f"{key} = {path!r}: expected a 2-D array of angles (rows along y, columns along x, at least "
                        f"2 x 2), got shape {vals.shape}")
    if not np.all(np.isfinite(vals)):
        raise DataError(f"{key} = {path!r}: holds NaN or Inf; allowed: finite angles in radians")
    xs = np.linspace(float(x_range[0]), float(x_range[1]), vals.shape[1])
    ys = np.linspace(float(y_range[0]), float(y_range[1]), vals.shape[0])
    q = RegularGridInterpolator((ys, xs), np.stack([np.cos(2 * vals), np.sin(2 * vals)], -1), method="linear",
                                bounds_error=False, fill_value=np.nan)
    tol = 1e-9 * max(abs(xs[-1] - xs[0]), abs(ys[-1] - ys[0]))

    def angle(x, y):
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        xc = np.clip(x, xs[0], xs[-1])
        yc = np.clip(y, ys[0], ys[-1])
        out = (np.abs(xc - x) > tol) | (np.abs(yc - y) > tol)
        if np.any(out):
            i = int(np.argmax(out.reshape(-1)))
            raise DataError(f"{key} = {path!r}: the sheet reaches ({x.reshape(-1)[i]:.4g}, {y.reshape(-1)[i]:.4g}), "
                            f"outside the grid x in [{xs[0]:g}, {xs[-1]:g}], y in [{ys[0]:g}, {ys[-1]:g}]; allowed: a "
                            "grid covering the whole domain")
        v = q(np.stack([yc.reshape(-1), xc.reshape(-1)], -1))
        return (0.5 * np.arctan2(v[:, 1], v[:, 0])).reshape(x.shape)

    return angle
