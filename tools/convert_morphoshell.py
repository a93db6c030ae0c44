"""Convert a MorphoShell-style input mesh into a morphsim data file (an example, written for morphsim).

MorphoShell-style inputs are a flat triangle mesh (legacy VTK or any format meshio reads) with, per
triangle, the director's angle and the stretch along it, the stretch across following from an
"opto-thermal Poisson ratio" nu: ``lambda_perp = lambda_par ** -nu``.  The array names differ between
set-ups, so they are arguments here.  The output holds morphsim's cell-data names
(``morphsim.io.data.CELL_NAMES``): ``director_angle``, ``lambda_par``, ``lambda_perp``.

    python tools/convert_morphoshell.py IN.vtk OUT.vtu --angle dirAng --stretch lambda [--nu 0.5]
           [--degrees]

Then a scene takes it as ``mesh: {file: OUT.vtu}`` and ``patterns: {A: {kind: data}}`` (see
docs/data_files.md).  Exit status 2 with a message naming the missing array for bad input.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np


def convert(src: str, dst: str, angle: str, stretch: str, nu: float = 0.5, degrees: bool = False) -> int:
    """Write ``dst`` from ``src``; returns the number of triangles.  Raises ValueError naming what is
    missing."""
    import meshio

    m = meshio.read(src)
    blocks = [i for i, b in enumerate(m.cells) if b.type == "triangle"]
    if not blocks:
        raise ValueError(f"{src}: holds no triangles")
    for name in (angle, stretch):
        if name not in m.cell_data:
            raise ValueError(f"{src}: no cell data {name!r}; it has: {', '.join(sorted(m.cell_data)) or 'none'}")
    T = np.concatenate([m.cells[i].data for i in blocks])
    psi = np.concatenate([np.asarray(m.cell_data[angle][i], float).reshape(-1) for i in blocks])
    lam = np.concatenate([np.asarray(m.cell_data[stretch][i], float).reshape(-1) for i in blocks])
    if degrees:
        psi = np.radians(psi)
    pts = np.asarray(m.points, float)
    pts = np.c_[pts[:, :2], np.zeros(len(pts))]
    meshio.write(dst, meshio.Mesh(pts, [("triangle", T)], cell_data={
        "director_angle": [psi], "lambda_par": [lam], "lambda_perp": [lam ** -float(nu)]}))
    return len(T)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--angle", required=True, help="cell-data name of the director angle (radians, from x)")
    ap.add_argument("--stretch", required=True, help="cell-data name of the stretch along the director")
    ap.add_argument("--nu", type=float, default=0.5, help="lambda_perp = lambda_par ** -nu (default 0.5)")
    ap.add_argument("--degrees", action="store_true", help="the angle array is in degrees")
    a = ap.parse_args(argv)
    try:
        n = convert(a.src, a.dst, a.angle, a.stretch, a.nu, a.degrees)
    except (OSError, ValueError) as exc:
        print(f"convert_morphoshell: error: {exc}", file=sys.stderr)
        return 2
    print(f"{a.dst}: {n} triangles with director_angle, lambda_par, lambda_perp")
    return 0


if __name__ == "__main__":
    sys.exit(main())
