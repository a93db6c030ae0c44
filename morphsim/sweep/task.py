"""One run of a sweep, in its own process: ``python -m morphsim.sweep.task RUN_DIR [--parent PID]``.

Reads ``RUN_DIR/scene.yaml`` (the run's whole scene) and ``RUN_DIR/task.json`` (``collect``: the figure
names; ``runner``: None for :func:`morphsim.pipeline.run.run_scene`, else ``"file.py:function"`` /
``"module:function"`` called as ``function(scene, out_dir)`` and returning the summary dict or a
:class:`morphsim.pipeline.run.RunResult`), runs the scene and writes ``summary.json`` (the run's) and
``figures.json`` (the collected figures), both atomically.  Exit status as ``morphsim scene``: 0 converged
within the strain bar, 1 ran but not converged or over the bar, 2 the scene was rejected, 4 an unexpected
error (its traceback in the run's log).

The Taichi / Warp runtimes are global to a process, so each run gets a fresh one.  With ``--parent PID``
the process ends itself (exit 3) once that process is gone (a Dask worker lost mid-run): a retry on
another worker then starts the run again from scratch, and no orphan keeps writing into the folder.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time

__all__ = ["main", "load_runner"]

#: exit status when the parent process (the worker that started the run) is gone; after an unexpected error
ORPHANED, CRASHED = 3, 4


def _watch_parent(pid: int, every: float = 0.5):
    def loop():
        while True:
            time.sleep(every)
            if os.getppid() != pid:
                os._exit(ORPHANED)

    threading.Thread(target=loop, daemon=True, name="parent-watch").start()


def load_runner(spec: str):
    """The function ``spec`` names: ``path/to/file.py:function`` or ``package.module:function``."""
    import importlib
    import importlib.util

    target, _, fn = spec.rpartition(":")
    if target.endswith(".py"):
        name = "_sweep_runner_" + os.path.splitext(os.path.basename(target))[0]
        s = importlib.util.spec_from_file_location(name, target)
        mod = importlib.util.module_from_spec(s)
        sys.modules[name] = mod
        s.loader.exec_module(mod)
    else:
        mod = importlib.import_module(target)
    return getattr(mod, fn)


def _write_json(path: str, obj):
    from morphsim.validation.check_scenes import record_json
    from morphsim.base.files import write_json

    write_json(path, record_json(obj))


def run(run_dir: str) -> int:
    """Run the sweep point in ``run_dir``; returns the exit status."""
    from morphsim.io.output import write_summary
    from morphsim.base.errors import SceneError
    from morphsim.scene.parse import load_scene
    from morphsim.sweep.figures import analysis_figures, needs_analysis, needs_crease, summary_figures

    with open(os.path.join(run_dir, "task.json"), encoding="utf-8") as fh:
        task = json.load(fh)
    collect = task["collect"]

    def log(msg):
        print(f"morphsim: {msg}", file=sys.stderr, flush=True)

    try:
        scene = load_scene(os.path.join(run_dir, "scene.yaml"))
        if task.get("runner"):
            got = load_runner(task["runner"])(scene, run_dir)
        else:
            from morphsim.pipeline.run import run_scene

            got = run_scene(scene, out_dir=run_dir, log=log)
    except SceneError as exc:
        print(f"morphsim: error: {exc}", file=sys.stderr, flush=True)
        return 2
    summary = got if isinstance(got, dict) else got.summary
    if isinstance(got, dict) and not os.path.isfile(os.path.join(run_dir, "summary.json")):
        write_summary(os.path.join(run_dir, "summary.json"), summary)
    figures = summary_figures(collect, summary)
    if needs_analysis(collect) and not isinstance(got, dict):
        from morphsim.validation.check_scenes import analyse, record_json

        try:
            rec = record_json(analyse(got.assembly, got.x, summary, crease=needs_crease(collect)))
        except ValueError as exc:           # a state that cannot be evaluated (crumpled): no figures
            log(f"analysis failed: {exc}")
            rec = None
        figures.update(analysis_figures(collect, rec))
    _write_json(os.path.join(run_dir, "figures.json"), figures)
    return 0 if summary.get("converged") and summary.get("strain_ok", True) else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m morphsim.sweep.task", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--parent", type=int, help="end when this process (the worker) is gone")
    a = ap.parse_args(argv)
    if a.parent:
        _watch_parent(a.parent)
    try:
        return run(a.run_dir)
    except Exception:                       # a bug, not a scene: its own exit status (a failed row)
        import traceback

        traceback.print_exc()
        return CRASHED


if __name__ == "__main__":
    sys.exit(main())
