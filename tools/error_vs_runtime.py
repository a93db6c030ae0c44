"""Error against run time: how accurate is a run for the time it takes, and which settings are worth it.

    python tools/error_vs_runtime.py                 # the full sweep (78 runs, ~12 min on a shared 2-core CPU)
    python tools/error_vs_runtime.py --fine          # ... plus the cone at edge 0.01 (~7 min more)
    python tools/error_vs_runtime.py --quick         # the reduced sweep (62 runs)
    python tools/error_vs_runtime.py --resume        # only the configurations missing from the CSV
    python tools/error_vs_runtime.py --plot-only     # redo the figure, orders and Markdown from the CSV
    python tools/error_vs_runtime.py --edges 0.08 0.04 0.02 0.01 --scenes cone   # a custom edge sweep

Scenes with exact references (the error measures are ``morphsim.validation.references``'s, the same definitions as
in docs/validation.md):

* ``cone`` (``scenes/cone.yaml``): one circle pattern -> the exact cone ``morphsim.cone``; errors: the
  fitted half-angle (``validation.cone_check``: rings from ``r_min = max(0.2, 12 h)``) and the RMS
  distance to the exact cone after the best rigid alignment (``shape_rms``).
* ``circles_hyperbolic`` / ``circles_elliptic`` (``scenes/circle_hyperbolic.yaml``,
  ``scenes/circle_elliptic.yaml`` with A started down, ``BUCKLE``): two circle patterns at (+-0.4, 0) on
  the unit disc stitched along the hyperbola (orthogonal family through (0.15, 0)) or the closed ellipse
  (bisector family through (0, 0.5), A inside); exact shapes from ``morphsim.theory.cones.two_cone_isometry``
  (``validation.two_cone_check``: every assignment of the centres and both ``up`` choices, the closest
  kept); errors: ``shape_rms`` and the crease curvature ``crease_gc_err`` (``validation.crease_profile``:
  angle deficits within ``max(10 h, 3 edge)`` of the interface in bins of ``max(0.1, 3 edge)`` against
  ``crease_gc``, the length-weighted relative L2 error over the bins clear of the tips and the boundary).
* ``spirals`` (``scenes/spirals.yaml``): no exact shape; errors: the strain measures and the crease
  curvature.

Every run records ``strain_p95`` / ``strain_rms`` (outside the blunted zones, 10 thicknesses from
centres and interfaces), ``wall_s`` (the solver loop only) and ``setup_s`` (backend construction and
the first launch of every kernel, i.e. compilation or a cache read) apart.

The sweep is one-at-a-time around a base point (edge 0.04, thickness 0.01, edge-integrated metric,
springs, f64, Taichi, all threads, FIRE) plus edge sweeps of the base settings (and of a few alternatives,
on the cone).  The runs are one sweep (:mod:`morphsim.sweep.engine`: a ``zip`` group of the scene file and every
setting, :func:`sweep_run` as its runner), each in a fresh niced process (Taichi's runtime is global to a
process), ``--workers`` at a time (default 1: the timings are the point), into ``out/error_vs_runtime/``
(the sweep's own table there too).  The rows are appended to the CSV when the sweep ends (Ctrl-C
included); ``--resume`` skips the configurations already in the CSV and keeps the runs complete in the
sweep's folder.

Outputs: ``docs/error_vs_runtime.csv`` (one row a run), ``docs/error_vs_runtime.png`` (log-log error
against wall time, one panel per error measure, Pareto fronts highlighted) and
``docs/error_vs_runtime.md`` (table, figure, observed orders in the edge length, a guide).
"""
from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs")

SCENE_FILES = {"cone": "scenes/cone.yaml", "circles_hyperbolic": "scenes/circle_hyperbolic.yaml",
               "circles_elliptic": "scenes/circle_elliptic.yaml", "spirals": "scenes/spirals.yaml"}
#: changes to a shipped scene for this sweep: the elliptic rows measure the dimple branch (A starts down,
#: the cap inverted); the shipped scene starts both up (the pointed-cap branch)
BUCKLE = {"circles_elliptic": {"A": "down"}}

BASE = {"edge": 0.04, "thickness": 0.01, "metric": "edge", "stretch": "springs", "precision": "f64",
        "backend": "taichi", "threads": 2, "damping": "fire", "dt_safety": 1.2,
        "ramp_steps": 2000}

COLUMNS = ["scene", "variation", "edge", "thickness", "metric", "stretch", "precision", "backend", "threads",
           "damping", "dt_safety", "ramp_steps", "triangles", "steps", "wall_s", "setup_s", "prep_s", "strain_p95", "strain_rms",
           "cone_angle_err_deg", "shape_rms", "crease_gc_err", "converged", "reason", "source"]
ERRORS = ["strain_p95", "strain_rms", "cone_angle_err_deg", "shape_rms", "crease_gc_err"]
ERROR_LABEL = {"strain_p95": "strain p95 (outside blunted zones)", "strain_rms": "strain RMS (outside)",
               "cone_angle_err_deg": "|cone half-angle error| (deg)", "shape_rms": "RMS distance to exact shape",
               "crease_gc_err": "crease curvature rel. L2 error"}
KEY = ("scene", "edge", "thickness", "metric", "stretch", "precision", "backend", "threads", "damping", "dt_safety",
       "ramp_steps")


# ----------------------------------------------------------------------------------------------
# scenes
# ----------------------------------------------------------------------------------------------
def scene_raw(name: str):
    """The scene mapping (the shipped YAML file with this sweep's ``BUCKLE`` changes) and its file."""
    import yaml

    with open(os.path.join(ROOT, SCENE_FILES[name]), encoding="utf-8") as fh:
        raw = yaml.safe_load(fh)
    for pattern, side in BUCKLE.get(name, {}).items():
        raw["patterns"][pattern]["buckle"] = side
    return raw, SCENE_FILES[name]


def configure(raw: dict, cfg: dict, max_steps: int) -> dict:
    raw = copy.deepcopy(raw)
    raw["mesh"] = dict(raw.get("mesh") or {}, edge=float(cfg["edge"]))
    raw["material"] = dict(raw["material"], thickness=float(cfg["thickness"]))
    raw["model"] = dict(raw.get("model") or {}, metric=cfg["metric"], stretch=cfg["stretch"])
    raw["solver"] = dict(raw.get("solver") or {}, backend=cfg["backend"], precision=cfg["precision"],
                         threads=int(cfg["threads"]), damping=cfg["damping"], dt_safety=float(cfg.get("dt_safety", 1.2)),
                         ramp_steps=int(cfg.get("ramp_steps", 2000)), max_steps=int(cfg.get("max_steps", max_steps)))
    raw["output"] = {"record": False, "vtu": False, "every": 10 ** 9}
    return raw


# ----------------------------------------------------------------------------------------------
# error measures against the exact references
# ----------------------------------------------------------------------------------------------
def errors(asm, x, ev) -> dict:
    """All error measures of a final state ``x`` (``ev``: ``Assembly.evaluate``), by ``morphsim.validation.references``:
    the strain statistics outside the blunted zones; a single cone's |half-angle error| (degrees) and
    distance to the exact cone; a two-circle scene's distance to the closest exact two-cone isometry; the
    crease error of the first interface (``crease_profile``; NaN where the prediction is ~0)."""
    from morphsim.validation import references as validation
    from morphsim.validation.crease import crease_profile

    out = {k: math.nan for k in ERRORS}
    summ = ev["summary"]["outside"]
    out["strain_p95"], out["strain_rms"] = summ["p95"], summ["rms"]
    vm = validation.outside_vertices(asm, ev["mask"])
    c = validation.cone_check(asm, x, vm)
    if c is not None:
        out["cone_angle_err_deg"], out["shape_rms"] = abs(c.half_angle_error_deg), c.shape_rms
    t = validation.two_cone_check(asm, x, vm)
    if t is not None:
        out["shape_rms"] = t.shape_rms
    if asm.interfaces:
        cr = crease_profile(asm, x, 0)
        if cr is not None and cr.l2_rel is not None:
            out["crease_gc_err"] = cr.l2_rel
    return out


# ----------------------------------------------------------------------------------------------
# one run (in a subprocess)
# ----------------------------------------------------------------------------------------------
def run_one(cfg: dict, max_steps: int) -> dict:
    """One configuration in this process (the sweep runs :func:`sweep_run` in a fresh one instead)."""
    from morphsim.scene.parse import parse_scene

    raw, source = scene_raw(cfg["scene"])
    row = dict(cfg)
    row.update(measure(parse_scene(configure(raw, cfg, max_steps)), source))
    return row


def measure(scene, source: str) -> dict:
    """Mesh, kernels (first launch of each: set-up), solve and :func:`errors` of a configured scene."""
    import numpy as np

    from morphsim.pipeline.assemble import assemble, scene_initial_shape
    from morphsim.pipeline.run import make_backend
    from morphsim.solvers.relax import solve

    t = time.perf_counter()
    asm = assemble(scene)
    prep = time.perf_counter() - t
    x0 = scene_initial_shape(asm)
    t = time.perf_counter()
    be, _ = make_backend(asm.model, scene.solver)
    # first launch of every kernel the solver uses: compilation (or a cache read) is set-up time
    be.set_state(x0, np.zeros_like(x0))
    be.step(0.0, 0.0, 0.0)
    be.mix(0.0, 0.0)
    be.zero_velocity()
    be.get_state()
    setup = time.perf_counter() - t
    res = solve(be, asm.model, scene.solver, x0, every=10 ** 9)
    ev = asm.evaluate(res.x, 1.0)
    row = {}
    row.update(triangles=asm.model.n_triangles, steps=res.steps, wall_s=res.wall_s, setup_s=setup, prep_s=prep,
               converged=bool(res.converged), reason=res.reason, source=source)
    row.update(errors(asm, res.x, ev))
    return row


NICE_ENV = "MORPHSIM_EVR_NICE"


def sweep_run(scene, out_dir: str) -> dict:
    """The sweep's runner (``runner: tools/error_vs_runtime.py:sweep_run``): :func:`run_one`'s measurement
    of the run's scene (already configured by the sweep); returns a summary with the row under ``evr``."""
    os.nice(int(os.environ.get(NICE_ENV, "0")))
    with open(os.path.join(out_dir, "params.json")) as fh:
        base = json.load(fh)["base"]
    row = measure(scene, os.path.relpath(base, ROOT))
    return {"scene": scene.name, "converged": row["converged"], "reason": row["reason"], "steps": row["steps"],
            "wall_s": row["wall_s"], "strain_ok": True, "evr": row}


#: the sweep's keys of a configuration: config key -> scene key
SCENE_KEYS = {"edge": "mesh.edge", "thickness": "material.thickness", "metric": "model.metric",
              "stretch": "model.stretch", "precision": "solver.precision", "backend": "solver.backend",
              "threads": "solver.threads", "damping": "solver.damping", "dt_safety": "solver.dt_safety",
              "ramp_steps": "solver.ramp_steps", "max_steps": "solver.max_steps"}


def sweep_spec(runs, max_steps: int, timeout: float):
    """The configurations as one sweep: a zip group of the scene file (``base``), :data:`SCENE_KEYS` and
    the buckle of pattern A (``BUCKLE``)."""
    from morphsim.sweep.spec import parse_sweep

    cols = {"base": [os.path.join(ROOT, SCENE_FILES[c["scene"]]) for _, c in runs]}
    for k, key in SCENE_KEYS.items():
        conv = float if k in ("edge", "thickness", "dt_safety") else int if k in ("threads", "ramp_steps",
                                                                                  "max_steps") else str
        cols[key] = [conv(c.get(k, max_steps if k == "max_steps" else BASE.get(k))) for _, c in runs]
    cols["patterns.A.buckle"] = [BUCKLE.get(c["scene"], {}).get("A", scene_raw(c["scene"])[0]["patterns"]["A"]
                                                               .get("buckle", "up")) for _, c in runs]
    raw = {"name": "error_vs_runtime", "base": cols["base"][0],
           "set": {"output.record": False, "output.vtu": False, "output.every": 10 ** 9},
           "vary": {"zip": [cols]}, "collect": ["summary.evr"], "timeout_s": timeout,
           "runner": os.path.abspath(__file__) + ":sweep_run"}
    return parse_sweep(raw, os.path.join(ROOT, "tools", "error_vs_runtime_sweep.yaml"))


# ----------------------------------------------------------------------------------------------
# the sweep
# ----------------------------------------------------------------------------------------------
def plan(quick: bool, scenes, edges=None, fine: bool = False):
    """(variation label, config) pairs: edge sweeps of the base settings plus one-at-a-time variations.

    Full: edges 0.08 .. 0.02 on every scene (the cone down to 0.014; ``fine``: also 0.01), thickness 0.03 .. 0.003, the other
    settings once each at the base edge 0.04, the thin sheet (h 0.003) also at edges 0.028 and 0.02, and the
    cone's cheap alternatives (f32, centroid metric, neo-Hookean) at edges 0.08 and 0.028.  Quick: edges
    down to 0.028, three thicknesses, backend and threads only on the cone and the spirals.  Runs that
    cannot reach the tolerance are capped: f32 (its residual stalls at ~1e-4) and kinetic damping at the
    default step (it locks up, see the Markdown) at 30000 steps."""
    runs = []

    def add(label, scene, **over):
        cfg = dict(BASE, scene=scene, **over)
        runs.append((label, cfg))

    default_edges = edges is None
    if default_edges:
        edges = [0.08, 0.056, 0.04, 0.028] if quick else [0.08, 0.056, 0.04, 0.028, 0.02]
    for sc in scenes:
        for e in edges:
            add("base" if e == BASE["edge"] else "edge", sc, edge=e)
        if sc == "cone" and not quick and default_edges:
            add("edge", sc, edge=0.014)
            if fine:
                add("edge", sc, edge=0.01)           # 80k triangles, ~7 min here
        thick = [0.03, 0.005, 0.003] if quick else [0.03, 0.02, 0.005, 0.003]
        for h in thick:
            add("thickness", sc, thickness=h)
        if sc == "cone" and not quick:
            # the thin sheet on finer meshes: at the default ramp it wrinkles and stalls (capped), with a
            # ramp ~0.2 periods of the slowest bending mode long it converges
            add("thickness", sc, thickness=0.003, edge=0.028, max_steps=40000)
            for e in (0.028, 0.02):
                add("thickness", sc, thickness=0.003, edge=e, ramp_steps=12000)
        add("metric", sc, metric="centroid")
        add("stretch", sc, stretch="neo_hookean")
        add("precision", sc, precision="f32", max_steps=30000)
        add("damping", sc, damping="kinetic", max_steps=30000)
        add("damping", sc, damping="kinetic", dt_safety=0.7)
        add("damping", sc, damping="viscous")
        if sc in ("cone", "spirals") or not quick:
            add("backend", sc, backend="warp")
            add("threads", sc, threads=1)
    # edge sweeps of the cheaper alternatives on the cone (Pareto candidates)
    if "cone" in scenes:
        for e in (0.08, 0.028):
            add("edge", "cone", edge=e, precision="f32", max_steps=30000)
            add("edge", "cone", edge=e, metric="centroid")
            add("edge", "cone", edge=e, stretch="neo_hookean")
    seen, out = set(), []
    for label, cfg in runs:
        k = key_of(cfg)
        if k not in seen:
            seen.add(k)
            out.append((label, cfg))
    return out


def key_of(row) -> tuple:
    out = []
    for c in KEY:
        v = row.get(c, BASE.get(c))
        if v in ("", None):
            v = BASE.get(c)
        if c in ("edge", "thickness", "dt_safety"):
            v = round(float(v), 6)
        elif c in ("threads", "ramp_steps"):
            v = int(float(v))
        out.append(v)
    return tuple(out)


def read_csv(path):
    if not os.path.isfile(path):
        return []
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for c in ("edge", "thickness", "dt_safety", "wall_s", "setup_s", "prep_s") + tuple(ERRORS):
            try:
                r[c] = float(r[c])
            except (TypeError, ValueError):
                r[c] = math.nan
        for c in ("triangles", "steps", "threads", "ramp_steps"):
            r[c] = int(float(r[c])) if r.get(c) not in ("", None) else (BASE.get(c) or 0)
        if not math.isfinite(r["dt_safety"]):
            r["dt_safety"] = BASE["dt_safety"]
        r["converged"] = str(r["converged"]) == "True"
    return rows


def append_csv(path, row):
    new = not os.path.isfile(path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "a", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow({k: (f"{row[k]:.6g}" if isinstance(row.get(k), float) else row.get(k)) for k in COLUMNS})


def sweep(args):
    from morphsim.sweep.engine import run_sweep

    runs = plan(args.quick, args.scenes, args.edges, args.fine)
    done = {key_of(r) for r in read_csv(args.csv)} if args.resume else set()
    if not args.resume and os.path.isfile(args.csv):
        os.remove(args.csv)
    todo = [(label, cfg) for label, cfg in runs if key_of(cfg) not in done]
    print(f"{len(runs)} runs ({len(runs) - len(todo)} already in {args.csv})", flush=True)
    if not todo:
        return
    os.environ[NICE_ENV] = str(args.nice)
    for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(k, str(os.cpu_count()))     # BLAS as in a plain run (the sweep's default is 1)
    spec = sweep_spec(todo, args.max_steps, args.timeout)
    res = run_sweep(spec, args.out, workers=args.workers, resume=args.resume,
                    log=lambda m: print(f"morphsim: {m}", file=sys.stderr, flush=True))
    for r in res.rows:
        label, cfg = todo[r["run"]]
        got = json.loads(r["summary.evr"]) if r.get("summary.evr") else None
        row = dict(cfg, variation=label)
        if got is not None:
            row.update(got)
        else:
            row.update(triangles=0, steps=0, wall_s=r["run_s"] or math.nan, setup_s=math.nan, prep_s=math.nan,
                       converged=False, reason="timeout" if "timeout_s" in (r["error"] or "") else "error",
                       source="")
            row.update({k: math.nan for k in ERRORS})
            print(f"{cfg['scene']} {label}: {r['error']}", file=sys.stderr)
        append_csv(args.csv, row)
    print(f"appended {len(res.rows)} rows to {args.csv}" + (" (interrupted: --resume runs the rest)"
                                                            if res.interrupted else ""), flush=True)


# ----------------------------------------------------------------------------------------------
# analysis: orders, Pareto fronts, figure, Markdown
# ----------------------------------------------------------------------------------------------
def is_base_settings(r, but=("edge",)):
    return all(str(r[k]) == str(BASE[k]) if k not in ("thickness", "dt_safety") else abs(r[k] - BASE[k]) < 1e-12
               for k in BASE if k not in but)


def orders(rows, min_edge=0.0):
    """Least-squares slope of log(error) against log(edge) over the base-settings edge sweep (edges >=
    ``min_edge``), per scene and error measure: {(scene, error): (order, n_points, edges)}."""
    import numpy as np

    out = {}
    for sc in sorted({r["scene"] for r in rows}):
        sweep_rows = [r for r in rows if r["scene"] == sc and is_base_settings(r) and r["converged"]
                      and r["edge"] >= min_edge - 1e-12]
        for e in ERRORS:
            pts = [(r["edge"], r[e]) for r in sweep_rows if math.isfinite(r[e]) and r[e] > 0]
            if len({p[0] for p in pts}) >= 3:
                h = np.log([p[0] for p in pts])
                y = np.log([p[1] for p in pts])
                out[(sc, e)] = (float(np.polyfit(h, y, 1)[0]), len(pts), sorted({p[0] for p in pts}))
    return out


COARSE = 0.028      # the coarse range of the order fits: edges >= this (above the thickness floor)


def pareto(points):
    """Indices of the non-dominated (time, error) points, sorted by time (lower is better in both)."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def label_of(r):
    diffs = [f"{k}={r[k]:g}" if isinstance(r[k], float) else f"{k}={r[k]}"
             for k in ("thickness", "metric", "stretch", "precision", "backend", "threads", "damping", "dt_safety",
       "ramp_steps")
             if (abs(r[k] - BASE[k]) > 1e-12 if k in ("thickness", "dt_safety") else str(r[k]) != str(BASE[k]))]
    return ", ".join(diffs) or "base"


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [e for e in ERRORS if any(math.isfinite(r[e]) and r[e] > 0 for r in rows)]
    n = len(present)
    ncol = 3 if n > 4 else 2
    nrow = (n + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.3 * nrow), squeeze=False)
    scenes = sorted({r["scene"] for r in rows})
    colours = dict(zip(scenes, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    markers = {"base": "o", "edge": "o", "thickness": "s", "metric": "^", "stretch": "v", "precision": "D",
               "backend": "P", "threads": "X", "damping": "*"}
    for ax, e in zip(axes.ravel(), present):
        for sc in scenes:
            rs = [r for r in rows if r["scene"] == sc and math.isfinite(r[e]) and r[e] > 0 and r["wall_s"] > 0]
            if not rs:
                continue
            for r in rs:
                ax.scatter(r["wall_s"], r[e], color=colours[sc], marker=markers.get(r["variation"], "o"), s=28,
                           alpha=0.9 if r["converged"] else 0.35,
                           edgecolors="k" if not r["converged"] else "none", linewidths=0.8)
            base = sorted([r for r in rs if is_base_settings(r)], key=lambda r: r["edge"], reverse=True)
            if len(base) > 1:
                ax.plot([r["wall_s"] for r in base], [r[e] for r in base], "-", c=colours[sc], lw=0.8, alpha=0.5)
            conv = [r for r in rs if r["converged"] and abs(r["thickness"] - BASE["thickness"]) < 1e-12]
            front = [conv[i] for i in pareto([(r["wall_s"], r[e]) for r in conv])]
            ax.step([r["wall_s"] for r in front], [r[e] for r in front], where="post", c=colours[sc], lw=2.2,
                    label=f"{sc} (Pareto front)")
            ax.scatter([r["wall_s"] for r in front], [r[e] for r in front], s=90, facecolors="none",
                       edgecolors=colours[sc], linewidths=1.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the solve (s)")
        ax.set_ylabel(ERROR_LABEL[e])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], marker=m, ls="", c="gray", label=k) for k, m in markers.items() if k != "base"]
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="k", label="not converged"))
        ax.legend(handles=handles, loc="center", title="variation (marker)")
        break
    fig.suptitle("morphsim: error against solve time (thin line: base settings, edge sweep; thick: Pareto front "
                 "of the numerical settings at h = 0.01)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fmt(v, spec=".3g"):
    if isinstance(v, float):
        return "" if not math.isfinite(v) else format(v, spec)
    return str(v)


def write_markdown(rows, ords, path, png, ords_coarse=None):
    from morphsim.validation.check_scenes import machine

    lines = ["# Error against run time", "",
             f"Machine: {machine()}; Taichi 1.7.4 / Warp 1.19 on the CPU.  Generated by "
             "`tools/error_vs_runtime.py` (rows: `docs/error_vs_runtime.csv`).  `wall_s` is the solver loop "
             "only; `setup_s` (backend construction and the first launch of every kernel: compilation or a "
             "cache read) is apart.  The CPU is shared: wall times are indicative to ~20 %.", "",
             f"![error against wall time]({os.path.basename(png)})", "",
             "Scenes: " + ", ".join(f"`{sc}` ({src})" for sc, src in sorted({(r['scene'], r['source'] or '?') for r in rows}))
             + ".  `circles_elliptic` starts A down (the dimple branch, cap inverted), where "
             "`scenes/circle_elliptic.yaml` starts both up (the pointed-cap branch).", "",
             "Errors: `strain_p95` / `strain_rms` -- strain relative to the programmed metric outside the "
             "blunted zones (10 thicknesses from centres and interfaces); `cone_angle_err_deg` -- fitted "
             "half-angle minus the exact one (single cone; rings from r = max(0.2, 12 h)); `shape_rms` -- RMS "
             "distance to the exact isometry after the best rigid alignment, over the vertices outside the "
             "blunted zones (unit: the disc radius; two circle patterns: the closest of every centre assignment "
             "and up choice); `crease_gc_err` -- relative L2 error of the measured crease curvature per reference length against `crease_gc` "
             "(`morphsim.validation.crease.crease_profile`, the definition of docs/validation.md: angle deficits within "
             "max(10 h, 3 edge) of the interface in bins of max(0.1, 3 edge), length-weighted, over the bins clear "
             "of the tips and the rim; empty where no bin is clear, e.g. the hyperbola at edge 0.08).", "",
             "## Observed order in the edge length", "",
             "Least-squares slope of log(error) against log(edge), base settings (thickness 0.01), converged "
             "runs.  The errors do not go to zero with the edge: the exact references are the h -> 0 "
             "isometries, so each error tends to a thickness-dependent floor (bending and blunting), which "
             "flattens the slope at the fine end.", "",
             "| scene, range | " + " | ".join(ERRORS) + " |", "|---|" + "---|" * len(ERRORS)]
    for sc in sorted({r["scene"] for r in rows}):
        for label, od in (("all edges", ords), (f"edges >= {COARSE:g}", ords_coarse or {})):
            cells = []
            for e in ERRORS:
                o = od.get((sc, e))
                cells.append(f"{o[0]:.2f} ({o[1]} pts, {o[2][0]:g}-{o[2][-1]:g})" if o else "")
            if any(cells):
                lines.append(f"| {sc}, {label} | " + " | ".join(cells) + " |")
    lines += ["", "## All runs", "",
              "`us/tri-step`: solve time per triangle and step (microseconds) -- it shows how much of a wall-time "
              "difference is throughput (backend, threads, background load) rather than step count.", "",
              "| scene | variation | edge | h | settings | triangles | steps | wall_s | us/tri-step | setup_s | "
              "strain_p95 | strain_rms | cone_angle_err_deg | shape_rms | crease_gc_err | converged |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["scene"], r["variation"] != "base", r["variation"], -r["edge"])):
        lines.append(
            f"| {r['scene']} | {r['variation']} | {r['edge']:g} | {r['thickness']:g} | {label_of(r)} | "
            f"{r['triangles']} | {r['steps']} | {fmt(r['wall_s'], '.1f')} | "
            f"{fmt(1e6 * r['wall_s'] / max(1, r['triangles'] * r['steps']), '.2f')} | {fmt(r['setup_s'], '.1f')} | "
            f"{fmt(r['strain_p95'])} | {fmt(r['strain_rms'])} | {fmt(r['cone_angle_err_deg'])} | "
            f"{fmt(r['shape_rms'])} | {fmt(r['crease_gc_err'])} | "
            f"{'yes' if r['converged'] else r['reason']} |")
    lines += ["", "## Pareto fronts (converged runs)", ""]
    for e in ERRORS:
        for sc in sorted({r["scene"] for r in rows}):
            conv = [r for r in rows if r["scene"] == sc and r["converged"] and math.isfinite(r[e]) and r[e] > 0
                    and abs(r["thickness"] - BASE["thickness"]) < 1e-12]
            if not conv:
                continue
            front = [conv[i] for i in pareto([(r["wall_s"], r[e]) for r in conv])]
            lines.append(f"* {e}, {sc}: " + "; ".join(
                f"edge {r['edge']:g} ({label_of(r)}) {r['wall_s']:.1f} s -> {r[e]:.3g}" for r in front))
    lines += ["", GUIDE_PLACEHOLDER, ""]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))


GUIDE_PLACEHOLDER = "<!-- guide -->"


def _get(rows, scene, **kw):
    """The row of ``scene`` with the base settings changed by ``kw``, or None."""
    want = dict(BASE, **kw)
    for r in rows:
        if r["scene"] != scene:
            continue
        if all((abs(float(r[k]) - float(v)) < 1e-9) if k in ("edge", "thickness", "dt_safety") else
               str(r[k]) == str(v) for k, v in want.items()):
            return r
    return None


def _ratio(a, b, key="wall_s"):
    return a[key] / b[key] if a and b and b[key] else math.nan


def _f(r, key, spec=".3g"):
    return fmt(r[key], spec) if r else ""


def _same(a, b, keys=("cone_angle_err_deg", "shape_rms", "crease_gc_err", "strain_p95"), rel=0.02) -> bool:
    """Do two rows have the same errors (within ``rel``, NaN matching NaN)?"""
    for k in keys:
        x, y = a[k], b[k]
        if math.isfinite(x) != math.isfinite(y) or (math.isfinite(x) and abs(x - y) > rel * max(abs(x), abs(y), 1e-12)):
            return False
    return True


def _guide_edge(rows) -> list:
    c08, c04, c028, c02 = (_get(rows, "cone", edge=e) for e in (0.08, 0.04, 0.028, 0.02))
    s04, s02 = _get(rows, "spirals"), _get(rows, "spirals", edge=0.02)
    L = []
    if c08 and c04 and c028:
        floor = c02 and c02["cone_angle_err_deg"] > 0.5 * c028["cone_angle_err_deg"]
        L.append(f"* **Mesh edge -- the main knob.**  Cone: edge 0.08 ({c08['triangles']} triangles) takes "
                 f"{c08['wall_s']:.1f} s for a half-angle within {c08['cone_angle_err_deg']:.2f} deg and a shape within "
                 f"{c08['shape_rms']:.3f} of the radius -- enough to see what a pattern does.  Edge 0.04 "
                 f"({c04['wall_s']:.1f} s): {c04['cone_angle_err_deg']:.3f} deg, {c04['shape_rms']:.4f}.  Edge 0.028 "
                 f"({c028['wall_s']:.1f} s): {c028['cone_angle_err_deg']:.3f} deg, {c028['shape_rms']:.4f}"
                 + (f"; edge 0.02 ({c02['wall_s']:.0f} s): {c02['cone_angle_err_deg']:.3f} deg, {c02['shape_rms']:.4f}"
                    if c02 else "")
                 + (" -- the half-angle error has reached a floor of ~0.01 deg set by the thickness (the exact cone "
                    "is the h -> 0 limit), so below edge ~3 h a finer mesh buys little for the cone." if floor else "."))
    if s04:
        scenes = [sc for sc in ("circles_hyperbolic", "circles_elliptic", "spirals") if _get(rows, sc)]
        crease = "; ".join(f"{sc} " + " / ".join(_f(_get(rows, sc, edge=e), "crease_gc_err", ".2f") or "-"
                                                 for e in (0.08, 0.04, 0.02)) for sc in scenes)
        L.append(f"* **Stitched patterns** (circle-circle, spirals): the strain outside the blunted zones and the "
                 f"distance to the exact two-cone isometry hardly change with the edge (spirals p95 "
                 f"{s04['strain_p95']:.4f} at edge 0.04"
                 + (f", {s02['strain_p95']:.4f} at 0.02 for {_ratio(s02, s04):.0f} x the time" if s02 else "") +
                 "): they are set by the thickness, and the two-cone isometry is one of a family of isometries "
                 "(cones over non-circular base curves are developable too), of which the relaxed sheet picks "
                 "another, so `shape_rms` there is not a discretisation error.  The crease curvature error at "
                 f"edges 0.08 / 0.04 / 0.02: {crease} ('-': no bin clear of the tips and the rim).  Use edge <= 0.04 "
                 "for stitched scenes, 0.02 (the shipped scenes) for figures.")
    return L


def _guide_neo_hookean(rows):
    c04, s04 = _get(rows, "cone"), _get(rows, "spirals")
    nh, nhs = _get(rows, "cone", stretch="neo_hookean"), _get(rows, "spirals", stretch="neo_hookean")
    if not (nh and c04):
        return None
    better = nh["cone_angle_err_deg"] < 0.5 * c04["cone_angle_err_deg"] and _ratio(nh, c04) < 2
    return (f"* **model.stretch: neo_hookean** on a single cone at edge 0.04: angle error "
            f"{nh['cone_angle_err_deg']:.4f} deg against {c04['cone_angle_err_deg']:.4f} (springs) in "
            f"{_ratio(nh, c04):.1f} x the time -- "
            + ("the better accuracy per second for one-pattern cones." if better else "no gain: keep springs.")
            + (f"  On the spirals: {_ratio(nhs, s04):.1f} x the time, crease error {_f(nhs, 'crease_gc_err', '.3f')} "
               f"against {_f(s04, 'crease_gc_err', '.3f')}." if nhs and s04 else ""))


def _guide_centroid(rows):
    c04, cen = _get(rows, "cone"), _get(rows, "cone", metric="centroid")
    if not (cen and c04):
        return None
    return (f"* **model.metric: centroid** (one constant metric per triangle, from its centroid) on the cone: "
            f"{cen['cone_angle_err_deg']:.4f} deg, shape {cen['shape_rms']:.4f} (edge metric "
            f"{c04['cone_angle_err_deg']:.4f}, {c04['shape_rms']:.4f}), but its metrics are not compatible "
            f"across edges: the relaxed sheet keeps a built-in strain, p95 {cen['strain_p95']:.4f} = "
            f"{cen['strain_p95'] / c04['strain_p95']:.0f} x the edge metric's, and across a stitched interface the "
            "two sides no longer agree on the shared edges' lengths.  Keep the default `edge` metric.")


def _guide_precision(rows):
    c04, f32 = _get(rows, "cone"), _get(rows, "cone", precision="f32")
    if not (f32 and c04):
        return None
    per = (f"{1e6 * f32['wall_s'] / (f32['triangles'] * f32['steps']):.2f} vs "
           f"{1e6 * c04['wall_s'] / (c04['triangles'] * c04['steps']):.2f} us per triangle-step")
    if f32["converged"] and _same(f32, c04):
        return (f"* **precision: f32** (the dynamic phase; the Newton finish is f64) ends in the same state as f64 "
                f"(angle error {f32['cone_angle_err_deg']:.4f} deg against {c04['cone_angle_err_deg']:.4f}) in "
                f"{f32['wall_s']:.1f} s against {c04['wall_s']:.1f} s ({per}): no reason to leave f64.")
    return (f"* **precision: f32** does not reach the f64 result (cone: {f32['reason']} after {f32['steps']} steps, "
            f"angle error {f32['cone_angle_err_deg']:.3f} deg against {c04['cone_angle_err_deg']:.3f}; {per}).  Use f64.")


def _guide_backend(rows):
    c04, s04 = _get(rows, "cone"), _get(rows, "spirals")
    w, t1, ws = _get(rows, "cone", backend="warp"), _get(rows, "cone", threads=1), _get(rows, "spirals", backend="warp")
    if not (w and t1 and c04):
        return None
    second = ("does not help at these sizes" if t1["wall_s"] < 1.2 * c04["wall_s"] else
              f"saves {100 * (1 - c04['wall_s'] / t1['wall_s']):.0f} %")
    return ("* **Backend and threads** change the time only: " + ("identical errors.  " if _same(w, c04) else
            "(errors differ: see the table).  ") + f"Warp (one CPU thread) {w['wall_s']:.1f} s vs Taichi "
            f"{c04['wall_s']:.1f} s on the cone" + (f", {ws['wall_s']:.1f} vs {s04['wall_s']:.1f} s on the spirals"
                                                    if ws and s04 else "")
            + f"; Taichi with 1 thread {t1['wall_s']:.1f} s vs 2 threads {c04['wall_s']:.1f} s -- on this shared 2-core "
            f"machine the second thread {second}.  Set-up (compilation or cache read): Warp {w['setup_s']:.1f} s, "
            f"Taichi {c04['setup_s']:.1f} s.")


def _guide_damping(rows):
    c04, kin, vis = _get(rows, "cone"), _get(rows, "cone", damping="kinetic"), _get(rows, "cone", damping="viscous")
    kin7 = _get(rows, "cone", damping="kinetic", dt_safety=0.7)
    if not (kin and kin7 and vis and c04):
        return None
    if all(r["converged"] and _same(r, c04) for r in (kin, kin7, vis)):
        return (f"* **solver.damping** only shapes the ramp: with the Newton finish FIRE ({c04['wall_s']:.1f} s), "
                f"viscous ({vis['wall_s']:.1f} s), kinetic ({kin['wall_s']:.1f} s; {kin7['wall_s']:.1f} s at "
                "`dt_safety: 0.7`) end in the same state on the cone.  Keep FIRE (the default).")
    return (f"* **solver.damping: fire** (default); viscous: {vis['reason']} in {vis['wall_s']:.1f} s, kinetic at "
            f"dt_safety 1.2: {kin['reason']} after {kin['steps']} steps (strain p95 {kin['strain_p95']:.3f}; see "
            f"docs/stability.md), at 0.7: {kin7['reason']} in {kin7['wall_s']:.1f} s.")


def _guide_thin(rows) -> list:
    c04 = _get(rows, "cone")
    th3 = _get(rows, "cone", thickness=0.003)
    th3d = _get(rows, "cone", thickness=0.003, edge=0.028)
    th3r = _get(rows, "cone", thickness=0.003, edge=0.028, ramp_steps=12000)
    th3r2 = _get(rows, "cone", thickness=0.003, edge=0.02, ramp_steps=12000)
    if not th3:
        return []
    msg = (f"* **Thin sheets** (h = 0.003): at edge 0.04 the cone is off by {th3['cone_angle_err_deg']:.4f} deg (h = "
           f"0.01: {c04['cone_angle_err_deg']:.4f})")
    if th3d:
        msg += (f"; at edge 0.028 the default 2000-step ramp " + (
            f"converges ({th3d['wall_s']:.1f} s, {th3d['cone_angle_err_deg']:.4f} deg)" if th3d["converged"] else
            f"stalls ({th3d['reason']} after {th3d['steps']} steps)"))
    if th3r:
        msg += (f", a 12000-step ramp {'converges' if th3r['converged'] else 'ends: ' + th3r['reason']} in "
                f"{th3r['wall_s']:.0f} s ({th3r['cone_angle_err_deg']:.4f} deg)")
    if th3r2:
        msg += f" and at edge 0.02 in {th3r2['wall_s']:.0f} s ({th3r2['cone_angle_err_deg']:.4f} deg)"
    slow = th3d and th3r and th3d["converged"] and _same(th3d, th3r)
    msg += (".  The longer ramp lands on the same state here: keep the default ramp, and `solver.ramp_steps` of a "
            "fifth of the slowest bending period (docs/stability.md) only where a thin sheet wrinkles." if slow else
            ".  Rule of thumb: edge <= ~5 h, and `solver.ramp_steps` of a fifth of the slowest bending period "
            "(docs/stability.md) when h < 0.005.")
    return [msg]


def guide_text(rows, ords) -> str:
    """The 'what to choose' section, written from the measured rows (every number is quoted from the CSV,
    every verdict follows from them; a statement whose rows are missing is left out): the mesh edge, the
    model options, the numerical settings, thin sheets."""
    L = ["## What to choose", "",
         "Numbers below are from the table (h = 0.01 unless said; wall times of the solve on this shared "
         "2-core CPU, +-20 %).", ""]
    L += _guide_edge(rows)
    L += [t for t in (g(rows) for g in (_guide_neo_hookean, _guide_centroid, _guide_precision, _guide_backend,
                                        _guide_damping)) if t]
    L += _guide_thin(rows)
    c08, c04, c02 = (_get(rows, "cone", edge=e) for e in (0.08, 0.04, 0.02))
    if c08 and c04 and c02:
        L += ["", f"In short: **edge 0.08** to explore ({c08['wall_s']:.0f} s for the cone), **edge 0.04** for "
              f"numbers ({c04['wall_s']:.0f} s, {c04['cone_angle_err_deg']:.3f} deg), **edge 0.02** for figures "
              f"({c02['wall_s']:.0f} s); the default model and solver settings; the backend as convenient."]
    return "\n".join(L)


def analyse(args):
    rows = read_csv(args.csv)
    if not rows:
        print(f"no rows in {args.csv}")
        return
    ords = orders(rows)
    ords_c = orders(rows, COARSE)
    print("observed order in the edge length (slope of log error vs log edge, base settings):")
    for (sc, e), (o, n, es) in sorted(ords.items()):
        oc = ords_c.get((sc, e))
        print(f"  {sc:20s} {e:20s} {o:6.2f}  ({n} runs, edges {es[0]:g}..{es[-1]:g})"
              + (f"   edges >= {COARSE:g}: {oc[0]:6.2f} ({oc[1]} runs)" if oc else ""))
    png = os.path.join(DOCS, "error_vs_runtime.png")
    plot(rows, png)
    md = os.path.join(DOCS, "error_vs_runtime.md")
    write_markdown(rows, ords, md, png, ords_c)
    text = open(md, encoding="utf-8").read()
    open(md, "w", encoding="utf-8").write(text.replace(GUIDE_PLACEHOLDER, guide_text(rows, ords)))
    print(f"wrote {png} and {md}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="the reduced sweep (edges down to 0.028, fewer variations)")
    p.add_argument("--scenes", nargs="+", default=list(SCENE_FILES), choices=list(SCENE_FILES))
    p.add_argument("--fine", action="store_true", help="also the cone at edge 0.01 (80k triangles, ~7 min more)")
    p.add_argument("--edges", nargs="+", type=float, help="edge lengths of the edge sweeps (default: 0.08 .. 0.02)")
    p.add_argument("--csv", default=os.path.join(DOCS, "error_vs_runtime.csv"))
    p.add_argument("--resume", action="store_true", help="keep the CSV's rows and run only the missing ones")
    p.add_argument("--plot-only", action="store_true")
    p.add_argument("--max-steps", type=int, default=150000, help="solver.max_steps of every run")
    p.add_argument("--timeout", type=float, default=600, help="seconds per run before it is abandoned")
    p.add_argument("--nice", type=int, default=10)
    p.add_argument("--workers", type=int, default=1, help="runs at a time (default 1: the timings are the point)")
    p.add_argument("--out", default=os.path.join(ROOT, "out", "error_vs_runtime"), help="the sweep's folder")
    a = p.parse_args()
    if not a.plot_only:
        sweep(a)
    analyse(a)


if __name__ == "__main__":
    main()
