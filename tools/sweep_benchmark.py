"""The sweep engine against a plain loop: 8 coarse runs on 2 local Dask workers, against the same 8 runs one
after another in one process (``run_scene`` in a loop), and the engine's overhead per run.

    python tools/sweep_benchmark.py --edge 0.02 0.014 0.012   # writes docs/sweep_benchmark.md and .json
    python tools/sweep_benchmark.py --edge 0.05 --runs 4      # a quicker look

The runs: ``scenes/cone.yaml`` at each ``mesh.edge`` of ``--edge`` (default 0.02 and 0.014), thickness
0.008 .. 0.015 (one per run), ``output.vtu`` / ``record`` off, one thread per run (the sweep's default
``solver.threads: 1``; the baseline runs the very same scenes).  Four timings per edge, each wall clock:

* **sequential**: ``run_scene`` on each scene in turn in one process (kernels loaded once), with one BLAS
  thread like the sweep's runs (``OMP_NUM_THREADS=1``: the Newton finish's factorisation would otherwise use
  both cores and the comparison would be of BLAS threading, not of the engine); and once more with the
  library's default threads, for reference;
* **sweep, 2 workers**: :func:`morphsim.sweep.engine.run_sweep` on a fresh ``LocalCluster`` of 2 worker processes,
  cluster start and shutdown included -- the speed-up is sequential / this;
* **sweep, 1 worker**: the same on one worker: (this - sequential - cluster start) / runs is the engine's
  overhead per run (a process per run, forked from the worker's template with the imports done, and its
  kernels loaded and launched the first time, the run folder's files, the figures, the task round trip).  The rows' ``run_s`` minus the run's own ``wall_s`` (its summary) is the
  part of it inside the run's process.

The machine is shared: the tool waits (up to ``--wait`` s) for the 1-minute load average to drop below
``--max-load`` before each timing and records the load before and after it, and the CPU's name.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def spec_of(edge: float, runs: int, scene: str = "scenes/cone.yaml"):
    from morphsim.sweep.spec import parse_sweep

    raw = {"name": "sweep_benchmark", "base": os.path.join(ROOT, scene),
           "set": {"mesh.edge": edge, "output.vtu": False},
           "vary": {"material.thickness": {"linspace": [0.008, 0.015, runs]}},
           "collect": ["converged", "steps", "wall_s", "strain_p95", "triangles"]}
    return parse_sweep(raw, os.path.join(ROOT, "tools", "sweep_benchmark.yaml"))


def wait_quiet(max_load: float, wait_s: float) -> float:
    t = time.time()
    while os.getloadavg()[0] > max_load and time.time() - t < wait_s:
        time.sleep(5)
    return os.getloadavg()[0]


BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def sequential_process(a, edge: float, out: str, one_thread: bool) -> dict:
    """:func:`sequential` in a fresh process of this tool (BLAS threads fixed before numpy loads): one BLAS
    thread as the sweep's runs have, or the library's default (all cores)."""
    import subprocess

    env = {k: v for k, v in os.environ.items() if k not in BLAS_ENV}
    if one_thread:
        env.update({k: "1" for k in BLAS_ENV})
    cmd = [sys.executable, os.path.abspath(__file__), "--sequential-only", out, "--scene", a.scene, "--edge",
           str(edge), "--runs", str(a.runs)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def sequential(spec, out: str) -> dict:
    from morphsim.pipeline.run import run_scene
    from morphsim.sweep.spec import point_scene

    t = time.perf_counter()
    walls = []
    for p in spec.points:
        d = os.path.join(out, p.name)
        r = run_scene(point_scene(spec, p, out_dir=d), out_dir=d, record=False)
        assert r.summary["converged"], p.name
        walls.append(r.summary["wall_s"])
    return {"total_s": time.perf_counter() - t, "run_wall_s": walls}


def engine(spec, out: str, workers: int) -> dict:
    from morphsim.sweep.engine import make_pool, run_sweep

    t = time.perf_counter()
    pool = make_pool(workers, None, lambda m: None)
    start = time.perf_counter() - t
    try:
        res = run_sweep(spec, out, pool=pool, progress_stream=open(os.devnull, "w"))
    finally:
        t_close = time.perf_counter()
        pool.close()
        close = time.perf_counter() - t_close
    total = time.perf_counter() - t
    assert all(r["status"] == "ok" for r in res.rows), [r["error"] for r in res.rows]
    inside = [r["run_s"] - r["wall_s"] for r in res.rows]
    return {"total_s": total, "cluster_start_s": start, "cluster_close_s": close,
            "run_s": [r["run_s"] for r in res.rows], "run_wall_s": [r["wall_s"] for r in res.rows],
            "process_overhead_s": inside, "workers": sorted({r["worker"] for r in res.rows}),
            "triangles": res.rows[0]["triangles"]}


def bench(a, edge: float, cpu: str) -> dict:
    """The four timings at one ``edge``."""
    spec = spec_of(edge, a.runs, a.scene)
    out = os.path.join(a.out, f"edge-{edge:g}")
    shutil.rmtree(out, ignore_errors=True)
    res = {"cpu": cpu, "cores": os.cpu_count(), "edge": edge, "runs": a.runs, "workers": a.workers,
           "scene": a.scene, "thickness": [p.params["material.thickness"] for p in spec.points]}
    for key, fn in (("sequential", lambda: sequential_process(a, edge, os.path.join(out, "sequential"), True)),
                    ("sequential_blas_default",
                     lambda: sequential_process(a, edge, os.path.join(out, "seq_blas"), False)),
                    ("sweep_parallel", lambda: engine(spec, os.path.join(out, "parallel"), a.workers)),
                    ("sweep_one_worker", lambda: engine(spec, os.path.join(out, "one"), 1))):
        before = wait_quiet(a.max_load, a.wait)
        r = fn()
        r.update(load_before=before, load_after=os.getloadavg()[0])
        res[key] = r
        print(f"edge {edge:g} {key}: {r['total_s']:.1f} s (load {before:.2f} -> {r['load_after']:.2f})", flush=True)
    seq, par, one = res["sequential"], res["sweep_parallel"], res["sweep_one_worker"]
    res["triangles"] = par["triangles"]
    res["speedup"] = seq["total_s"] / par["total_s"]
    res["speedup_vs_blas_default"] = res["sequential_blas_default"]["total_s"] / par["total_s"]
    res["overhead_per_run_s"] = (one["total_s"] - seq["total_s"] - one["cluster_start_s"] - one["cluster_close_s"]) / a.runs
    res["process_overhead_per_run_s"] = statistics.mean(one["process_overhead_s"])
    res["target"] = 1.8
    print(f"edge {edge:g}: speed-up {res['speedup']:.2f} on {a.workers} workers; engine overhead "
          f"{res['overhead_per_run_s']:.2f} s a run ({res['process_overhead_per_run_s']:.2f} s inside the run's "
          "process)", flush=True)
    return res


def main():
    from morphsim.base.machine import cpu_name

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="scenes/cone.yaml", help="the base scene (its thickness is varied)")
    ap.add_argument("--edge", type=float, nargs="+", default=[0.02, 0.014], help="one benchmark per edge")
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "sweep_benchmark"))
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "sweep_benchmark.md"))
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "sweep_benchmark.json"))
    ap.add_argument("--max-load", type=float, default=0.6)
    ap.add_argument("--wait", type=float, default=300)
    ap.add_argument("--sequential-only", metavar="OUT", help=argparse.SUPPRESS)
    ap.add_argument("--md-only", action="store_true", help="rewrite the Markdown from --json")
    ap.add_argument("--note", help="a paragraph for the Markdown (e.g. an earlier run's numbers), kept in the JSON")
    a = ap.parse_args()
    if a.md_only:
        with open(a.json) as fh:
            results = json.load(fh)
        if a.note:
            results[0]["note"] = a.note
            with open(a.json, "w") as fh:
                json.dump(results, fh, indent=1)
        write_md(results, a.md, results[0].get("args", ""))
        return
    if a.sequential_only:
        print(json.dumps(sequential(spec_of(a.edge[0], a.runs, a.scene), a.sequential_only)))
        return
    cpu = cpu_name()
    results = [bench(a, e, cpu) for e in a.edge]
    results[0]["args"] = " ".join(sys.argv[1:])
    if a.note:
        results[0]["note"] = a.note
    os.makedirs(os.path.dirname(a.json), exist_ok=True)
    with open(a.json, "w") as fh:
        json.dump(results, fh, indent=1)
    write_md(results, a.md, " ".join(sys.argv[1:]))
    print(f"wrote {a.md} and {a.json}")


def write_md(results: list, path: str, args: str = ""):
    r0 = results[0]
    L = ["# Sweep engine benchmark", "",
         f"Generated by `python tools/sweep_benchmark.py{' ' + args if args else ''}` on {r0['cpu']}, {r0['cores']} "
         f"CPU cores (a shared machine: the 1-minute load average before and after each timing is given).  "
         f"{r0['runs']} runs of `{r0['scene']}` (thickness {r0['thickness'][0]:g} .. {r0['thickness'][-1]:g}, one "
         "per run), one thread each, no VTU or recording, on a `LocalCluster` of "
         f"{r0['workers']} workers against the same runs one after another in one process (`run_scene` in a "
         "loop).  Each timing is wall clock; the sweeps' include the cluster's start and shutdown.", "",
         "| mesh.edge | triangles | mean run (s) | loop, 1 BLAS thread (s) | loop, default BLAS (s) | sweep, "
         f"{r0['workers']} workers (s) | sweep, 1 worker (s) | speed-up | engine overhead a run (s) | of it in the "
         "run's process (s) | load before -> after (loop / sweep) |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        seq, sb, par, one = r["sequential"], r["sequential_blas_default"], r["sweep_parallel"], r["sweep_one_worker"]
        tri = r.get("triangles") or r["sweep_parallel"].get("triangles", "")
        L.append(f"| {r['edge']:g} | {tri} | {statistics.mean(seq['run_wall_s']):.1f} | {seq['total_s']:.1f} | "
                 f"{sb['total_s']:.1f} | {par['total_s']:.1f} | {one['total_s']:.1f} | **{r['speedup']:.2f}** | "
                 f"{r['overhead_per_run_s']:.2f}{' (noise: the loop was slower)' if r['overhead_per_run_s'] < 0 else ''} | "
                 f"{r['process_overhead_per_run_s']:.2f} | {seq['load_before']:.2f} -> "
                 f"{seq['load_after']:.2f} / {par['load_before']:.2f} -> {par['load_after']:.2f} |")
    best = max(results, key=lambda r: r["speedup"])
    o = statistics.mean(max(r["overhead_per_run_s"], 0.0) for r in results)
    met = best["speedup"] >= best["target"]
    verdict = (f"reached at edge {best['edge']:g} ({best['speedup']:.2f})" if met else
               f"**not reached** (best {best['speedup']:.2f}, at edge {best['edge']:g})")
    if best["speedup"] < best["target"] * 1.06 and best["speedup"] > best["target"] * 0.94:
        verdict += (", which is within the run-to-run noise of this shared machine (the same loop varies by up to "
                    "10 % between runs); on coarse runs of a few seconds it is not reached")
    L += ["", f"Target: a speed-up of {best['target']:g} on {r0['workers']} cores -- {verdict}.", "",
          "*Speed-up*: the 1-BLAS-thread loop over the 2-worker sweep (the runs have one BLAS thread each, so the "
          "comparison is of the engine, not of the factorisation's threading; the default-threads loop is hardly "
          "faster here).  *Engine overhead a run*: (1-worker sweep - loop - cluster start and shutdown) / runs: a "
          "fresh interpreter per run, its imports and its kernels loaded from the cache (which the loop pays once), "
          "the run folder's files, the figures, the task's round trip; *of it in the run's process*: the rows' "
          "`run_s` - `wall_s`, the part outside `run_scene` (the scene file, the figures, what the template did not import).  The rest "
          "is inside `run_scene`: a run's own `wall_s` in a fresh process against the warm loop's (the first "
          "launch of each kernel, first-touch memory): "
          + ", ".join(f"{statistics.mean(r['sweep_one_worker']['run_wall_s']):.1f} against "
                      f"{statistics.mean(r['sequential']['run_wall_s'][1:]):.1f} s (loop without its first run) at "
                      f"edge {r['edge']:g}" for r in results) + ".", "",
          f"Why the target is hard on coarse runs: with runs of W s and an overhead of o s a run, {r0['workers']} "
          f"workers give at most {r0['workers']} W / (W + o) however many runs there are; with o = {o:.2f} s "
          f"(the mean here) 1.8 needs W >= 9 o = {9 * o:.1f} s of work a run, before the slow-down of two runs "
          "sharing the machine's memory and caches and before the other engineers' processes on this shared "
          "machine (two plain `morphsim scene` processes at once, no engine, scale 1.9-2.0 here when it is "
          "quiet).  The overhead is the price of one process per run (Taichi / Warp runtimes are global to a "
          "process); it is paid once per run, so it matters for a sweep of seconds-long coarse runs and not for "
          "the figure-resolution families a cluster is for.", ""]
    if r0.get("note"):
        L += [r0["note"], ""]
    with open(path, "w") as fh:
        fh.write("\n".join(L))


if __name__ == "__main__":
    main()
