"""The strain of the extreme-contraction runs against the distance from the spiral centre, in thicknesses: is the
strain above the bar the mesh's (it falls when the edge is refined) or the sheet's own blunted tip (a function of
``r / h``, the same at every edge)?

    python tools/extreme.py --stretch auto --edge 0.04 0.02 0.01 --tag _auto   # the runs (out/extreme/<case>/)
    python tools/extreme_profile.py                                          # reads their final.vtu

For every case of ``docs/extreme<tag>.json`` (``--table``) that left a ``final.vtu``: the median strain of the
triangles whose reference centroid lies at ``r / h`` in each bin (``r`` the distance from the pattern centre,
``h`` the thickness), and the blunted zones the strain bar needs (:func:`morphsim.sim.measures.bar_zone_factor`:
the radius, in thicknesses, outside which the strain p95 is within 0.003; the runs assume 10).  Writes
``docs/extreme_profile.md``, ``.json`` and ``.png`` (one panel per lambda_par: strain against r / h, one line
per thickness and edge).
"""
from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: bin edges of r / h
BINS = (5, 7.5, 10, 15, 20, 30, 40, 60, 80, 120)


def profile(case_dir: str, h: float) -> dict:
    import meshio

    from morphsim.io.output import STRAIN_BAR
    from morphsim.sim.measures import BAR_ZONE_MAX, bar_zone_factor, feature_distance

    raw = yaml.safe_load(open(os.path.join(case_dir, "scene.yaml")))
    centres = [np.asarray(p["center"], dtype=float) for p in raw["patterns"].values()]
    m = meshio.read(os.path.join(case_dir, "final.vtu"))
    T = m.cells[0].data
    C = m.point_data["reference"][:, :2][T].mean(axis=1)
    eps = np.asarray(m.cell_data["strain"][0], dtype=float)
    r = feature_distance(C, centres, [], 1e9)
    med = []
    for a, b in zip(BINS[:-1], BINS[1:]):
        sel = (r > a * h) & (r <= b * h)
        med.append(float(np.median(eps[sel])) if sel.sum() >= 20 else None)
    zone = bar_zone_factor(eps, np.where(r <= BAR_ZONE_MAX * h, r, np.inf), h, STRAIN_BAR)
    return {"median_by_r_over_h": med, "bar_zone": zone, "triangles": int(len(T))}


def main(argv=None):
    from morphsim.sim.measures import BAR_ZONE_MAX

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", default=os.path.join(ROOT, "docs", "extreme_auto.json"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "extreme_profile"))
    args = ap.parse_args(argv)
    rows = []
    for row in json.load(open(args.table))["rows"]:
        d = os.path.join(ROOT, "out", "extreme", row["case"])
        if not (row.get("converged") and os.path.exists(os.path.join(d, "final.vtu"))):
            continue
        rows.append(dict(row, **profile(d, row["thickness"])))
    json.dump({"bins": BINS, "rows": rows}, open(args.out + ".json", "w"), indent=1)
    heads = [f"{a:g}-{b:g}" for a, b in zip(BINS[:-1], BINS[1:])]
    lines = ["# Extreme contraction: the strain against the distance from the spiral centre", "",
             f"Written by `python tools/extreme_profile.py` from the runs of `{os.path.relpath(args.table, ROOT)}`: "
             "median strain of the triangles at each distance r from the spiral centre, in thicknesses h; *bar zone*: "
             "the radius (in h, searched in steps of 1.25 from 10) outside which the strain p95 is within 0.003 "
             "(`morphsim.sim.measures.bar_zone_factor`; the runs assume 10).  Where the rows of one lambda_par and h "
             "agree from edge to edge the strain is the sheet's, not the mesh's; where the rows of one lambda_par "
             "agree from h to h it is a function of r / h (the blunted tip's own size).", "",
             "| case | triangles | strain p95 | bar zone (h) | " + " | ".join(f"r/h {x}" for x in heads) + " |",
             "|---|---|---|---|" + "---|" * len(heads)]
    for r in rows:
        cells = " | ".join("–" if v is None else f"{v:.1e}" for v in r["median_by_r_over_h"])
        z = f"> {BAR_ZONE_MAX:g}" if r["bar_zone"] is None else f"{r['bar_zone']:.3g}"
        lines.append(f"| {r['case']} | {r['triangles']} | {(r['p95'] or math.nan):.2e} | {z} | {cells} |")
    lines += ["", "![strain against r / h](extreme_profile.png)"]
    open(args.out + ".md", "w").write("\n".join(lines) + "\n")
    _plot(rows, args.out + ".png")
    print("\n".join(lines))


def _plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lams = sorted({r["lambda_par"] for r in rows}, reverse=True)
    fig, axes = plt.subplots(1, len(lams), figsize=(5.5 * len(lams), 4.2), squeeze=False, sharey=True)
    mid = [math.sqrt(a * b) for a, b in zip(BINS[:-1], BINS[1:])]
    hs = sorted({r["thickness"] for r in rows})
    colours = dict(zip(hs, ("tab:blue", "tab:orange", "tab:green", "tab:red")))
    styles = {0.04: ":", 0.02: "--", 0.01: "-"}
    for ax, lam in zip(axes[0], lams):
        for r in (r for r in rows if r["lambda_par"] == lam):
            xs = [x for x, v in zip(mid, r["median_by_r_over_h"]) if v is not None]
            ys = [v for v in r["median_by_r_over_h"] if v is not None]
            ax.loglog(xs, ys, styles.get(r["edge"], "-."), color=colours[r["thickness"]], marker=".",
                      label=f"h {r['thickness']:g}, edge {r['edge']:g}")
        ax.axhline(3e-3, color="k", lw=0.8)
        ax.axvline(10, color="grey", lw=0.8, ls=":")
        ax.set_title(f"lambda_par {lam:g} (dotted: the assumed blunted zone, 10 h)")
        ax.set_xlabel("distance from the spiral centre r / h")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("median strain (line: the bar 0.003)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
