"""Benchmark: triangle-steps per second per backend, precision and thread count, and time to solution.

    python tools/benchmark.py                       # throughput on the cone mesh + time to solution
    python tools/benchmark.py --backends taichi --threads 1 2 --steps 2000 --no-solve

Each configuration runs in a fresh subprocess (Taichi's runtime is process-global), on the mesh of
``scenes/cone.yaml`` (or ``--scene``).  Throughput excludes compilation: a warm-up of 50 steps, then
``--steps`` timed steps.  Time to solution is the whole ``morphsim scene`` job (wall time including
meshing and compilation, without recording).  Prints a Markdown table for the README.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _one(scene_path, backend, precision, threads, steps, device):
    sys.path.insert(0, ROOT)
    import numpy as np

    from morphsim.pipeline.assemble import assemble, scene_initial_shape
    from morphsim.scene.parse import load_scene
    from morphsim.sim.scales import stable_dt

    scene = load_scene(scene_path)
    asm = assemble(scene)
    from morphsim.sim.backends import load_backend

    t = time.perf_counter()
    be = load_backend(backend)(asm.model, device=device, precision=precision, threads=threads)
    x0 = scene_initial_shape(asm)
    be.set_state(x0, np.zeros_like(x0))
    dt = 0.5 * stable_dt(asm.model)
    for _ in range(50):
        be.step(0.5, dt, 0.0)
    setup = time.perf_counter() - t
    t = time.perf_counter()
    for _ in range(steps):
        be.step(0.5, dt, 0.0)
    be.get_state()
    wall = time.perf_counter() - t
    return {"backend": backend, "precision": precision, "threads": threads, "device": device,
            "triangles": asm.model.n_triangles, "steps": steps, "wall_s": wall, "setup_s": setup,
            "tri_steps_per_s": asm.model.n_triangles * steps / wall}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "cone.yaml"))
    p.add_argument("--backends", nargs="+", default=["taichi", "warp"])
    p.add_argument("--precisions", nargs="+", default=["f64", "f32"])
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--device", default="cpu")
    p.add_argument("--no-solve", action="store_true", help="skip the time-to-solution run")
    p.add_argument("--json", help="also write the rows to this JSON file")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.worker:
        backend, precision, threads = a.worker.split(",")
        print("RESULT " + json.dumps(_one(a.scene, backend, precision, int(threads), a.steps, a.device)))
        return
    rows = []
    for be in a.backends:
        for prec in a.precisions:
            for th in (a.threads if be == "taichi" else [1]):
                cmd = [sys.executable, __file__, "--scene", a.scene, "--steps", str(a.steps), "--device", a.device,
                       "--worker", f"{be},{prec},{th}"]
                out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
                line = [l for l in out.stdout.splitlines() if l.startswith("RESULT ")]
                if not line:
                    print(f"{be} {prec} threads={th}: failed\n{out.stderr[-2000:]}", file=sys.stderr)
                    continue
                r = json.loads(line[0][7:])
                rows.append(r)
                print(f"{be:7s} {prec} threads={th}: {r['tri_steps_per_s'] / 1e6:7.2f} M triangle-steps/s "
                      f"({r['triangles']} triangles, set-up+compile {r['setup_s']:.1f} s)", flush=True)
    print(f"\nMachine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print("\n| backend | precision | threads | triangles | M triangle-steps/s | set-up + compile (s) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['backend']} | {r['precision']} | {r['threads']} | {r['triangles']} | "
              f"{r['tri_steps_per_s'] / 1e6:.1f} | {r['setup_s']:.1f} |")
    if not a.no_solve:
        print("\nTime to solution (morphsim scene, no recording):")
        for be in a.backends:
            t = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "morphsim.cli", "scene", a.scene, "--backend", be,
                                  "--no-record", "--quiet", "--out", os.path.join(ROOT, "out", f"bench-{be}")],
                                 capture_output=True, text=True, cwd=ROOT)
            wall = time.perf_counter() - t
            summ = json.load(open(os.path.join(ROOT, "out", f"bench-{be}", "summary.json")))
            rows.append({"solve": be, "wall_s": wall, "summary": summ})
            print(f"  {be}: {wall:.1f} s wall (exit {out.returncode}), {summ['steps']} steps, converged "
                  f"{summ['converged']}, strain p95 outside blunted zones {summ['strain']['outside']['p95']:.2e}")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=2)


if __name__ == "__main__":
    main()
