"""Behaviour fingerprint of every shipped scene: the mesh (a hash of its vertices, triangles, regions and
interface edges), the dynamic steps, the Newton iterations (coarse and fine) and the final energy.

    python tools/fingerprint.py --out before.json                 # every scenes/*.yaml
    python tools/fingerprint.py --out after.json --scenes cone spirals
    python tools/fingerprint.py --compare before.json after.json  # the table: same mesh, steps, energy?
    OPENBLAS_CORETYPE=SkylakeX python tools/fingerprint.py --out skx.json   # the same under another BLAS kernel
    python tools/fingerprint.py --compare haswell.json skx.json --mesh-energy --rtol 1e-10   # issue 23's criterion
    python tools/fingerprint.py --mesh-only --out mesh.json     # trace and mesh only (a second a scene)
    python tools/fingerprint.py --kernels Haswell SkylakeX Sandybridge --out docs/determinism   # the kernels' table

Each scene runs in a fresh process (the kernel runtimes are global to a process) through the public API
(``morphsim.load_scene``, ``morphsim.run_scene``), without the recording or the VTU, so the same tool
measures any version of the package.  A benchmark, not a test: a run takes the scene's full time.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import subprocess
import sys
import time
from typing import Optional

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_CHILD = r"""
import hashlib, json, sys, tempfile
import numpy as np
import morphsim
scene = morphsim.load_scene(sys.argv[1]).with_overrides(output={"vtu": False, "record": False})
if sys.argv[2] == "mesh":
    from morphsim.pipeline.assemble import assemble
    mesh = assemble(scene).mesh
else:
    with tempfile.TemporaryDirectory() as out:
        res = morphsim.run_scene(scene, out_dir=out, record=False)
    mesh = res.assembly.mesh
h = hashlib.sha256()
for a, dt in ((mesh.V, np.float64), (mesh.T, np.int64), (mesh.region, np.int64),
              (mesh.interface_edges, np.int64), (mesh.curve_id, np.int64)):
    h.update(np.ascontiguousarray(np.asarray(a, dtype=dt)).tobytes())
if sys.argv[2] == "mesh":
    print("FINGERPRINT " + json.dumps({"mesh": h.hexdigest()[:16], "vertices": int(len(mesh.V)),
                                       "triangles": int(len(mesh.T))}))
    sys.exit(0)
s = res.summary
ph = s.get("phases") or {}
print("FINGERPRINT " + json.dumps({
    "mesh": h.hexdigest()[:16], "vertices": int(len(mesh.V)), "triangles": int(len(mesh.T)),
    "steps": s.get("steps"), "newton_coarse": (ph.get("coarse_newton") or {}).get("iterations"),
    "newton": (ph.get("newton") or {}).get("iterations"), "coarse_triangles": (ph.get("coarse") or {}).get("triangles"),
    "energy": s["stretch_energy"] + s["bend_energy"], "converged": s["converged"], "reason": s.get("reason"),
    "p95": s["strain"]["outside"]["p95"], "wall_s": s["wall_s"]}))
"""


def fingerprint(path: str, mesh_only: bool = False, env: Optional[dict] = None) -> dict:
    """The fingerprint of the scene file ``path`` (relative to the repository), from a fresh process with the
    environment ``env`` (default: this one's); ``mesh_only``: assemble only (trace and mesh), no run."""
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", _CHILD, path, "mesh" if mesh_only else "run"], cwd=ROOT,
                       capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t
    for line in p.stdout.splitlines():
        if line.startswith("FINGERPRINT "):
            return dict(json.loads(line[len("FINGERPRINT "):]), process_s=wall)
    return {"error": (p.stderr or p.stdout)[-800:], "rc": p.returncode, "process_s": wall}


def compare(a_path: str, b_path: str, rtol: float = 1e-12, mesh_energy: bool = False, times: bool = False) -> int:
    """The table of two fingerprint files; same = same mesh and energy within ``rtol`` relative, and (unless
    ``mesh_energy``) the same steps and Newton iterations.  ``times``: also each run's process seconds, before
    and after, and their ratio."""
    a, b = json.load(open(a_path)), json.load(open(b_path))
    tcols = " process s (a / b) | b / a |" if times else ""
    print(f"| scene | mesh | triangles | steps | Newton (coarse + fine) | energy | relative difference | same |{tcols}")
    print("|---|---|---|---|---|---|---|---|" + ("---|---|" if times else ""))
    bad = 0
    for name in sorted(set(a["scenes"]) | set(b["scenes"])):
        x, y = a["scenes"].get(name), b["scenes"].get(name)
        if x is None or y is None or "error" in x or "error" in y:
            print(f"| {name} | missing or failed in one | | | | | | no |")
            bad += 1
            continue
        if "energy" not in x or "energy" not in y:          # mesh-only fingerprints
            same = x["mesh"] == y["mesh"]
            bad += not same
            print(f"| {name} | {x['mesh']} / {y['mesh']} | {x['triangles']} / {y['triangles']} | | | | | "
                  f"{'yes' if same else 'NO'} |")
            continue
        rel = abs(x["energy"] - y["energy"]) / max(abs(x["energy"]), 1e-300)
        same = x["mesh"] == y["mesh"] and rel <= rtol and (mesh_energy or (
            x["steps"] == y["steps"] and x["newton"] == y["newton"] and x["newton_coarse"] == y["newton_coarse"]))
        bad += not same
        def pair(k):
            return f"{x[k]}" if x[k] == y[k] else f"{x[k]} / {y[k]}"
        tv = (f" {x['process_s']:.1f} / {y['process_s']:.1f} | {y['process_s'] / x['process_s']:.2f} |"
              if times and x.get("process_s") and y.get("process_s") else (" | |" if times else ""))
        print(f"| {name} | {pair('mesh')} | {pair('triangles')} | {pair('steps')} | "
              f"{pair('newton_coarse')} + {pair('newton')} | {y['energy']:.10e} | {rel:.1e} | {'yes' if same else 'NO'} |"
              f"{tv}")
    print(f"\n{a_path}: {a.get('env')}; {b_path}: {b.get('env')}")
    print(f"{len(set(a['scenes']) | set(b['scenes'])) - bad} same, {bad} different")
    return 1 if bad else 0


def kernel_table(paths, out_md: str, rtol: float = 1e-10) -> int:
    """Issue 23's table over fingerprint files of one tree under several BLAS kernels: per scene the mesh
    hash (the same in all?), the triangles, the first file's energy and each other's relative difference, and
    the Newton iterations under each; writes ``out_md``.  Returns the number of scenes that differ."""
    runs = [json.load(open(p)) for p in paths]
    kernels = [r["env"].get("OPENBLAS_CORETYPE") or "(unset)" for r in runs]
    names = sorted(set.intersection(*(set(r["scenes"]) for r in runs)))
    lines = ["| scene | mesh (all kernels) | triangles | energy (" + kernels[0] + ") | "
             + " | ".join(f"rel. diff. {k}" for k in kernels[1:]) + " | Newton it. (" + " / ".join(kernels) + ") | same |",
             "|---|---|---|---|" + "---|" * (len(kernels) - 1) + "---|---|"]
    bad = 0
    for n in names:
        fps = [r["scenes"][n] for r in runs]
        if any("error" in f for f in fps):
            lines.append(f"| {n} | failed in one | | | " + "| " * (len(kernels) - 1) + "| no |")
            bad += 1
            continue
        e0 = fps[0]["energy"]
        rels = [abs(f["energy"] - e0) / max(abs(e0), 1e-300) for f in fps[1:]]
        meshes = {f["mesh"] for f in fps}
        same = len(meshes) == 1 and all(r <= rtol for r in rels)
        bad += not same
        its = " / ".join(f"{f['newton_coarse'] or 0} + {f['newton']}" for f in fps)
        lines.append(f"| {n} | {meshes.pop() if len(meshes) == 1 else 'DIFFERENT'} | {fps[0]['triangles']} | {e0:.10e} | "
                     + " | ".join(f"{r:.1e}" for r in rels) + f" | {its} | {'yes' if same else 'NO'} |")
    lines.append("")
    lines.append(f"{len(names) - bad} of {len(names)} scenes: the same mesh and the same final energy within {rtol:g} relative.")
    with open(out_md, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", help="scene names (default: every scenes/*.yaml)")
    ap.add_argument("--out", default="fingerprint.json")
    ap.add_argument("--compare", nargs=2, metavar=("A.json", "B.json"))
    ap.add_argument("--mesh-only", action="store_true", help="trace and mesh only (the mesh hash), no run")
    ap.add_argument("--kernels", nargs="+", metavar="CORETYPE",
                    help="run every scene under each OPENBLAS_CORETYPE (fresh processes; --out is the prefix of "
                         "one JSON per kernel) and write the table PREFIX.md")
    ap.add_argument("--table", nargs="+", metavar="FP.json", help="write the kernels' table of these files to --out")
    ap.add_argument("--rtol", type=float, default=1e-12, help="--compare: relative energy tolerance (default 1e-12)")
    ap.add_argument("--times", action="store_true", help="--compare: also the process seconds before / after")
    ap.add_argument("--mesh-energy", action="store_true",
                    help="--compare: same = same mesh and energy within --rtol (steps and iterations may differ)")
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare, rtol=args.rtol, mesh_energy=args.mesh_energy, times=args.times)
    if args.table:
        return 1 if kernel_table(args.table, args.out, max(args.rtol, 1e-10)) else 0
    if args.kernels:
        paths = []
        for k in args.kernels:
            paths.append(f"{args.out}_{k}.json")
            env = dict(os.environ, OPENBLAS_CORETYPE=k)
            subprocess.run([sys.executable, os.path.abspath(__file__), "--out", paths[-1]]
                           + (["--scenes", *args.scenes] if args.scenes else []), env=env, check=True)
        return 1 if kernel_table(paths, f"{args.out}.md", max(args.rtol, 1e-10)) else 0
    names = args.scenes or sorted(os.path.splitext(os.path.basename(p))[0]
                                  for p in glob.glob(os.path.join(ROOT, "scenes", "*.yaml")))
    env = {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
    result = {"env": env, "scenes": {}}
    for name in names:
        fp = fingerprint(os.path.join("scenes", name + ".yaml"), args.mesh_only)
        result["scenes"][name] = fp
        print(name, json.dumps(fp), flush=True)
        with open(args.out, "w") as fh:
            json.dump(result, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
