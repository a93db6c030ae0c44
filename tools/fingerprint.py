"""Behaviour fingerprint of every shipped scene: the mesh (a hash of its vertices, triangles, regions and
interface edges), the dynamic steps, the Newton iterations (coarse and fine) and the final energy.

    python tools/fingerprint.py --out before.json                 # every scenes/*.yaml
    python tools/fingerprint.py --out after.json --scenes cone spirals
    python tools/fingerprint.py --compare before.json after.json  # the table: same mesh, steps, energy?
    OPENBLAS_CORETYPE=SkylakeX python tools/fingerprint.py --out skx.json   # the same under another BLAS kernel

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


def compare(a_path: str, b_path: str) -> int:
    a, b = json.load(open(a_path)), json.load(open(b_path))
    print(f"| scene | mesh | triangles | steps | Newton (coarse + fine) | energy | relative difference | same |")
    print("|---|---|---|---|---|---|---|---|")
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
        same = (x["mesh"] == y["mesh"] and x["steps"] == y["steps"] and x["newton"] == y["newton"]
                and x["newton_coarse"] == y["newton_coarse"] and rel <= 1e-12)
        bad += not same
        def pair(k):
            return f"{x[k]}" if x[k] == y[k] else f"{x[k]} / {y[k]}"
        print(f"| {name} | {pair('mesh')} | {pair('triangles')} | {pair('steps')} | "
              f"{pair('newton_coarse')} + {pair('newton')} | {y['energy']:.10e} | {rel:.1e} | {'yes' if same else 'NO'} |")
    print(f"\n{a_path}: {a.get('env')}; {b_path}: {b.get('env')}")
    print(f"{len(set(a['scenes']) | set(b['scenes'])) - bad} same, {bad} different")
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", help="scene names (default: every scenes/*.yaml)")
    ap.add_argument("--out", default="fingerprint.json")
    ap.add_argument("--compare", nargs=2, metavar=("A.json", "B.json"))
    ap.add_argument("--mesh-only", action="store_true", help="trace and mesh only (the mesh hash), no run")
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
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
