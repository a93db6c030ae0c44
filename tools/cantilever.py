"""The clamped plate under its own weight against beam theory: small deflection (Euler-Bernoulli) and
large deflection (the elastica), for a wide plate (cylindrical bending: the plate modulus) and a narrow strip
(free anticlastic bending: the beam modulus).

    python tools/cantilever.py                    # the table in docs/cantilever.md / .json
    python tools/cantilever.py --quick            # edges 0.04 and 0.02 only

Beam theory (derived here, not taken from a paper): a cantilever of free length L, clamped at s = 0, under
a dead load q per unit reference area (gravity on the mass density h, q = rho g h), bends with the angle
theta(s) (downwards) obeying  D theta'' = -q (L - s) cos(theta),  theta(0) = 0, theta'(L) = 0  (the moment at
s is the load beyond it times its lever arm; D per unit width).  Its tip deflection is  int_0^L sin(theta) ds;
for small theta  theta' = q (L - s)^2 / (2 D)  and the tip deflection is  q L^4 / (8 D)  (Euler-Bernoulli).
The elastica is solved with scipy's solve_bvp (tolerance 1e-10).  Which D:

* a wide plate (width b >> L) bends cylindrically (plane strain across): the plate modulus
  D = E h^3 / (12 (1 - nu^2)) = mu h^3 / 3 (incompressible, E = 3 mu, nu = 1/2), morphsim's calibration;
* a narrow strip (b << L) at small deflection bends with free anticlastic curvature: the beam modulus
  E h^3 / 12 = mu h^3 / 4, so it deflects 4/3 times the plate value.

Measured two ways on the relaxed sheet (the vertices of the centre band, |y| <= b/10):

* ``D_fit``: the small-deflection shape fitted, by linear least squares on the free part (s > 0.2 L), to
  the Euler-Bernoulli form ``z = a + c1 s - q (L - s)^4 / (24 D_fit)`` measured from the free edge: the moment
  beyond a section does not depend on where the clamp is, so this needs no clamp line;
* the tip deflection against the beam theory of the free length ``L_eff`` = free edge minus the clamp line,
  taken as the mean position of the clamp's inner held vertices (a side clamp holds the side's vertices and
  every vertex of a triangle touching them, ``morphsim.pipeline.loads.select_vertices``); their spread moves
  ``L_eff`` and so the prediction by 4 x spread / L: stated beside each number;
* ``L_fit``: the free length at which the fitted shape's slope vanishes (the clamp the free part sees); and
  the tip against the theory with ``D_fit`` and ``L_fit`` (for the elastica: those of the small-deflection
  run on the same mesh), which takes the calibration's error and the clamp out.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

H = 0.01
CASES = {"wide": (0.5, 2.0), "narrow": (1.0, 0.2)}        # (free length L, width b)


def elastica_tip(L: float, q: float, D: float) -> float:
    """Tip deflection of the cantilever elastica (module docstring) under the dead load ``q``."""
    from scipy.integrate import solve_bvp

    s = np.linspace(0.0, L, 401)
    lin = q * (L ** 3 - (L - s) ** 3) / (6 * D)              # the small-deflection angle as the first guess

    def f(s, y):
        return np.vstack([y[1], -q * (L - s) * np.cos(y[0]) / D])

    sol = solve_bvp(f, lambda a, b: np.array([a[0], b[1]]), s, np.vstack([np.minimum(lin, 1.4), 0 * s]),
                    tol=1e-10, max_nodes=100000)
    assert sol.success, sol.message
    ss = np.linspace(0.0, L, 20001)
    th = sol.sol(ss)[0]
    return float(np.trapezoid(np.sin(th), ss))


def run_case(kind: str, edge: float, g: float):
    from morphsim.pipeline.run import run_scene
    from morphsim.scene.parse import parse_scene

    L, b = CASES[kind]
    raw = {"name": f"cantilever_{kind}", "material": {"lambda_par": 1.0, "lambda_perp": 1.0, "thickness": H},
           "domain": {"rectangle": {"width": L, "height": b}}, "mesh": {"edge": edge},
           "patterns": {"A": {"kind": "uniform", "angle": 0.0, "buckle": "none"}},
           "constraints": [{"clamp": "left"}], "loads": {"gravity": [0.0, 0.0, -g]},
           "output": {"every": 1000, "record": False, "vtu": False}}
    t = time.perf_counter()
    res = run_scene(parse_scene(raw), out_dir=os.path.join(ROOT, "out", "cantilever", f"{kind}_{edge:g}_{g:.3g}"))
    wall = time.perf_counter() - t
    m = res.assembly.model
    X, x = m.X, res.x
    held = m.free[:, 2] == 0
    x0, xL = X[:, 0].min(), X[:, 0].max()
    row2 = held & (X[:, 0] > x0 + 1e-9)
    clamp, spread = float(X[row2, 0].mean()), float(X[row2, 0].std())
    band = np.abs(X[:, 1]) <= 0.1 * b
    tip = band & (np.abs(X[:, 0] - xL) < 1e-9)
    return {"kind": kind, "L": L, "b": b, "edge": edge, "g": g, "triangles": m.n_triangles,
            "converged": bool(res.summary["converged"]), "residual": res.summary["residual"], "wall_s": wall,
            "L_eff": xL - clamp, "clamp_spread": spread, "tip": float(-x[tip, 2].mean()),
            "band_X": X[band].tolist(), "band_x": x[band].tolist(), "xL": xL}


def fit_D(r: dict, q: float):
    """``(D_fit, L_fit)`` of the module docstring: least squares of z = a + c1 s + c4 (xL - s)^4 on the free
    part; ``L_fit`` the free length where the fitted slope vanishes, ``c1 = 4 c4 L_fit^3``."""
    X, x = np.asarray(r["band_X"]), np.asarray(r["band_x"])
    s = X[:, 0]
    free = s > s.min() + 0.2 * (r["xL"] - s.min())
    A = np.c_[np.ones(free.sum()), s[free], (r["xL"] - s[free]) ** 4]
    c = np.linalg.lstsq(A, x[free, 2], rcond=None)[0]
    return -q / (24.0 * c[2]), float(np.cbrt(c[1] / (4.0 * c[2])))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    edges = (0.04, 0.02) if args.quick else (0.04, 0.02, 0.01)
    D_plate, D_beam = H ** 3 / 3.0, H ** 3 / 4.0
    rows = []
    for kind in CASES:
        L = CASES[kind][0]
        D_ref = D_plate if kind == "wide" else D_beam
        for small in (True, False):
            if not small and kind == "narrow":
                continue                         # large deflection of a narrow strip: anticlastic, not a beam
            # small: Euler-Bernoulli tip 1 % of L; large: the elastica's tip at about 35 % of L
            g = (0.01 if small else 0.45) * 8 * D_ref * L / (H * L ** 4)
            q = H * g
            for edge in edges:
                r = run_case(kind, edge, g)
                Le = r["L_eff"]
                D_fit, L_fit = fit_D(r, q) if small else (None, None)
                theory = (q * Le ** 4 / (8 * D_ref)) if small else elastica_tip(Le, q, D_ref)
                if not small:
                    # the elastica of the small-deflection fit's own stiffness and free length (same edge):
                    # what is left once the calibration's error (D_fit) and the clamp (L_fit) are taken out
                    ref = next(p for p in rows if p["kind"] == kind and p["edge"] == edge and p["deflection"] == "small")
                    fitted = elastica_tip(ref["L_fit"], q, ref["D_fit_ratio"] * D_ref)
                row = {k: v for k, v in r.items() if not k.startswith("band")}
                row.update(deflection="small" if small else "large", theory="Euler-Bernoulli" if small else "elastica",
                           modulus="plate mu h^3/3" if kind == "wide" else "beam mu h^3/4",
                           tip_theory=theory, tip_ratio=r["tip"] / theory, tip_over_L=r["tip"] / Le,
                           L_eff_uncertainty=4 * r["clamp_spread"] / Le,
                           D_fit_ratio=D_fit / D_ref if small else None, L_fit=L_fit,
                           tip_ratio_fitted=None if small else r["tip"] / fitted)
                rows.append(row)
                print(f"{kind:6s} {row['deflection']:5s} edge {edge:<5g} {r['triangles']:6d} tri: tip/theory "
                      f"{row['tip_ratio']:.4f} (+-{row['L_eff_uncertainty']:.3f}), tip/L {row['tip_over_L']:.3f}"
                      + (f", D_fit/D {row['D_fit_ratio']:.4f}, L_fit {row['L_fit']:.4f} L_eff {Le:.4f}" if small
                         else f", tip/elastica(D_fit, L_fit) {row['tip_ratio_fitted']:.4f}") + f", {r['wall_s']:.1f} s", flush=True)
    with open(os.path.join(ROOT, "docs", "cantilever.json"), "w") as fh:
        json.dump(rows, fh, indent=1)
    write_md(rows, os.path.join(ROOT, "docs", "cantilever.md"))
    return 0


def write_md(rows, path):
    from morphsim.base.machine import cpu_name

    lines = ["# The clamped plate under its own weight against beam theory", "",
             f"Generated by `python tools/cantilever.py` ({cpu_name()}, {os.cpu_count()} cores).  h = {H}; the derivations, the two "
             "measurements and the clamp line: the tool's docstring.  tip/theory: the measured tip deflection of "
             "the centre band over the theory's for the free length L_eff (± the clamp row's spread); D_fit / D: "
             "the bending stiffness fitted to the small-deflection shape (no clamp line needed) over the "
             "modulus of that row.", "",
             "| case | deflection | theory (modulus) | edge | triangles | tip / L | tip / theory | D_fit / D | L_fit / L_eff | tip / theory(D_fit, L_fit) | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['kind']} {r['L']:g} x {r['b']:g} | {r['deflection']} | {r['theory']} ({r['modulus']}) | "
                     f"{r['edge']:g} | {r['triangles']} | {r['tip_over_L']:.3f} | {r['tip_ratio']:.4f} "
                     f"(±{r['L_eff_uncertainty']:.3f}) | "
                     + (f"{r['D_fit_ratio']:.4f} | {r['L_fit'] / r['L_eff']:.4f} | " if r["D_fit_ratio"] is not None
                        else "– | – | ")
                     + (f"{r['tip_ratio_fitted']:.4f}" if r.get("tip_ratio_fitted") is not None else
                        f"{r['tip'] / (r['tip_theory'] * (r['L_fit'] / r['L_eff']) ** 4 / r['D_fit_ratio']):.4f}")
                     + f" | {r['wall_s']:.1f} |")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
