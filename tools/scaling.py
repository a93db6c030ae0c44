"""Benchmark: time to solution against triangle count, and the fine-from-coarse start.

    python tools/scaling.py                                 # cone.yaml at edges 0.04 0.02 0.01 0.0063
    python tools/scaling.py --scene scenes/spirals.yaml --edges 0.04 0.02 0.01
    python tools/scaling.py --coarse-start                  # spirals: edge 0.04 result -> edge 0.02 start
    python tools/scaling.py --thickness 0.004 --lam 0.85 --edges 0.02 0.01 0.0063 0.004 0.0028 --tag _h0.004

**Scaling.**  Each point is a whole ``morphsim scene`` job (meshing, compilation, the dynamic ramp, the
Newton finish, outputs; no recording) in a fresh subprocess with ``mesh.edge`` replaced, the solver's
defaults otherwise (``max_steps`` raised to 400,000 so that no run stops on it).  The observed exponent is
the least-squares slope of ``log(wall)`` against ``log(triangles)``.  The edge 0.0063 cone is the
199k-triangle mesh of ``scenes/stability/large.yaml``.

**Coarse start.**  The scene is run at ``--coarse-edge``; then at its own edge with ``--start`` the coarse
``final.vtu`` (``morphsim/io/restart.py``: interpolated linearly on the coarse triangles in the reference
plane, nearest coarse vertex for fine vertices outside them; relaxed at full actuation, so the Newton
finish starts from it).  The flat start at the fine edge is the reference (energy, strain, shape).

Writes ``docs/scaling.md``, ``.json`` and ``.png`` (or ``docs/coarse_start.md`` / ``.json``).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "scaling")


def _job(raw, name, threads, extra=(), timeout=None):
    """Run ``raw`` (a scene mapping) as ``morphsim scene``; returns wall seconds, rc and the summary."""
    from morphsim.base.machine import scene_job

    d = os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "scene.yaml")
    yaml.safe_dump(raw, open(path, "w"), sort_keys=False)
    res = scene_job(path, d, ["--no-record", "--threads", str(threads), *extra], cwd=ROOT, timeout=timeout)
    return dict(res, dir=d)


def _row(res, edge):
    s = res["summary"]
    ph = s.get("phases") or {}
    nw = ph.get("newton") or {}
    return {"edge": edge, "triangles": s.get("triangles"), "vertices": s.get("vertices"), "wall_s": res["wall_s"],
            "rc": res["rc"], "converged": s.get("converged"), "residual": s.get("residual"),
            "dynamic_steps": (ph.get("dynamic") or {}).get("steps"), "dynamic_s": (ph.get("dynamic") or {}).get("wall_s"),
            "newton_iterations": nw.get("iterations"), "newton_s": nw.get("wall_s"),
            "coarse_triangles": (ph.get("coarse") or {}).get("triangles"),
            "coarse_newton_iterations": (ph.get("coarse_newton") or {}).get("iterations"),
            "coarse_newton_s": (ph.get("coarse_newton") or {}).get("wall_s"),
            "factorisations": nw.get("factorisations"), "timings": nw.get("timings_s"),
            "energy": s.get("stretch_energy", math.nan) + s.get("bend_energy", math.nan),
            "p95": (s.get("strain") or {}).get("outside", {}).get("p95"), "message": s.get("message", ""),
            "levels": (ph.get("coarse") or {}).get("levels"), "peak_memory_gb": s.get("peak_memory_gb"),
            "timed_out": res.get("timed_out", False)}


def scaling(args):
    import numpy as np

    base = yaml.safe_load(open(args.scene))
    rows = []
    for edge in args.edges:
        raw = json.loads(json.dumps(base))
        raw["name"] = f"{base['name']}_e{edge:g}".replace(".", "p")
        raw["mesh"]["edge"] = edge
        if args.thickness is not None:
            raw["material"]["thickness"] = args.thickness
        if args.lam is not None:
            raw["material"]["lambda_par"] = args.lam
        raw.setdefault("solver", {})["max_steps"] = 400000
        raw["output"] = {"every": 500, "record": False}
        res = _job(raw, raw["name"], args.threads, timeout=args.timeout)
        rows.append(_row(res, edge))
        r = rows[-1]
        print(f"edge {edge}: {r['triangles']} triangles, {r['wall_s']:.1f} s, rc {r['rc']}, converged {r['converged']}, "
              f"steps {r['dynamic_steps']} + {r['newton_iterations']} it, residual {r['residual']}", flush=True)
    ok = [r for r in rows if r["triangles"] and r["converged"]]
    N = np.array([r["triangles"] for r in ok], float)
    W = np.array([r["wall_s"] for r in ok], float)
    slope = float(np.polyfit(np.log(N), np.log(W), 1)[0]) if len(ok) >= 2 else math.nan
    from morphsim.base.machine import cpu_name

    cpu = cpu_name()
    out = os.path.join(ROOT, "docs", "scaling" + args.tag)
    json.dump({"cpu": cpu, "cores": os.cpu_count(), "threads": args.threads, "scene": args.scene, "rows": rows,
               "exponent": slope, "thickness": args.thickness, "lambda_par": args.lam}, open(out + ".json", "w"),
              indent=1)
    what = "".join(f", {k} {v:g}" for k, v in (("h", args.thickness), ("lambda_par", args.lam)) if v is not None)
    lines = [f"# Time to solution against triangle count ({os.path.relpath(args.scene, ROOT)}{what}; {cpu}, "
             f"{os.cpu_count()} cores, {args.threads} threads, no recording)", "",
             "Written by `python tools/scaling.py`.  Whole `morphsim scene` jobs (meshing, compilation, ramp, "
             "Newton finish, outputs).  With the default `solver.coarse: auto` the dynamic steps and the first Newton "
             "iterations run on the coarsest mesh (its triangles in the column; *levels*: every coarse level's "
             "edge, coarsest first).  Peak memory: the job's peak resident memory (`summary.json`).", "",
             "| edge | triangles | levels | coarse triangles | wall s | peak GB | dynamic steps | dynamic s | "
             "coarse Newton it, s | Newton it | Newton s | factorisations | residual | energy | strain p95 | converged |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cn = (f"{r['coarse_newton_iterations']}, {r['coarse_newton_s']:.1f}" if r.get("coarse_newton_iterations")
              is not None else "-")
        lv = ", ".join(f"{e:.3g}" for e in (r.get("levels") or [])) or "-"
        pk = r.get("peak_memory_gb")
        lines.append(f"| {r['edge']:g} | {r['triangles']} | {lv} | {r.get('coarse_triangles') or '-'} | "
                     f"{'timeout ' if r.get('timed_out') else ''}{r['wall_s']:.1f} | "
                     f"{'-' if pk is None else f'{pk:.2f}'} | "
                     f"{r['dynamic_steps']} | {(r['dynamic_s'] or math.nan):.1f} | {cn} | {r['newton_iterations']} | "
                     f"{(r['newton_s'] or math.nan):.1f} | "
                     f"{r['factorisations']} | {(r['residual'] or math.nan):.1e} | {r['energy']:.6e} | "
                     f"{(r['p95'] or math.nan):.2e} | {r['converged']} |")
    lines += ["", f"Observed exponent (least squares, wall ~ triangles^p over the converged runs): p = {slope:.2f}."]
    pairs = [f"{a['triangles']} -> {b['triangles']}: {math.log(b['wall_s'] / a['wall_s']) / math.log(b['triangles'] / a['triangles']):.2f}"
             for a, b in zip(ok, ok[1:])]
    if pairs:
        lines += ["", "Between neighbouring sizes (triangles: exponent): " + "; ".join(pairs) + "."]
    open(out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if len(ok) >= 2:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.loglog(N, W, "o-", label="wall (whole job)")
        nd = np.array([r["dynamic_s"] for r in ok], float)
        nn = np.array([r["newton_s"] or 0.0 for r in ok], float)
        nc = np.array([r.get("coarse_newton_s") or 0.0 for r in ok], float)
        ax.loglog(N, nd, "s--", label="dynamic ramp (coarse mesh where used)")
        if np.any(nc > 0):
            ax.loglog(N, np.maximum(nc, 1e-2), "v--", label="Newton on the coarse mesh")
        ax.loglog(N, np.maximum(nn, 1e-2), "^--", label="Newton on the scene's mesh")
        ax.set_xlabel("triangles")
        ax.set_ylabel("seconds")
        ax.set_title(f"{base['name']}: time to solution, p = {slope:.2f}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out + ".png", dpi=120)


def coarse_start(args):
    """Coarse run, flat-start fine run, fine run from the coarse result (``--start``), each a subprocess."""
    base = yaml.safe_load(open(args.scene))
    coarse = json.loads(json.dumps(base))
    coarse["name"] = base["name"] + "_coarse"
    coarse["mesh"]["edge"] = args.coarse_edge
    coarse["output"] = {"every": 500, "record": False}
    rc = _job(coarse, coarse["name"], args.threads)
    flat = json.loads(json.dumps(base))
    flat["name"] = base["name"] + "_flat"
    flat["output"] = {"every": 500, "record": False}
    rf = _job(flat, flat["name"], args.threads)
    fine = json.loads(json.dumps(base))
    fine["name"] = base["name"] + "_from_coarse"
    fine["output"] = {"every": 500, "record": False}
    rs = _job(fine, fine["name"], args.threads, ("--start", os.path.join(rc["dir"], "final.vtu")))
    d = rs["dir"]
    start_line = next((l for l in rs["stderr"].splitlines() if "start:" in l), "")
    import meshio

    sys.path.insert(0, ROOT)
    import numpy as np

    from morphsim.validation.references import shape_rms
    ma = meshio.read(os.path.join(d, "final.vtu"))
    a, b = ma.points, meshio.read(os.path.join(rf["dir"], "final.vtu")).points
    Xr, tri = ma.point_data["reference"][:, :2], ma.cells_dict["triangle"]
    u, v = Xr[tri[:, 1]] - Xr[tri[:, 0]], Xr[tri[:, 2]] - Xr[tri[:, 0]]
    size = math.sqrt(0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum())     # domain size: sqrt(area)
    rows = {"coarse": _row(rc, args.coarse_edge), "flat_start": _row(rf, base["mesh"]["edge"]),
            "from_coarse": dict(_row(rs, base["mesh"]["edge"]), start=start_line),
            "shape_diff_vs_flat": float(shape_rms(a, b, np.ones(len(a), bool)) / size)}
    from morphsim.base.machine import cpu_name

    cpu = cpu_name()
    out = os.path.join(ROOT, "docs", "coarse_start")
    json.dump({"cpu": cpu, "cores": os.cpu_count(), "threads": args.threads, "scene": args.scene, **rows},
              open(out + ".json", "w"), indent=1)
    lines = [f"# Fine from coarse ({os.path.relpath(args.scene, ROOT)}; {cpu}, {os.cpu_count()} cores, "
             f"{args.threads} threads)", "", "Written by `python tools/scaling.py --coarse-start`.", "",
             "| run | edge | triangles | wall s | dynamic steps | Newton it | residual | energy | strain p95 | converged |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for k in ("coarse", "flat_start", "from_coarse"):
        r = rows[k]
        lines.append(f"| {k} | {r['edge']:g} | {r['triangles']} | {r['wall_s']:.1f} | {r['dynamic_steps']} | "
                     f"{r['newton_iterations']} | {(r['residual'] or math.nan):.1e} | {r['energy']:.7e} | "
                     f"{(r['p95'] or math.nan):.2e} | {r['converged']} |")
    lines += ["", f"From coarse: `morphsim scene {os.path.relpath(args.scene, ROOT)} --start <coarse final.vtu>` "
              f"(wall includes the interpolation; {start_line.replace('morphsim: ', '')}).  Shape difference to "
              f"the flat start after the best rigid alignment: {rows['shape_diff_vs_flat']:.2e} of the domain size (sqrt(area) {size:.3g})."]
    open(out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=None, help="scene file (default: scenes/cone.yaml; spirals for --coarse-start)")
    ap.add_argument("--edges", type=float, nargs="*", default=[0.04, 0.02, 0.01, 0.0063])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--coarse-start", action="store_true")
    ap.add_argument("--coarse-edge", type=float, default=0.04)
    ap.add_argument("--thickness", type=float, default=None, help="material.thickness (default: the scene's)")
    ap.add_argument("--lam", type=float, default=None, help="material.lambda_par (default: the scene's)")
    ap.add_argument("--timeout", type=float, default=None, help="seconds per job (stopped: written as timeout)")
    ap.add_argument("--tag", default="", help="suffix of the output names (docs/scaling<tag>.md)")
    args = ap.parse_args(argv)
    if args.scene is None:
        args.scene = os.path.join(ROOT, "scenes", "spirals.yaml" if args.coarse_start else "cone.yaml")
    args.scene = os.path.abspath(args.scene)
    (coarse_start if args.coarse_start else scaling)(args)


if __name__ == "__main__":
    main()
