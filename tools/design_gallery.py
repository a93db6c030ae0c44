"""Designed surfaces and creases against their targets: runs ``morphsim design`` on every designed scene
(``scenes/designed_*.yaml``) and every design file (``scenes/design/*.yaml``), and writes

* ``docs/gallery/<name>/target.png`` for the scenes (next to the gallery's reference / surface pictures),
* ``docs/design/<name>.png`` for every run (the pictures ``docs/design.md`` shows),
* ``docs/design_results.md`` / ``docs/design_results.json``: the numbers of every run (target, reachable
  radius, distance to the target after rigid alignment; crease totals), the command and the CPU.

    python tools/design_gallery.py                  # everything (about 1.5 min on two cores)
    python tools/design_gallery.py designed_sphere  # one (a scene name or a design file name)
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from morphsim.design.command import report_json, run_design  # noqa: E402
from morphsim.base.machine import cpu_name  # noqa: E402


def _files(names):
    scenes = sorted(glob.glob(os.path.join(ROOT, "scenes", "designed_*.yaml")))
    designs = sorted(glob.glob(os.path.join(ROOT, "scenes", "design", "*.yaml")))
    every = scenes + designs
    if not names:
        return every
    out = []
    for n in names:
        hit = [p for p in every if os.path.splitext(os.path.basename(p))[0] == n or p.endswith(n)]
        if not hit:
            raise SystemExit(f"design_gallery: {n!r}: no designed scene or design file of that name")
        out += hit
    return out


def _row(r):
    if "surfaces" in r:
        s = r["surfaces"][0]
        a, o = s["all"], s["outside_blunted"]
        return (f"| {r['name']} | {s['target']} | {s['reachable_radius']:.4g} | {r['edge']:g} / {r['thickness']:g} | "
                f"{r['triangles']} | {a['surface_max']:.2e} ({o['surface_max']:.2e}) | {a['surface_rms']:.2e} | "
                f"{a['point_rms']:.2e} | {r['strain_p95_outside']:.2e} | {r['wall_s']:.1f} |")
    c = r["crease"]
    return (f"| {r['name']} | crease total {c['target_same_bins']:.4g} rad on y in [{c['span'][0]:.3g}, "
            f"{c['span'][1]:.3g}] (alpha {c['alpha']:.4f}, spacing {c['spacing']:g}) | - | {r['edge']:g} / "
            f"{r['thickness']:g} | {r['triangles']} | measured {c['measured_total']:.4f} rad | "
            f"{100 * c['relative_error']:.1f} % | - | {r['strain_p95_outside']:.2e} | {r['wall_s']:.1f} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="*")
    args = ap.parse_args(argv)
    results = []
    for path in _files(args.names):
        name = os.path.splitext(os.path.basename(path))[0]
        t = time.perf_counter()
        r = run_design(path, out_dir=os.path.join(ROOT, "out", "design", name), log=lambda m: None)
        print(f"{r['name']}: {time.perf_counter() - t:.1f} s", flush=True)
        os.makedirs(os.path.join(ROOT, "docs", "design"), exist_ok=True)
        shutil.copyfile(r["picture"], os.path.join(ROOT, "docs", "design", f"{r['name']}.png"))
        if os.path.dirname(path) == os.path.join(ROOT, "scenes"):
            g = os.path.join(ROOT, "docs", "gallery", r["name"])
            os.makedirs(g, exist_ok=True)
            shutil.copyfile(r["picture"], os.path.join(g, "target.png"))
        r["file"] = os.path.relpath(path, ROOT)
        results.append(r)
    lines = ["# Designed surfaces and creases against their targets", "",
             ("Written by `python tools/design_gallery.py" + "".join(" " + n for n in args.names) + "`") +
             f" on {cpu_name()} (default solver: warp, f64, Newton finish).", "",
             "Surfaces: distance of the simulated vertices to the target surface after the best rigid alignment "
             "(mirror image tried), over every vertex (in brackets: outside the blunted zone of 10 h around the "
             "centre); point rms: each vertex to its own target point (tangential slip counts).  Creases: the "
             "angle deficits within the crease strip over the bins tiling the target span, against the target.", "",
             "| run | target | reachable radius | edge / h | triangles | max distance (outside tip) | rms distance "
             "/ crease error | point rms | strain p95 | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    lines += [_row(r) for r in results]
    lines += [""] + [f"![{r['name']}](design/{r['name']}.png)" for r in results] + [""]
    if not args.names:
        with open(os.path.join(ROOT, "docs", "design_results.md"), "w") as fh:
            fh.write("\n".join(lines))
        with open(os.path.join(ROOT, "docs", "design_results.json"), "w") as fh:
            json.dump({"cpu": cpu_name(), "runs": report_json(results)}, fh, indent=1)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
