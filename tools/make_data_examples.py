"""Write the example data files of scenes/data/ (the inputs of scenes/data_*.yaml), from first principles:

* ``circle_disc.vtu``: a unit disc meshed by morphsim (edge 0.03, the centre a vertex) with the cell data
  ``director_angle = atan2(y_c, x_c) + pi/2`` at each triangle's centroid ``(x_c, y_c)``: the concentric
  circle pattern as a per-cell director, as an inverse-design code or a fabrication file would give it.
* ``curl_cells.vtu``: a 3 x 0.5 strip meshed by morphsim (edge 0.03) whose cells carry the metric
  ``(1, 0, 1)`` and the curvature ``(b11, b12, b22) = (1, 0, 0)``: MorphoShell's per-triangle abar and bbar;
* ``spiral_angle.npy``: the log-spiral alpha = 1.2 about the origin, ``atan2(y, x) + 1.2``, sampled on a
  101 x 101 grid over [-1.05, 1.05]^2 (rows along y, columns along x), as a microscope or a
  pattern-writing tool would give it.

    python tools/make_data_examples.py          # rewrites scenes/data/*
"""
from __future__ import annotations

import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "scenes", "data")


def circle_disc(path: str, edge: float = 0.03, radius: float = 1.0) -> None:
    """A disc of ``radius`` meshed at ``edge`` with the circle pattern's director angle per cell."""
    import meshio

    from morphsim.geometry.domain import Disc
    from morphsim.geometry.mesh import conforming_mesh

    mesh = conforming_mesh(Disc(radius), edge, points=[(0.0, 0.0)])
    c = mesh.V[mesh.T].mean(axis=1)
    psi = np.arctan2(c[:, 1], c[:, 0]) + 0.5 * np.pi
    pts = np.c_[mesh.V, np.zeros(len(mesh.V))]
    meshio.write(path, meshio.Mesh(pts, [("triangle", mesh.T)], cell_data={"director_angle": [psi]}))


def curl_cells(path: str, edge: float = 0.03, width: float = 3.0, height: float = 0.5, kappa: float = 1.0) -> None:
    """A strip meshed at ``edge`` whose cells carry the programmed metric ``(a11, a12, a22) = (1, 0, 1)`` and
    the programmed curvature ``(b11, b12, b22) = (kappa, 0, 0)``: MorphoShell's per-triangle abar and bbar of
    a strip curling into the cylinder of radius 1 / kappa."""
    import meshio

    from morphsim.geometry.domain import Rectangle
    from morphsim.geometry.mesh import conforming_mesh

    mesh = conforming_mesh(Rectangle(width, height), edge)
    m = len(mesh.T)
    pts = np.c_[mesh.V, np.zeros(len(mesh.V))]
    meshio.write(path, meshio.Mesh(pts, [("triangle", mesh.T)], cell_data={
        "metric": [np.tile([1.0, 0.0, 1.0], (m, 1))], "curvature": [np.tile([kappa, 0.0, 0.0], (m, 1))]}))


def spiral_grid(path: str, alpha: float = 1.2, n: int = 101, half: float = 1.05) -> None:
    g = np.linspace(-half, half, n)
    X, Y = np.meshgrid(g, g)                        # X[j, i] = g[i], Y[j, i] = g[j]
    np.save(path, np.arctan2(Y, X) + alpha)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    circle_disc(os.path.join(OUT, "circle_disc.vtu"))
    spiral_grid(os.path.join(OUT, "spiral_angle.npy"))
    curl_cells(os.path.join(OUT, "curl_cells.vtu"))
    for f in sorted(os.listdir(OUT)):
        print(f"{os.path.join('scenes', 'data', f)}: {os.path.getsize(os.path.join(OUT, f)) / 1024:.0f} KB")
