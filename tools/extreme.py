"""Extreme contraction with the default solver (ramp, Newton finish): does each case converge with the
programmed metric (strain p95 <= 0.003 outside the blunted zones), or stop non-zero with a message that
says what to change?

    python tools/extreme.py                         # lambda_par 0.45 and 0.3 x h 0.002, 0.005, 0.01 x both membranes
    python tools/extreme.py --lam 0.3 --h 0.002 --stretch neo_hookean

The case is the one a new user tried (``scenes/stability/extreme_nh_0.45.yaml``): an off-centre log-spiral
(alpha 1) in an ellipse (a 1, b 0.7), mesh edge 0.04, with ``lambda_par`` and the thickness replaced.
Each run is ``morphsim scene`` in a fresh subprocess into ``out/extreme/<case>/``; the table gives the
exit status, the outcome, steps + Newton iterations, wall seconds, strain p95 outside the blunted zones,
``strain_ok`` and the message.  Writes ``docs/extreme.md`` and ``.json``.
"""
from __future__ import annotations

import argparse
import json
import math
import os

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASE = os.path.join(ROOT, "scenes", "stability", "extreme_nh_0.45.yaml")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lam", type=float, nargs="*", default=[0.45, 0.3])
    ap.add_argument("--h", type=float, nargs="*", default=[0.002, 0.005, 0.01])
    ap.add_argument("--stretch", nargs="*", default=["springs", "neo_hookean"])
    ap.add_argument("--edge", type=float, nargs="*", default=[0.04],
                    help="mesh edges (several: a refinement study; the table says at which edge each case "
                         "first meets the strain bar)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--tag", default="", help="suffix of the output names (docs/extreme<tag>.md)")
    args = ap.parse_args(argv)
    from morphsim.base.machine import scene_job

    base = yaml.safe_load(open(BASE))
    rows = []
    for stretch, lam, h, edge in [(st, la, hh, e) for st in args.stretch for la in args.lam for hh in args.h
                                  for e in args.edge]:
        if True:
            if True:
                name = f"{stretch}_lam{lam:g}_h{h:g}_e{edge:g}"
                raw = json.loads(json.dumps(base))
                raw["name"] = "extreme_" + name.replace(".", "p")
                raw["material"] = {"lambda_par": lam, "thickness": h}
                raw["mesh"]["edge"] = edge
                raw["model"] = {"stretch": stretch}
                raw["output"] = {"every": 500, "record": False}
                d = os.path.join(ROOT, "out", "extreme", name)
                os.makedirs(d, exist_ok=True)
                path = os.path.join(d, "scene.yaml")
                yaml.safe_dump(raw, open(path, "w"), sort_keys=False)
                res = scene_job(path, d, ["--no-record", "--threads", str(args.threads)], cwd=ROOT)
                wall, s = res["wall_s"], res["summary"] or {"message": res["stderr"][-500:]}
                nw = (s.get("phases") or {}).get("newton") or {}
                row = {"case": name, "stretch": stretch, "lambda_par": lam, "thickness": h, "edge": edge,
                       "rc": res["rc"],
                       "wall_s": wall, "converged": s.get("converged"), "reason": s.get("reason"),
                       "steps": s.get("steps"), "newton_iterations": nw.get("iterations"),
                       "residual": s.get("residual"), "triangles": s.get("triangles"),
                       "p95": (s.get("strain") or {}).get("outside", {}).get("p95"),
                       "strain_ok": s.get("strain_ok"), "message": s.get("message", "")}
                rows.append(row)
                print(f"{name}: rc {row['rc']} {row['reason']} p95 {row['p95']} ok {row['strain_ok']} "
                      f"{wall:.1f} s", flush=True)
    out = os.path.join(ROOT, "docs", "extreme" + args.tag)
    json.dump({"rows": rows}, open(out + ".json", "w"), indent=1)
    from morphsim.base.machine import cpu_name

    lines = ["# Extreme contraction with the default solver", "",
             "Written by `python tools/extreme.py`: an off-centre log-spiral (alpha 1) in an ellipse, mesh edges "
             f"{', '.join(f'{e:g}' for e in args.edge)} ({cpu_name()}, {os.cpu_count()} cores, shared).  Passes when it "
             "converges with strain p95 <= 0.003, or exits non-zero with a message saying what to change.", "",
             "| case | exit | outcome | steps + Newton it | wall s | residual | strain p95 | strain ok | passes | message |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        good = (r["rc"] == 0 and r["converged"] and r["strain_ok"]) or (r["rc"] != 0 and bool(r["message"]))
        msg = (r["message"] or "").replace("|", "/")
        lines.append(f"| {r['case']} | {r['rc']} | {r['reason']} | {r['steps']} + {r['newton_iterations']} | "
                     f"{r['wall_s']:.1f} | {(r['residual'] or math.nan):.1e} | {(r['p95'] or math.nan):.2e} | "
                     f"{r['strain_ok']} | {'yes' if good else 'NO'} | {msg[:300]} |")
    if len(args.edge) > 1:
        lines += ["", "## The refinement study: the edge at which each case meets the bar", "",
                  "| stretch | lambda_par | h | strain p95 by edge | first edge within the bar |", "|---|---|---|---|---|"]
        for st in args.stretch:
            for la in args.lam:
                for hh in args.h:
                    rs = [r for r in rows if (r["stretch"], r["lambda_par"], r["thickness"]) == (st, la, hh)]
                    rs.sort(key=lambda r: -r["edge"])
                    ok = [r["edge"] for r in rs if r["converged"] and r["strain_ok"]]
                    p95s = ", ".join(f"{r['edge']:g}: {(r['p95'] or math.nan):.2e}" for r in rs)
                    lines.append(f"| {st} | {la:g} | {hh:g} | {p95s} | {ok[0] if ok else 'none'} |")
    open(out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
