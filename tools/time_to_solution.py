"""Time to solution of the README's jobs as a user runs them: ``morphsim scene FILE`` (default settings,
recording on) in a fresh process, repeated; wall time of the whole process (interpreter start, imports,
meshing, kernel load or compilation, solve, outputs).

    python tools/time_to_solution.py                       # cone and spirals, 5 runs each
    python tools/time_to_solution.py --scenes cone --runs 3 --args --backend taichi

Prints and writes ``docs/time_to_solution.md`` / ``.json`` (median, min, max, and what the summary says of
each phase).  A timing tool, not a test: the numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _phases(s: dict) -> str:
    ph = s.get("phases") or {}
    dyn = ph.get("dynamic", {})
    parts = [f"dynamic {dyn.get('steps')} steps{' (coarse mesh)' if dyn.get('mesh') == 'coarse' else ''}"]
    if ph.get("coarse_newton"):
        parts.append(f"Newton {ph['coarse_newton']['iterations']} it (coarse)")
    if ph.get("newton"):
        parts.append(f"Newton {ph['newton']['iterations']} it")
    return " + ".join(parts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", default=["cone", "spirals"])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "time_to_solution"))
    ap.add_argument("--args", nargs=argparse.REMAINDER, default=[], help="more arguments for morphsim scene")
    args = ap.parse_args(argv)
    from morphsim.base.machine import cpu_name, scene_job

    rows = []
    for name in args.scenes:
        walls, summaries = [], []
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory() as out:
                res = scene_job(os.path.join("scenes", name + ".yaml"), out, list(args.args), cwd=ROOT)
                walls.append(res["wall_s"])
                s = res["summary"]
                summaries.append({"rc": res["rc"], "converged": s["converged"], "residual": s["residual"],
                                  "energy": s["stretch_energy"] + s["bend_energy"], "summary_wall_s": s["wall_s"],
                                  "phases": _phases(s), "backend": s["backend"], "recorded": "--no-record" not in args.args})
            print(f"{name}: {walls[-1]:.2f} s  ({summaries[-1]['phases']}, residual {summaries[-1]['residual']:.1e})",
                  flush=True)
        rows.append({"scene": name, "walls_s": walls, "median_s": statistics.median(walls), "min_s": min(walls),
                     "max_s": max(walls), "runs": summaries})
    cpu = cpu_name()
    lines = [f"# Time to solution ({cpu}, {os.cpu_count()} cores)", "",
             f"Written by `python tools/time_to_solution.py {' '.join(argv or sys.argv[1:])}`: `morphsim scene FILE "
             f"{' '.join(args.args)}` in a fresh process, {args.runs} runs; wall of the whole process (interpreter start, "
             "imports, meshing, kernel load, solve, recording and outputs).", "",
             "| scene | backend | median s | min s | max s | phases | residual | energy | converged |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        last = r["runs"][-1]
        lines.append(f"| {r['scene']} | {last['backend']} | {r['median_s']:.2f} | {r['min_s']:.2f} | {r['max_s']:.2f} | "
                     f"{last['phases']} | {last['residual']:.1e} | {last['energy']:.7e} | "
                     f"{all(x['converged'] and x['rc'] == 0 for x in r['runs'])} |")
    open(args.out + ".md", "w").write("\n".join(lines) + "\n")
    json.dump({"cpu": cpu, "cores": os.cpu_count(), "args": args.args, "rows": rows}, open(args.out + ".json", "w"),
              indent=1)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
