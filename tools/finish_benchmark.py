"""Benchmark: ``finish: dynamic`` (dynamic relaxation to the force tolerance) against the default
``finish: newton`` (dynamic relaxation through the ramp, then the second-order finish), scene by scene,
on the same machine in one run.

    python tools/finish_benchmark.py                          # every shipped scene (about an hour)
    python tools/finish_benchmark.py --scenes cone spirals    # a subset
    python tools/finish_benchmark.py --threads 2 --record     # the README's main job as users run it

Each run is ``morphsim scene FILE`` in a fresh subprocess (Taichi's runtime is process-global) into
``out/finish_benchmark/<scene>/<finish>/``; wall time is the whole job (meshing, compilation, solve,
outputs).  Per scene the table gives steps (dynamic steps + Newton iterations), wall seconds, the speed-up,
the total energy of both, the strain p95 outside the blunted zones of both, the final residual, and the
distance between the two final shapes after the best rigid alignment (``morphsim.validation.references.shape_rms``,
in units of the domain size: the square root of the reference area), and whether both ended on the same
branch (``morphsim.validation.references.centre_branches`` of every pattern centre and junction: side of the rim plane
and peak / pit / flat, the same in both).  Writes
``docs/finish_benchmark.md`` and ``.json``.
"""
from __future__ import annotations

import argparse
import glob
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(scene, finish, out, threads, record):
    from morphsim.base.machine import scene_job

    args = ["--threads", str(threads), "--finish", finish] + ([] if record else ["--no-record"])
    res = scene_job(scene, out, args, cwd=ROOT)
    json.dump({k: v for k, v in res.items() if k != "summary"}, open(os.path.join(out, "run.json"), "w"))
    return res


def _reused(out):
    """The result of an earlier run into ``out`` (``--reuse``), or None."""
    try:
        res = json.load(open(os.path.join(out, "run.json")))
        res["summary"] = json.load(open(os.path.join(out, "summary.json")))
        return res
    except (OSError, ValueError):
        return None


def _compare(out_a, out_b):
    import meshio
    import numpy as np

    sys.path.insert(0, ROOT)
    from morphsim.validation.references import shape_rms

    ma, mb = meshio.read(os.path.join(out_a, "final.vtu")), meshio.read(os.path.join(out_b, "final.vtu"))
    X = ma.point_data["reference"][:, :2]
    tri = ma.cells_dict["triangle"]
    e = X[tri]
    u, v = e[:, 1] - e[:, 0], e[:, 2] - e[:, 0]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum()
    size = math.sqrt(area)
    xa, xb = ma.points, mb.points
    return {"shape_diff": shape_rms(xa, xb) / size, "size": size}


def _polish(scene_path, dyn_out, new_out, size):
    """Newton (``morphsim.solvers.newton``, NumPy energies) from the dynamic run's final state: the minimum that state
    was creeping towards.  Its distance to the default run's result tells whether both paths reached the
    same minimum (the dynamic run stops at its force tolerance while still creeping)."""
    import meshio
    import numpy as np

    from morphsim.pipeline.assemble import assemble
    from morphsim.solvers.newton import newton
    from morphsim.scene.parse import load_scene
    from morphsim.sim.terms import assembly
    from morphsim.validation.references import shape_rms

    model = assemble(load_scene(scene_path)).model
    xd = np.asarray(meshio.read(os.path.join(dyn_out, "final.vtu")).points, dtype=np.float64)
    xn = np.asarray(meshio.read(os.path.join(new_out, "final.vtu")).points, dtype=np.float64)
    nr = newton(model, xd, 1.0)
    return {"polished_iterations": nr.iterations, "polished_converged": nr.converged,
            "polished_energy": nr.energy, "newton_energy_terms": assembly.energy(model, xn, 1.0),
            "polished_shape_diff": shape_rms(xn, nr.x) / size}


def _branches(scene_path, outs):
    """The branch of every pattern centre and junction in each run's final state
    (:func:`morphsim.validation.references.centre_branches`: up / down above the rim plane, peak / pit / flat by one
    thickness against the surrounding ring), per run."""
    import meshio
    import numpy as np

    from morphsim.pipeline.assemble import assemble
    from morphsim.scene.parse import load_scene
    from morphsim.validation.references import centre_branches

    asm = assemble(load_scene(scene_path))
    res = []
    for out in outs:
        x = np.asarray(meshio.read(os.path.join(out, "final.vtu")).points, dtype=np.float64)
        res.append([(b.pattern, b.side, b.local, round(b.height, 6)) for b in centre_branches(asm, x)])
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", help="scene names in scenes/ (default: all)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--record", action="store_true", help="write recordings (as the README's main job does)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "finish_benchmark"))
    ap.add_argument("--reuse", nargs="*", default=[], choices=["dynamic", "newton"],
                    help="take these runs from out/finish_benchmark/ when an earlier run of the tool left them")
    args = ap.parse_args(argv)
    sys.path.insert(0, ROOT)
    from morphsim.scene.parse import load_scene

    # names relative to scenes/ without .yaml (stability/contraction_0.3 for the stability suite)
    names = args.scenes or sorted(os.path.basename(p)[:-5] for p in glob.glob(os.path.join(ROOT, "scenes", "*.yaml")))
    rows = []
    for name in names:
        path = os.path.join(ROOT, "scenes", name + ".yaml")
        scene = load_scene(path)
        res = {}
        for finish in ("dynamic", "newton"):
            out = os.path.join(ROOT, "out", "finish_benchmark", name, finish)
            res[finish] = (_reused(out) if finish in args.reuse else None) or _run(path, finish, out, args.threads,
                                                                                 args.record)
            print(f"{name} {finish}: rc {res[finish]['rc']} {res[finish]['wall_s']:.1f} s", flush=True)
        row = {"scene": name}
        for finish, r in res.items():
            s = r["summary"]
            ph = s.get("phases") or {}
            row[finish] = {"rc": r["rc"], "wall_s": r["wall_s"], "converged": s.get("converged"),
                           "steps": s.get("steps"), "newton_iterations": (ph.get("newton") or {}).get("iterations", 0),
                           "coarse_newton_iterations": (ph.get("coarse_newton") or {}).get("iterations"),
                           "coarse_triangles": (ph.get("coarse") or {}).get("triangles"),
                           "energy": (s.get("stretch_energy", math.nan) + s.get("bend_energy", math.nan)),
                           "p95": (s.get("strain") or {}).get("outside", {}).get("p95"),
                           "residual": s.get("residual"), "message": s.get("message", ""),
                           "strain_ok": s.get("strain_ok"), "phases": ph}
        dyn_out = os.path.join(ROOT, "out", "finish_benchmark", name, "dynamic")
        new_out = os.path.join(ROOT, "out", "finish_benchmark", name, "newton")
        try:
            row.update(_compare(new_out, dyn_out))
            ba, bb = _branches(path, (new_out, dyn_out))
            row["centre_branches"] = {"newton": ba, "dynamic": bb}
            row["same_branch"] = [q[1:3] for q in ba] == [q[1:3] for q in bb]
            row.update(_polish(path, dyn_out, new_out, row["size"]))
        except Exception as exc:          # a failed run has no final.vtu: the row says so
            row["compare_error"] = str(exc)
        row["speedup"] = row["dynamic"]["wall_s"] / row["newton"]["wall_s"]
        rows.append(row)
    _write(rows, args)


def _write(rows, args):
    from morphsim.base.machine import cpu_name

    cpu = cpu_name()
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    lines = [f"# finish: dynamic vs newton ({cpu}, {os.cpu_count()} cores, {args.threads} thread(s), "
             f"recording {'on' if args.record else 'off'})", "",
             "Written by `python tools/finish_benchmark.py`.  Steps: dynamic steps (+ Newton iterations; with the "
             "two-level start, `solver.coarse: auto`, the dynamic steps and the first Newton iterations are on the "
             "coarse mesh of twice the edge, the last on the scene's mesh).  "
             "Shape: RMS distance of the two final shapes after the best rigid alignment / domain size.", "",
             "| scene | dynamic steps | dynamic s | newton steps + it | newton s | speed-up | energy dyn | energy newton "
             "| energy change | p95 dyn | p95 newton | residual newton | shape diff | same branch | same state "
             "| dynamic polished: it, energy change, shape diff | same minimum |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    tot_d = tot_n = 0.0
    for r in rows:
        d, n = r["dynamic"], r["newton"]
        tot_d += d["wall_s"]
        tot_n += n["wall_s"]
        de = (n["energy"] - d["energy"]) / d["energy"] if d["energy"] else math.nan
        p_d, p_n = d["p95"] or math.nan, n["p95"] or math.nan
        # the issue's criteria: shape within 1e-3 of the domain size, energy within 0.1 % or lower, strain
        # p95 not higher (to the 3 digits reported), the same branch
        same = (r.get("shape_diff", math.inf) <= 1e-3 and de <= 1e-3 and float(f"{p_n:.2e}") <= float(f"{p_d:.2e}")
                and r.get("same_branch") is True)
        r["same_state"] = bool(same)
        pe = ((r["newton_energy_terms"] - r["polished_energy"]) / r["polished_energy"]
              if r.get("polished_energy") else math.nan)
        same_min = r.get("polished_shape_diff", math.inf) <= 1e-3 and abs(pe) <= 1e-3
        r["same_minimum"] = bool(same_min)
        it = (f"{n['steps']} + {n['newton_iterations']}" if n.get("coarse_triangles") is None else
              f"{n['steps']} + {n['coarse_newton_iterations']} (coarse, {n['coarse_triangles']} tri) + {n['newton_iterations']}")
        lines.append(f"| {r['scene']} | {d['steps']} | {d['wall_s']:.1f} | {it} | "
                     f"{n['wall_s']:.1f} | {r['speedup']:.2f} | {d['energy']:.6e} | {n['energy']:.6e} | {100 * de:+.3f} % | "
                     f"{p_d:.2e} | {p_n:.2e} | {(n['residual'] or math.nan):.1e} | "
                     f"{r.get('shape_diff', math.nan):.1e} | {r.get('same_branch', '?')} | {'yes' if same else 'NO'} | "
                     f"{r.get('polished_iterations', '?')}, {100 * pe:+.4f} %, {r.get('polished_shape_diff', math.nan):.1e} | "
                     f"{'yes' if same_min else 'NO'} |")
    lines += ["", f"Total wall: dynamic {tot_d:.0f} s, newton {tot_n:.0f} s, ratio {tot_d / max(tot_n, 1e-9):.2f}.", "",
              "Same state: the issue's test against the dynamic run as it stops (shape within 1e-3 of the domain size, "
              "energy at most 0.1 % higher, strain p95 not higher, same branch).  Same minimum: the dynamic run's final "
              "state polished by Newton (it stops at its force tolerance while still creeping) against the default "
              "run: shape within 1e-3, energy within 0.1 %.  A centre's branch (`morphsim.validation.references.centre_branches`): "
              "peak / pit when it stands more than one thickness off its surrounding ring, else flat, and up / down "
              "by its side of the rim plane."]
    json.dump({"cpu": cpu, "cores": os.cpu_count(), "threads": args.threads, "rows": rows,
               "total_dynamic_s": tot_d, "total_newton_s": tot_n}, open(args.out + ".json", "w"), indent=1)
    open(args.out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
