"""The must-show numbers of issue 20 (inverse design of any surface): writes docs/design_surface.json (merged
case by case) and the tables of docs/design_surface.md between its BEGIN/END markers.

    python tools/design_surface.py                       # every case (about 10 minutes on 2 cores)
    python tools/design_surface.py saddle_gel bumps_lce  # some
    python tools/design_surface.py cap unreachable       # the consistency check and the refusals

Cases: the design files of scenes/design/ (saddle, two bumps, the sculpted STL; gel and LCE at
lambda_par 0.85), run by ``morphsim.design.surface_design.run_file`` (direct pattern -> pipeline ->
adjoint refinement -> pipeline); ``cap``: the designed gel swelling of a sphere cap against the stereographic
design; ``unreachable``: the messages of a gel range and an LCE contrast too small for their targets.
"""
from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)
FILES = os.path.join(ROOT, "scenes", "design")
JSON = os.path.join(ROOT, "docs", "design_surface.json")
MD = os.path.join(ROOT, "docs", "design_surface.md")
CASES = ("saddle_gel", "saddle_lce", "bumps_gel", "bumps_lce", "sculpted_gel", "sculpted_lce")


def run_case(name):
    from morphsim.design.surface_design import run_file

    des = run_file(os.path.join(FILES, f"{name}.yaml"), out_dir=os.path.join(ROOT, "out", "design_surface", name),
                   log=lambda m: print(f"  {m[:200]}", flush=True))
    r = des.report()
    r.pop("refinement_history", None)
    r["refinement_best_loss"] = min(h["loss"] for h in des.history) if des.history else None
    r["converged"] = all(x.summary["converged"] for x in des.results.values())
    return r


def run_cap():
    from scipy.optimize import minimize_scalar

    from morphsim.design import revolution
    from morphsim.geometry.domain import Disc
    from morphsim.geometry.mesh import conforming_mesh
    from morphsim.theory.conformal import flatten
    from morphsim.theory.patterns import Gel
    from morphsim.theory.surface_targets import from_triangles

    out = {}
    for edge in (0.04, 0.02):
        for method in ("dirichlet", "lscm"):
            m = conforming_mesh(Disc(0.8, (0.0, 0.0)), edge)
            r = np.hypot(*m.V.T)
            th = np.arctan2(m.V[:, 1], m.V[:, 0])
            R = 1.5
            t = from_triangles(np.stack([R * np.sin(r / R) * np.cos(th), R * np.sin(r / R) * np.sin(th),
                                         R * np.cos(r / R)], 1), m.T)
            t0 = time.perf_counter()
            fl = flatten(t, method)
            wall = time.perf_counter() - t0
            rc = np.hypot(*fl.X[t.F].mean(1).T)
            g = revolution({"sphere": {"radius": R}}, Gel(1.0))
            best = minimize_scalar(lambda c: np.max(np.abs(c * fl.s - g.lam(rc / c))), bounds=(0.5, 2.0),
                                   method="bounded", options={"xatol": 1e-10})
            out[f"{method}_edge_{edge:g}"] = {"triangles": len(t.F), "max_deviation": float(best.fun),
                                              "conformal_error_max": float(fl.error.max()), "flatten_s": wall}
    return out


def run_unreachable():
    from morphsim.base.errors import DesignError
    from morphsim.design.surface_design import run_file

    bumps = "0.2*exp(-((x-0.4)**2 + (y-0.1)**2)/0.18) + 0.12*exp(-((x+0.35)**2 + (y+0.35)**2)/0.12)"
    raws = {"gel_range": {"design": "surface", "name": "u1", "material": {"kind": "gel", "range": [0.97, 1.03]},
                          "target": {"height": bumps}, "mesh": {"edge": 0.08}},
            "lce_contrast": {"design": "surface", "name": "u2", "material": {"kind": "lce", "lambda_par": 0.85},
                             "target": {"height": "0.8*exp(-(x**2 + y**2)/0.1)"}, "mesh": {"edge": 0.08}}}
    out = {}
    for k, raw in raws.items():
        try:
            run_file("unreachable.yaml", raw=raw, out_dir=os.path.join(ROOT, "out", "design_surface", k))
            out[k] = "(no error)"
        except DesignError as exc:
            out[k] = str(exc)
    return out


def _pct(d, key):
    return f"{100 * d[key]:.3f} %"


def write_md(data):
    from morphsim.base.machine import cpu_name

    rows = ["| case | triangles | direct, from flat: max / rms | direct, tracked: max / rms | refined, from flat: max / "
            "rms | refined, tracked: max / rms | met (max <= 1 %, rms <= 0.3 %) | time per phase (s) |",
            "|---|---|---|---|---|---|---|---|"]
    for name in CASES:
        if name not in data:
            continue
        r = data[name]
        dd, dr = r["distance_direct"], r.get("distance_refined", {})
        cell = lambda d: f"{_pct(d, 'surface_max_fraction')} / {_pct(d, 'surface_rms_fraction')}" if d else "-"
        best = min(dr.values(), key=lambda d: d["surface_max_fraction"]) if dr else None
        met = "yes" if best and best["surface_max_fraction"] <= 0.01 and best["surface_rms_fraction"] <= 0.003 else "no"
        times = ", ".join(f"{k} {v:.1f}" for k, v in r["timings_s"].items())
        rows.append(f"| {name} | {r['triangles']} | {cell(dd['flat'])} | {cell(dd['tracked'])} | {cell(dr.get('flat'))} "
                    f"| {cell(dr.get('tracked'))} | {met} | {times} |")
    text = "\n".join(rows) + "\n\nDirect method, per case:\n\n"
    for name in CASES:
        if name in data:
            text += f"* `{name}`: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                               for k, v in data[name]["direct"].items()) + "\n"
    if "cap" in data:
        text += ("\nSphere cap (R 1.5, disc 0.8) against the stereographic design, max |c s - lam(r / c)| over the "
                 "triangles (scale c fitted):\n\n")
        text += "\n".join(f"* {k}: {v['triangles']} triangles, {v['max_deviation']:.2e} (conformal error max "
                          f"{v['conformal_error_max']:.2e}, flattening {v['flatten_s']:.3f} s)" for k, v in data["cap"].items())
        text += "\n"
    if "unreachable" in data:
        text += "\nRefusals (exit status 2 on the command line):\n\n" + "\n".join(
            f"* {k}: `{v}`" for k, v in data["unreachable"].items()) + "\n"
    text += f"\nMeasured on {data.get('_machine', cpu_name())} with `python tools/design_surface.py`.\n"
    doc = open(MD, encoding="utf-8").read()
    a, b = doc.index("<!-- BEGIN design_surface -->"), doc.index("<!-- END design_surface -->")
    open(MD, "w", encoding="utf-8").write(doc[:a] + "<!-- BEGIN design_surface -->\n" + text + doc[b:])


def main(argv):
    from morphsim.base.files import json_clean, write_json
    from morphsim.base.machine import cpu_name

    names = argv or list(CASES) + ["cap", "unreachable"]
    data = json.load(open(JSON)) if os.path.exists(JSON) else {}
    for name in names:
        print(f"{name}:", flush=True)
        t = time.perf_counter()
        data[name] = run_cap() if name == "cap" else run_unreachable() if name == "unreachable" else run_case(name)
        print(f"  {name}: {time.perf_counter() - t:.1f} s", flush=True)
        data["_machine"] = f"{cpu_name()}, {os.cpu_count()} cores"
        write_json(JSON, json_clean(data))
        write_md(data)


if __name__ == "__main__":
    main(sys.argv[1:])
