"""Benchmark: thin sheets over thickness and resolution (issue 23's thickness-by-resolution table).

    python tools/thin_sheets.py                                   # cone and spirals, h 0.01 0.004 0.002, edges 0.02 0.014 0.01
    python tools/thin_sheets.py --scenes cone --h 0.004 --edges 0.02 --tag _one
    python tools/thin_sheets.py --edges 0.02 0.014 0.01 0.007 --timeout 900
    python tools/thin_sheets.py --compare docs/thin_sheets_before.json docs/thin_sheets.json

Each cell is the shipped scene (``scenes/cone.yaml``, ``scenes/spirals.yaml``) with ``material.lambda_par``
(default 0.85, the stronger actuation of the report in issue 23), ``material.thickness`` and ``mesh.edge``
replaced, the solver's defaults otherwise, run as ``morphsim scene`` in a fresh subprocess (no recording).
Per cell: exit status, converged, whether the run ramped twice (the coarse level's hand-over failed and
the scene's own mesh ramped again: the message says so), the coarse level used, the Newton iterations
(coarse / scene's mesh), wall seconds of the whole process and strain p95 outside the blunted zones.
Writes ``docs/thin_sheets<tag>.md`` and ``.json``; the header names the CPU.
"""
from __future__ import annotations

import argparse
import json
import math
import os

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RAMPED_AGAIN = "ramped again on the scene's mesh"


def cell(scene: str, lam: float, h: float, edge: float, threads: int, timeout: float) -> dict:
    from morphsim.base.machine import scene_job

    raw = yaml.safe_load(open(os.path.join(ROOT, "scenes", scene + ".yaml")))
    name = f"{scene}_lam{lam:g}_h{h:g}_e{edge:g}"
    raw["name"] = "thin_" + name.replace(".", "p")
    raw["material"] = dict(raw["material"], lambda_par=lam, thickness=h)
    raw["mesh"] = dict(raw["mesh"], edge=edge)
    raw["solver"] = dict(raw.get("solver") or {}, max_steps=400000)
    raw["output"] = {"every": 1000, "record": False}
    d = os.path.join(ROOT, "out", "thin_sheets", name)
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "scene.yaml")
    yaml.safe_dump(raw, open(path, "w"), sort_keys=False)
    res = scene_job(path, d, ["--no-record", "--threads", str(threads)], cwd=ROOT, timeout=timeout)
    s = res["summary"]
    ph = s.get("phases") or {}
    coarse = ph.get("coarse") or {}
    return {"case": name, "scene": scene, "lambda_par": lam, "thickness": h, "edge": edge, "rc": res["rc"],
            "timed_out": res.get("timed_out", False), "wall_s": res["wall_s"], "triangles": s.get("triangles"),
            "converged": s.get("converged"), "reason": s.get("reason"),
            "ramped_twice": RAMPED_AGAIN in (s.get("message") or ""),
            "coarse_edge": coarse.get("edge"), "levels": coarse.get("levels"),
            "level_thickness": ([h * coarse.get("thickening", 1.0)] + [h * f["thickening"] for f in
                                                                       coarse.get("finer_levels", [])]) if coarse else None,
            "coarse_newton": (ph.get("coarse_newton") or {}).get("iterations"),
            "newton": (ph.get("newton") or {}).get("iterations"), "dynamic_steps": (ph.get("dynamic") or {}).get("steps"),
            "p95": (s.get("strain") or {}).get("outside", {}).get("p95"), "strain_ok": s.get("strain_ok"),
            "stretch": s.get("stretch"), "peak_memory_gb": s.get("peak_memory_gb"),
            "message": (s.get("message") or res["stderr"][-300:])}


def _gb(v) -> str:
    return "–" if v is None else f"{v:.2f}"


def table(rows, cpu: str) -> str:
    lines = ["# Thin sheets over thickness and resolution", "",
             f"Written by `python tools/thin_sheets.py` ({cpu}).  Each cell is a shipped scene with "
             "`material.lambda_par`, `material.thickness` and `mesh.edge` replaced, the default solver, one "
             "`morphsim scene` process (wall seconds of the whole process, no recording).  *Ramped twice*: the "
             "coarse level's result did not carry over and the scene's mesh ramped again.  Coarse edges (h): the "
             "coarse levels' mesh edges, coarsest first, and their sheets' thickness.  Newton: iterations on the "
             "coarsest level / on the scene's mesh.  Peak GB: the process's peak resident memory (its summary).  "
             "Membrane: what `model.stretch: auto` chose.", "",
             "| scene | lambda_par | h | edge | triangles | membrane | exit | converged | ramped twice | coarse edges (h) | "
             "Newton coarse / fine | wall s | peak GB | strain p95 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lv = r["levels"] or ([r["coarse_edge"]] if r["coarse_edge"] else [])
        hs = r.get("level_thickness") or [r["thickness"]] * len(lv)
        lv = ", ".join(f"{e:.3g} ({t:.2g})" for e, t in zip(lv, hs)) or "–"
        lines.append(f"| {r['scene']} | {r['lambda_par']:g} | {r['thickness']:g} | {r['edge']:g} | {r['triangles']} | "
                     f"{r.get('stretch') or '–'} | "
                     f"{'timeout' if r['timed_out'] else r['rc']} | {r['converged']} | "
                     f"{'YES' if r['ramped_twice'] else 'no'} | {lv} | {r['coarse_newton'] or '–'} / {r['newton']} | "
                     f"{r['wall_s']:.1f} | {_gb(r.get('peak_memory_gb'))} | {(r['p95'] or math.nan):.2e} |")
    return "\n".join(lines) + "\n"


def compare(before: dict, after: dict) -> str:
    """The before/after table of two runs of this tool (their JSON files), cell by cell."""
    b = {r["case"]: r for r in before["rows"]}
    lines = ["| scene | h | edge | before: ramped twice, Newton coarse / fine, wall s | after: ramped twice, "
             "Newton coarse / fine, wall s | wall after / before |", "|---|---|---|---|---|---|"]

    def cell(r):
        if r["timed_out"]:
            return f"timed out at {r['wall_s']:.0f} s"
        return (f"{'YES' if r['ramped_twice'] else 'no'}, {r['coarse_newton'] or '–'} / {r['newton']}, "
                f"{r['wall_s']:.1f}{'' if r['converged'] else ' (not converged)'}")

    for r in after["rows"]:
        o = b.get(r["case"])
        if o is None:
            continue
        ratio = r["wall_s"] / o["wall_s"] if not (r["timed_out"] or o["timed_out"]) else math.nan
        lines.append(f"| {r['scene']} | {r['thickness']:g} | {r['edge']:g} | {cell(o)} | {cell(r)} | {ratio:.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", default=["cone", "spirals"])
    ap.add_argument("--lam", type=float, default=0.85)
    ap.add_argument("--h", type=float, nargs="*", default=[0.01, 0.004, 0.002])
    ap.add_argument("--edges", type=float, nargs="*", default=[0.02, 0.014, 0.01])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per cell")
    ap.add_argument("--tag", default="", help="suffix of the output names (docs/thin_sheets<tag>.md)")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE.json", "AFTER.json"),
                    help="print the before/after table of two earlier runs and exit")
    args = ap.parse_args(argv)
    if args.compare:
        print(compare(*(json.load(open(f)) for f in args.compare)))
        return
    from morphsim.base.machine import cpu_name

    rows = []
    out = os.path.join(ROOT, "docs", "thin_sheets" + args.tag)
    for scene in args.scenes:
        for h in args.h:
            for edge in args.edges:
                r = cell(scene, args.lam, h, edge, args.threads, args.timeout)
                rows.append(r)
                print(f"{r['case']}: rc {r['rc']} conv {r['converged']} twice {r['ramped_twice']} "
                      f"newton {r['coarse_newton']}/{r['newton']} {r['wall_s']:.1f} s p95 {r['p95']}", flush=True)
                json.dump({"cpu": cpu_name(), "rows": rows}, open(out + ".json", "w"), indent=1)
                open(out + ".md", "w").write(table(rows, cpu_name()))
    print(table(rows, cpu_name()))


if __name__ == "__main__":
    main()
