"""Pictures of every scene: reference domain, actuated surface, crease curvature; and an index page.

    python tools/gallery.py                 # run every scene at its shipped resolution, then draw
    python tools/gallery.py --reuse         # draw from out/<name>/final.vtu + summary.json where present
    python tools/gallery.py twin_cones --edge 0.05      # a quick look (into out/coarse-0.05/gallery/)

Per scene, into ``docs/gallery/<name>/``:

* ``reference.png`` — director lines of each pattern in its own region, the interfaces (red), the
  pattern centres (``morphsim.viz.reference.draw_reference``);
* ``surface.png`` — the actuated sheet from two views (oblique and side), faces coloured by the strain
  measure (log scale) and lightly shaded by their orientation, equal aspect;
* ``crease.png`` (scenes with interfaces between director patterns) — measured vs predicted
  dOmega/dl along each interface (``morphsim.validation.crease.crease_profiles``, drawn by
  ``morphsim.viz.crease.crease_plot``);
* ``stages.png`` (staged actuation) — the equilibrium at each level from the side, in one box.

and ``docs/gallery/index.md`` with every picture and each scene's summary numbers.  PNGs at dpi 100,
about 100 KB each.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

from morphsim.validation import check_scenes as vs
from morphsim.scene.parse import BACKENDS
from morphsim.viz.crease import crease_plot

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS_DIR = os.path.join(ROOT, "docs")
SCENES_DIR = os.path.join(ROOT, "scenes")

DPI = 100


def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def region_lookup(asm):
    """``f(points) -> pattern names`` from the reference mesh (points outside it get '')."""
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(asm.mesh.V[:, 0], asm.mesh.V[:, 1], asm.mesh.T)
    finder = tri.get_trifinder()
    names = np.array(list(asm.names) + [""], dtype=object)

    def f(points):
        t = finder(points[:, 0], points[:, 1])
        reg = np.where(t >= 0, asm.mesh.region[np.maximum(t, 0)], len(asm.names))
        return names[reg].astype(str)

    return f


def draw_reference_png(asm, path, title=""):
    from morphsim.viz.reference import draw_reference

    plt = _mpl()
    fig, ax = plt.subplots(figsize=(4.2, 4.2))
    draw_reference(ax, asm.patterns, asm.domain, asm.interfaces, regions=region_lookup(asm), density=28)
    for k, name in enumerate(asm.names):
        seed = asm.scene.regions[name]
        ax.annotate(name, seed, fontsize=9, fontweight="bold", ha="center", va="center",
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="0.5", alpha=0.8))
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _face_colours(x, T, strain, vmin=1e-4, vmax=1e-2):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    s = np.clip(np.log10(np.maximum(strain, vmin)), math.log10(vmin), math.log10(vmax))
    col = cmap((s - math.log10(vmin)) / (math.log10(vmax) - math.log10(vmin)))
    e1, e2 = x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]
    n = np.cross(e1, e2)
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    light = np.array([-0.4, -0.5, 0.77])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.abs(n @ light)
    col[:, :3] *= shade[:, None]
    return col


def smoothed_strain(T, strain, n):
    """Per-triangle strain averaged over the triangle's vertices' neighbourhoods (one smoothing pass: the
    picture shows the field, not the triangle-to-triangle scatter)."""
    acc = np.zeros(n)
    cnt = np.zeros(n)
    for k in range(3):
        np.add.at(acc, T[:, k], strain)
        np.add.at(cnt, T[:, k], 1.0)
    v = acc / np.maximum(cnt, 1)
    return v[T].mean(axis=1)


def _draw_3d(fig, rect, xc, T, col, lo, hi, elev, azim, zoom, title):
    """One 3D view of the faces ``xc[T]`` coloured ``col`` in the box ``lo .. hi`` (equal aspect, no axes)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = fig.add_axes(rect, projection="3d")
    ax.add_collection3d(Poly3DCollection(xc[T], facecolors=col, edgecolors=col, linewidths=0.3))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(np.maximum(hi - lo, 1e-3), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    ax.set_title(title, fontsize=8, y=0.95)
    return ax


def _strain_bar(fig, rect):
    import matplotlib

    cax = fig.add_axes(rect)
    sm = matplotlib.cm.ScalarMappable(norm=matplotlib.colors.LogNorm(1e-4, 1e-2), cmap="viridis")
    cb = fig.colorbar(sm, cax=cax)
    cb.set_label("strain", fontsize=7)
    cb.ax.tick_params(labelsize=6)


def draw_stages_png(asm, stages, out_dir, path, title=""):
    """Staged actuation: the equilibrium at each level (``final_<s>.vtu``) from the side (along +y), in one
    box so that the heights compare, faces coloured by the strain against that level's programmed metric."""
    from morphsim.io.data import read_mesh

    from morphsim.sim.measures import strain, triangle_metric

    plt = _mpl()
    T = asm.model.T
    shapes = []
    for st in stages:
        f = os.path.join(out_dir, st["vtu"] or "")
        if st["vtu"] and os.path.isfile(f):
            x = np.asarray(read_mesh(f).points, dtype=np.float64)
            eps = strain(triangle_metric(x, T, asm.model.Dinv), asm.model.programmed_metric(st["s"]))
            shapes.append((st["s"], x - 0.5 * (x.min(axis=0) + x.max(axis=0)), eps))
    if not shapes:
        return False
    lo = np.min([x.min(axis=0) for _, x, _ in shapes], axis=0)
    hi = np.max([x.max(axis=0) for _, x, _ in shapes], axis=0)
    fig = plt.figure(figsize=(2.3 * len(shapes) + 0.6, 2.6))
    w = 0.92 / len(shapes)
    for k, (s, x, eps) in enumerate(shapes):
        col = _face_colours(x, T, smoothed_strain(T, eps, len(x)))
        _draw_3d(fig, [0.01 + w * k, 0.0, w, 0.88], x, T, col, lo, hi, 12, -90, 1.3, f"s = {s:g}")
    _strain_bar(fig, [0.94, 0.2, 0.012, 0.6])
    fig.suptitle(title, fontsize=9, y=0.99)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return True


def draw_surface_png(asm, x, strain, path, title=""):
    """Two views of the actuated surface (equal aspect, axes hidden; the scale bar is the disc radius),
    faces coloured by the strain measure (log scale 1e-4 .. 1e-2, smoothed over neighbours) and shaded."""
    plt = _mpl()
    T = asm.model.T
    xc = x - 0.5 * (x.min(axis=0) + x.max(axis=0))
    col = _face_colours(xc, T, smoothed_strain(T, strain, len(x)))
    lo, hi = xc.min(axis=0), xc.max(axis=0)
    fig = plt.figure(figsize=(8.0, 3.4))
    views = ((30, -60, "oblique view"), (3, -90, "side view (along +y)"))
    for k, (elev, azim, lab) in enumerate(views):
        _draw_3d(fig, [0.0 + 0.44 * k, 0.0, 0.46, 0.9], xc, T, col, lo, hi, elev, azim, 1.15 if k == 0 else 1.35, lab)
    _strain_bar(fig, [0.91, 0.2, 0.015, 0.6])
    h = float(hi[2] - lo[2])
    fig.text(0.01, 0.02, f"height range {h:.2f}, footprint {hi[0] - lo[0]:.2f} x {hi[1] - lo[1]:.2f} "
             "(reference disc radius 1)", fontsize=7)
    fig.suptitle(title, fontsize=9, y=0.99)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _row(res):
    so = res["strain_outside"]
    shape = vs.exact_rms(res)
    cr = "; ".join(vs.crease_text(c) for c in res.get("crease", [])) or "–"
    return (f"| {'yes' if res.get('converged') else 'NO'} | {res.get('steps')} | {vs.fmt(res.get('wall_s'), '{:.0f}')} | "
            f"{res['triangles']} | {so['rms']:.1e} / {so['p95']:.1e} / {so['max']:.1e} | {vs.fmt(shape)} | {cr} |")


def write_index(entries, path, note=""):
    lines = ["# Scene gallery", "",
             "Generated by `python tools/gallery.py`" + (f" ({note})" if note else "") + ".  For each scene: the "
             "reference domain (director lines per region, interfaces red), the actuated surface from two views "
             "coloured by the strain measure, and where it has interfaces between director patterns the measured "
             "(angle deficits, red) vs predicted (`crease_gc`, blue) concentrated Gaussian curvature per reference "
             "length.  Numbers as in [validation.md](../validation.md): strain outside the blunted zones "
             "(rms / p95 / max), RMS distance to the exact isometry (cones, two circle patterns), crease error "
             "(L2-relative, or absolute rms where the prediction is ~0).", ""]
    lines.append("| scene | figure | conv. | steps | wall s | triangles | strain rms / p95 / max | exact RMS | crease err | branch |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|")
    for name, res in entries:
        fig = res.get("header", "").split(":")[0]
        lines.append(f"| [{name}](#{name}) | {fig} {_row(res)} {vs.branch_text(res)} |")
    lines.append("")
    for name, res in entries:
        lines += [f"## {name}", "", f"`{res.get('file', '')}` — {res.get('header', '')}", "",
                  "| conv. | steps | wall s | triangles | strain rms / p95 / max | exact RMS | crease err |",
                  "|---|---|---|---|---|---|---|", _row(res), "", f"Branch: {vs.branch_text(res)}", "",
                  f"![reference]({name}/reference.png) ![surface]({name}/surface.png)", ""]
        if res.get("crease"):
            lines += [f"![crease]({name}/crease.png)", ""]
        if len(res.get("stages") or []) > 1:
            lines += [f"![stages]({name}/stages.png)", ""]
        if os.path.isfile(os.path.join(os.path.dirname(path), name, "target.png")):
            lines += [f"![target and result]({name}/target.png)", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*", help="scene names or files (default: all of scenes/)")
    ap.add_argument("--reuse", action="store_true", help="read out/<name>/final.vtu + summary.json when present")
    ap.add_argument("--edge", type=float, default=None, help="coarser mesh.edge (pictures into out/coarse-EDGE/gallery)")
    ap.add_argument("--backend", choices=BACKENDS, default=None)
    ap.add_argument("--out", default=None, help="gallery folder (default docs/gallery)")
    args = ap.parse_args(argv)
    out = args.out or (os.path.join(DOCS_DIR, "gallery") if args.edge is None
                       else os.path.join(ROOT, "out", f"coarse-{args.edge:g}", "gallery"))
    os.makedirs(out, exist_ok=True)

    entries = []
    for p in vs.scene_paths(args.scenes, SCENES_DIR):
        t = time.perf_counter()
        res, asm, x = vs.run_one(p, edge=args.edge, backend=args.backend, reuse=args.reuse,
                                 out_root=os.path.join(ROOT, "out"))
        name = res["scene"]
        d = os.path.join(out, name)
        os.makedirs(d, exist_ok=True)
        draw_reference_png(asm, os.path.join(d, "reference.png"), f"{name}: reference")
        ev = asm.evaluate(x)
        draw_surface_png(asm, x, ev["strain"], os.path.join(d, "surface.png"), f"{name}: actuated")
        if res.get("crease"):
            n = len(res["crease"])
            crease_plot(res, os.path.join(d, "crease.png"), name, figsize=(4.6 * n if n > 1 else 6.0, 3.3))
        if len(res.get("stages") or []) > 1:
            draw_stages_png(asm, res["stages"], res["out_dir"], os.path.join(d, "stages.png"),
                            f"{name}: the equilibrium at each actuation level")
        entries.append((name, res))
        print(f"[{name}] pictures in {d} ({time.perf_counter() - t:.0f} s)", flush=True)
    if not args.scenes:
        write_index(entries, os.path.join(out, "index.md"),
                    "shipped resolution" if args.edge is None else f"mesh.edge {args.edge}")
    else:
        # only some scenes redrawn: keep the index listing all whose pictures exist, numbers from docs/validation.json
        import json

        known = dict(entries)
        jp = os.path.join(DOCS_DIR, "validation.json") if args.edge is None else os.path.join(
            ROOT, "out", f"coarse-{args.edge:g}", "validation.json")
        if os.path.isfile(jp):
            with open(jp) as fh:
                for r in json.load(fh):
                    if r["scene"] not in known and os.path.isdir(os.path.join(out, r["scene"])):
                        known[r["scene"]] = r
        order = {os.path.splitext(os.path.basename(q))[0]: i for i, q in enumerate(vs.scene_paths(None, SCENES_DIR))}
        write_index(sorted(known.items(), key=lambda kv: order.get(kv[0], 1e9)), os.path.join(out, "index.md"),
                    "shipped resolution" if args.edge is None else f"mesh.edge {args.edge}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
