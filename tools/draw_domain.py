"""Draw a paper-like reference figure: two patterns, their traced interfaces and the net of both families.

    python tools/draw_domain.py --preset circles --out circles.png
    python tools/draw_domain.py --preset spirals --out spirals.png --net 9

Presets (figure names are the paper source's labels):

* ``circles`` - fig. "circlecircle" (a): two concentric-circle patterns with centres (+-0.5, 0); an ellipse
  (bisector) and a hyperbola (orthogonal) through one point; the net is the elliptic/hyperbolic grid.
* ``axisym``  - fig. "elliptic_coordinates" (c): rotationally symmetric patterns alpha1 = r^1.5 at (0.5, 0)
  and alpha2 = -r^2 at (-0.5, 0), stitched along a twinning interface.
* ``spirals`` - fig. "spirals" (a): a log-spiral alpha1 = 5 pi/12 at (0.4, 0) and a circle pattern at
  (-0.4, 0), stitched along the twinning interface through the origin that separates the centres
  (the "orthogonal" family in morphsim's labels).

Left panel: the stitched reference domain (directors of each pattern in its region, interfaces in red).
Right panel: the net of both twinning families (blue: first family of the pair, orange: second).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

PRESETS = ("circles", "axisym", "spirals")


def _preset(name):
    """(title, {name: pattern}, material, domain, [(family, through)], split_by or None)."""
    import morphsim as ms

    mat = ms.LCE(0.8)
    if name == "circles":
        c = 0.5
        pats = {"1": ms.Circle((c, 0.0)), "2": ms.Circle((-c, 0.0))}
        return ("two circle patterns: ellipse (bisector) and hyperbola (orthogonal)", pats, mat, ms.Disc(1.2),
                [("bisector", (0.25, 0.45)), ("orthogonal", (0.25, 0.45))], None)
    if name == "axisym":
        c = 0.5
        pats = {"1": ms.Axisymmetric(lambda r: r ** 1.5, (c, 0.0), lambda r: 1.5 * np.sqrt(r)),
                "2": ms.Axisymmetric(lambda r: -r ** 2, (-c, 0.0), lambda r: -2 * r)}
        return ("alpha1 = r^1.5, alpha2 = -r^2: twinning interface", pats, mat, ms.Disc(1.2),
                [("bisector", (0.0, 0.0))], 0)
    if name == "spirals":
        c = 0.4
        pats = {"1": ms.LogSpiral(5 * math.pi / 12, (c, 0.0)), "2": ms.Circle((-c, 0.0))}
        return ("log-spiral (5 pi/12) and circle: twinning interface", pats, mat, ms.Disc(1.0),
                [("orthogonal", (0.0, 0.0))], 0)
    raise ValueError(f"--preset = {name!r}: allowed: {', '.join(PRESETS)}")


def _regions(domain, curve, pats):
    """Region function for a curve that splits the domain: the side containing pattern 1's centre is "1".

    The side is the polygon made of the curve and the boundary arc from its end back to its start
    (anticlockwise); a closed curve is its own polygon."""
    from matplotlib.path import Path

    if curve.closed:
        poly = curve.points
    else:
        b = domain.boundary(float(domain.size) / 512)
        ang = np.arctan2(*(b - b.mean(axis=0))[:, ::-1].T)
        a0, a1 = (math.atan2(*(p - b.mean(axis=0))[::-1]) for p in (curve.points[-1], curve.points[0]))
        span = (a1 - a0) % (2 * math.pi)
        sel = ((ang - a0) % (2 * math.pi)) < span
        arc = b[sel][np.argsort(((ang[sel] - a0) % (2 * math.pi)))]
        poly = np.vstack([curve.points, arc])
    path = Path(poly)
    names = list(pats)
    c1 = np.asarray(pats[names[0]].centers[0])
    inside1 = path.contains_point(c1)

    def regions(points):
        inside = path.contains_points(points)
        return np.where(inside == inside1, names[0], names[1])
    return regions


def draw(preset: str, out: str, n_net: int = 7, density: int = 25, dpi: int = 130) -> dict:
    from matplotlib.figure import Figure

    import morphsim as ms
    from morphsim.viz.reference import draw_interface_net, draw_reference

    title, pats, mat, domain, specs, split = _preset(preset)
    p1, p2 = pats["1"], pats["2"]
    t = time.perf_counter()
    itfs = [ms.trace_interface(p1, p2, mat, through, fam, domain=domain) for fam, through in specs]
    regions = _regions(domain, itfs[split], pats) if split is not None else None
    fig = Figure(figsize=(11, 5.2))
    ax1, ax2 = fig.subplots(1, 2)
    draw_reference(ax1, pats, domain, interfaces=itfs, regions=regions, density=density)
    ax1.set_title(title, fontsize=10)
    net = draw_interface_net(ax2, p1, p2, mat, domain, n=n_net)
    for itf in itfs:
        ax2.plot(itf.points[:, 0], itf.points[:, 1], color="red", lw=2)
    fams = ", ".join(f"{k} ({'blue' if i == 0 else 'orange'}, {len(v)} curves)" for i, (k, v) in enumerate(net.items()))
    ax2.set_title(f"net: {fams}", fontsize=10)
    for ax in (ax1, ax2):
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    return {"out": out, "seconds": time.perf_counter() - t,
            "interfaces": [(itf.family, itf.start_reason, itf.reason, round(itf.length, 4)) for itf in itfs]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="presets: " + ", ".join(PRESETS))
    ap.add_argument("--preset", choices=PRESETS, required=True, help="which paper-like figure to draw")
    ap.add_argument("--out", required=True, help="output image file (PNG, PDF, SVG ... by extension)")
    ap.add_argument("--net", type=int, default=7, help="seeds per side of the net grid (default 7)")
    ap.add_argument("--density", type=int, default=25, help="director lines across the domain (default 25)")
    ap.add_argument("--dpi", type=int, default=130)
    args = ap.parse_args(argv)
    if args.net < 1 or args.density < 2:
        ap.error("--net must be >= 1 and --density >= 2")
    info = draw(args.preset, args.out, args.net, args.density, args.dpi)
    print(f"wrote {info['out']} in {info['seconds']:.1f} s; interfaces (family, start end, forward end, length): "
          f"{info['interfaces']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
