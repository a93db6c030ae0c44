"""The sweep engine against a plain loop: 8 coarse runs on 2 local Dask workers, against the same 8 runs one
after another in one process (``run_scene`` in a loop), and the engine's overhead per run.

    python tools/sweep_benchmark.py                      # writes docs/sweep_benchmark.md and .json
    python tools/sweep_benchmark.py --edge 0.05 --runs 4 # a quicker look

The runs: ``scenes/cone.yaml`` at ``mesh.edge`` ``--edge`` (default 0.02), thickness 0.008 .. 0.015 (one
per run), ``output.vtu`` / ``record`` off, one thread per run (the sweep's default ``solver.threads: 1``;
the baseline runs the very same scenes).  Three timings, each wall clock:

* **sequential**: ``run_scene`` on each scene in turn in this process (kernels loaded once);
* **sweep, 2 workers**: :func:`morphsim.sweep.run_sweep` on a fresh ``LocalCluster`` of 2 worker processes,
  cluster start and shutdown included -- the speed-up is sequential / this;
* **sweep, 1 worker**: the same on one worker: (this - sequential - cluster start) / runs is the engine's
  overhead per run (a fresh interpreter per run, its imports and kernel load, the run folder's files, the
  figures, the task round trip).  The rows' ``run_s`` minus the run's own ``wall_s`` (its summary) is the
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


def spec_of(edge: float, runs: int):
    from morphsim.sweep_spec import parse_sweep

    raw = {"name": "sweep_benchmark", "base": os.path.join(ROOT, "scenes", "cone.yaml"),
           "set": {"mesh.edge": edge, "output.vtu": False},
           "vary": {"material.thickness": {"linspace": [0.008, 0.015, runs]}},
           "collect": ["converged", "steps", "wall_s", "strain_p95"]}
    return parse_sweep(raw, os.path.join(ROOT, "tools", "sweep_benchmark.yaml"))


def wait_quiet(max_load: float, wait_s: float) -> float:
    t = time.time()
    while os.getloadavg()[0] > max_load and time.time() - t < wait_s:
        time.sleep(5)
    return os.getloadavg()[0]


def sequential(spec, out: str) -> dict:
    from morphsim.run import run_scene
    from morphsim.sweep_spec import point_scene

    t = time.perf_counter()
    walls = []
    for p in spec.points:
        d = os.path.join(out, p.name)
        r = run_scene(point_scene(spec, p, out_dir=d), out_dir=d, record=False)
        assert r.summary["converged"], p.name
        walls.append(r.summary["wall_s"])
    return {"total_s": time.perf_counter() - t, "run_wall_s": walls}


def engine(spec, out: str, workers: int) -> dict:
    from morphsim.sweep import make_pool, run_sweep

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
            "process_overhead_s": inside, "workers": sorted({r["worker"] for r in res.rows})}


def main():
    from morphsim.timing import cpu_name

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--edge", type=float, default=0.02)
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "sweep_benchmark"))
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "sweep_benchmark.md"))
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "sweep_benchmark.json"))
    ap.add_argument("--max-load", type=float, default=0.6)
    ap.add_argument("--wait", type=float, default=300)
    a = ap.parse_args()
    spec = spec_of(a.edge, a.runs)
    shutil.rmtree(a.out, ignore_errors=True)
    res = {"cpu": cpu_name(), "cores": os.cpu_count(), "edge": a.edge, "runs": a.runs, "workers": a.workers,
           "scene": "scenes/cone.yaml", "thickness": [p.params["material.thickness"] for p in spec.points]}
    for key, fn in (("sequential", lambda: sequential(spec, os.path.join(a.out, "sequential"))),
                    ("sweep_parallel", lambda: engine(spec, os.path.join(a.out, "parallel"), a.workers)),
                    ("sweep_one_worker", lambda: engine(spec, os.path.join(a.out, "one"), 1))):
        before = wait_quiet(a.max_load, a.wait)
        r = fn()
        r.update(load_before=before, load_after=os.getloadavg()[0])
        res[key] = r
        print(f"{key}: {r['total_s']:.1f} s (load {before:.2f} -> {r['load_after']:.2f})", flush=True)
    seq, par, one = res["sequential"], res["sweep_parallel"], res["sweep_one_worker"]
    res["speedup"] = seq["total_s"] / par["total_s"]
    res["overhead_per_run_s"] = (one["total_s"] - seq["total_s"] - one["cluster_start_s"] - one["cluster_close_s"]) / a.runs
    res["process_overhead_per_run_s"] = statistics.mean(one["process_overhead_s"])
    res["target"] = 1.8
    os.makedirs(os.path.dirname(a.json), exist_ok=True)
    with open(a.json, "w") as fh:
        json.dump(res, fh, indent=1)
    write_md(res, a.md)
    print(f"speed-up {res['speedup']:.2f} on {a.workers} workers; engine overhead {res['overhead_per_run_s']:.2f} s "
          f"a run ({res['process_overhead_per_run_s']:.2f} s inside the run's process); wrote {a.md}")


def write_md(r: dict, path: str):
    seq, par, one = r["sequential"], r["sweep_parallel"], r["sweep_one_worker"]
    mean_run = statistics.mean(seq["run_wall_s"])
    met = r["speedup"] >= r["target"]
    L = ["# Sweep engine benchmark", "",
         f"Generated by `python tools/sweep_benchmark.py --edge {r['edge']:g} --runs {r['runs']}` on {r['cpu']}, "
         f"{r['cores']} CPU cores (shared).  {r['runs']} runs of `{r['scene']}` at mesh.edge {r['edge']:g} "
         f"(thickness {r['thickness'][0]:g} .. {r['thickness'][-1]:g}), one thread each, no VTU or recording; "
         f"mean run {mean_run:.1f} s (its own `wall_s`: meshing, set-up, solve, outputs).", "",
         "| timing | wall (s) | load before -> after |", "|---|---|---|",
         f"| one after another in one process (`run_scene` loop) | {seq['total_s']:.1f} | "
         f"{seq['load_before']:.2f} -> {seq['load_after']:.2f} |",
         f"| `run_sweep`, LocalCluster of {r['workers']} workers (start {par['cluster_start_s']:.1f} s and shutdown "
         f"{par['cluster_close_s']:.1f} s included) | {par['total_s']:.1f} | {par['load_before']:.2f} -> "
         f"{par['load_after']:.2f} |",
         f"| `run_sweep`, LocalCluster of 1 worker | {one['total_s']:.1f} | {one['load_before']:.2f} -> "
         f"{one['load_after']:.2f} |", "",
         f"**Speed-up on {r['workers']} workers: {r['speedup']:.2f}** (target {r['target']:g}: "
         f"{'met' if met else 'NOT met'}).  **Engine overhead per run: {r['overhead_per_run_s']:.2f} s** "
         f"((1-worker sweep - loop - cluster start and shutdown) / runs), of which "
         f"{r['process_overhead_per_run_s']:.2f} s inside the run's own process (its `run_s` - `wall_s`: a fresh "
         "interpreter, imports, kernel load from the cache, the figures).", ""]
    if not met:
        L += [f"Why not: with {r['workers']} runs at once on {r['cores']} cores the runs themselves slow down "
              f"(mean `wall_s` {statistics.mean(par['run_wall_s']):.1f} s in parallel against {mean_run:.1f} s "
              "alone: shared memory bandwidth and caches, and the other processes on this shared machine), and "
              "the per-run overhead and the cluster start are paid on top.", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(L))


if __name__ == "__main__":
    main()
