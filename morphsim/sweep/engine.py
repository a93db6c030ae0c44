"""Parameter sweeps: ``morphsim sweep SWEEP.yaml [--out DIR] [--workers N] [--scheduler ADDRESS] [--resume]``.

The engine: expand the sweep file's grid (:mod:`morphsim.sweep.spec`), give every run its own folder
``OUT/runs/<key=value__...>/`` (``scene.yaml``: the run's whole scene, ``task.json``, ``params.json``,
``run.log``, then the run's ``summary.json`` / ``final.vtu`` / ``figures.json`` and ``result.json``, its
row), run each in its own process (:mod:`morphsim.sweep.launch`: forked from a template with the imports
done, or a fresh ``python -m morphsim.sweep.task``; the Taichi / Warp runtimes are global to a process,
and each run starts its own) and write one table, ``OUT/results.csv`` and ``OUT/results.parquet``, one row per run.

Where the runs go:

* default: a Dask ``LocalCluster`` on this machine, ``--workers`` processes (default: the CPU count) with
  one thread each -- each thread starts one run at a time;
* ``--scheduler tcp://host:8786``: the same tasks on an existing Dask cluster (``dask scheduler`` /
  ``dask worker``, or dask-jobqueue on SLURM); the workers need morphsim installed and ``OUT`` on a file
  system they share, at the same path;
* without Dask installed (``pip install "morphsim[sweep]"`` adds it): a pool of ``--workers`` threads in
  this process, each starting one run's process at a time (said on stderr; no remote cluster).

Rows: ``run`` (grid index), ``name`` (the folder), each parameter, each collected figure, ``status``
(``ok``: converged within the strain bar; ``not_converged``: ran but did not converge or ended over the bar;
``failed``: the scene rejected a value, the run crashed, timed out or its worker was lost too often),
``exit_code`` (the run's process, as ``morphsim scene``: 0 / 1 / 2; other: crashed), ``error`` (the
message), ``run_s`` (wall seconds of the run's process: interpreter start, imports, the run, the figures),
``attempts``, ``worker`` and ``out_dir``.  The table is rewritten as rows arrive and once more on the way
out, Ctrl-C included.

A run is *complete* when its ``summary.json`` and ``result.json`` are whole (both written atomically, the
row last) and its figures hold every collected name.  ``--resume`` keeps complete runs and runs the rest;
a worker lost mid-run is retried elsewhere by Dask (its scheduler's ``allowed-failures``), and a finished
run is never recomputed (its result is released once in the table, and a task finding its row complete
returns it).  Ctrl-C stops the runs in flight (a ``STOP`` file in ``OUT`` they watch) and keeps their
folders incomplete.

Exit status: 0 every run ok, 1 some run not ok, 2 a bad sweep file (before any run), 130 interrupted.
"""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import uuid
from typing import Callable, Iterable, List, Optional
from morphsim.sweep.table import flat_row, write_table
from morphsim.sweep.table import ROW_TAIL

__all__ = ["run_sweep", "execute", "is_complete", "SweepResult", "add_arguments", "main", "STATUS"]

#: row statuses
STATUS = ("ok", "not_converged", "failed")
#: the runs' folder under the sweep's output folder; the file that stops the runs in flight
RUNS, STOP = "runs", "STOP"
#: seconds between two rewrites of the table while rows arrive; between two plain progress lines
TABLE_EVERY, LINE_EVERY = 2.0, 10.0
#: how long an interrupted sweep waits for its runs in flight to stop (s)
STOP_WAIT = 15.0
#: Dask retries of a task that raised (a worker lost mid-run is rescheduled by the scheduler on its own)
RETRIES = 2


# ----------------------------------------------------------------------------------------------
# one run (executed on a worker: a Dask worker thread, or a thread of the local pool)
# ----------------------------------------------------------------------------------------------
def _read_json(path: str):
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def _write_json(path: str, obj):
    from morphsim.base.files import write_json

    write_json(path, obj, default=str)


def is_complete(run_dir: str, collect: Iterable[str] = ()) -> Optional[dict]:
    """The stored row of a complete run (``summary.json`` and ``result.json`` whole, every name of
    ``collect`` among its figures), else None."""
    row = _read_json(os.path.join(run_dir, "result.json"))
    if not isinstance(row, dict) or _read_json(os.path.join(run_dir, "summary.json")) is None:
        return None
    if any(name not in row.get("figures", {}) for name in collect):
        return None
    return row


def _tail(path: str, n: int = 6) -> List[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            return [l.rstrip() for l in fh.readlines()[-n:]]
    except OSError:
        return []


def _error_text(rc: int, summary: Optional[dict], log_path: str) -> str:
    lines = _tail(log_path, 40)
    errs = [l.split("morphsim: error:", 1)[1].strip() for l in lines if "morphsim: error:" in l]
    if rc == 1 and summary:
        what = "not converged" if not summary.get("converged") else "strain over the bar"
        return f"{what} ({summary.get('reason')}): {summary.get('message') or ''}".strip()
    if rc == 2 and errs:
        return errs[-1]
    tail = " | ".join(l for l in lines[-3:] if l)
    return f"the run's process ended with exit status {rc}" + (f": {tail}" if tail else "")


def execute(task: dict) -> dict:
    """Run one sweep point (``task``: from :func:`_task`) in a process of its own
    (:func:`morphsim.sweep.launch.launch`) and return its row (also written to ``result.json``).  Returns the stored row instead when the
    run is already complete from this sweep (a recomputation Dask asked for) or from an earlier one with
    ``resume``.  A ``STOP`` file in the sweep's folder stops the process; the row is then ``interrupted``
    and nothing is written."""
    d = task["run_dir"]
    if os.path.exists(task["stop_file"]):        # the sweep was interrupted before this run started
        return {"run": task["index"], "name": task["name"], "params": task["params"], "status": "interrupted"}
    old = is_complete(d, task["collect"])
    if old is not None and (task["resume"] or old.get("token") == task["token"]):
        return dict(old, reused=True)
    for f in ("result.json", "summary.json", "figures.json"):
        try:
            os.remove(os.path.join(d, f))
        except FileNotFoundError:
            pass
    att = _read_json(os.path.join(d, "attempt.json")) or {}
    attempts = int(att.get("attempts", 0)) + 1 if att.get("token") == task["token"] else 1
    worker = f"{socket.gethostname()}:{os.getpid()}"
    _write_json(os.path.join(d, "attempt.json"), {"attempts": attempts, "token": task["token"], "worker": worker,
                                                  "pid": os.getpid(), "started": time.time()})
    from morphsim.sweep.launch import launch

    log_path = os.path.join(d, "run.log")
    t = time.perf_counter()
    p = launch(d, log_path)
    stopped = None
    while p.poll() is None:
        try:
            p.wait(timeout=0.25)
        except subprocess.TimeoutExpired:
            pass
        if os.path.exists(task["stop_file"]):
            stopped = "interrupted"
        elif task["timeout_s"] is not None and time.perf_counter() - t > task["timeout_s"]:
            stopped = "timeout"
        if stopped and p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    run_s = time.perf_counter() - t
    rc = p.returncode
    row = {"run": task["index"], "name": task["name"], "params": task["params"], "exit_code": rc,
           "run_s": run_s, "attempts": attempts, "worker": worker, "out_dir": d, "token": task["token"]}
    if stopped == "interrupted" or (rc != 0 and os.path.exists(task["stop_file"])):
        return dict(row, status="interrupted", error="interrupted", figures={})
    summary = _read_json(os.path.join(d, "summary.json"))
    figures = _read_json(os.path.join(d, "figures.json")) or {}
    if stopped == "timeout":
        row.update(status="failed", error=f"stopped after timeout_s = {task['timeout_s']:g} s")
    elif rc == 0:
        row.update(status="ok", error="")
    elif rc == 1 and summary is not None:
        row.update(status="not_converged", error=_error_text(rc, summary, log_path))
    else:
        row.update(status="failed", error=_error_text(rc, summary, log_path))
    row["figures"] = figures
    if row["status"] != "failed" or summary is not None:
        if summary is None:                       # a complete run has its summary (and its row)
            row.update(status="failed", error="the run wrote no summary.json")
        _write_json(os.path.join(d, "result.json"), row)
    return row












# ----------------------------------------------------------------------------------------------
# progress
# ----------------------------------------------------------------------------------------------
def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    """done / failed / running counts and an ETA on stderr: a live bar when it is a terminal, else a
    plain line per finished run and every :data:`LINE_EVERY` seconds."""

    def __init__(self, total: int, slots: Callable[[], int], stream=None, name: str = "sweep"):
        self.total, self.slots, self.name = total, slots, name
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.done = self.failed = self.computed = 0
        self.t0 = time.perf_counter()
        self._last = 0.0

    def running(self) -> int:
        return max(0, min(self.total - self.done, self.slots()))

    def text(self) -> str:
        el = time.perf_counter() - self.t0
        left = self.total - self.done
        eta = "?" if self.computed == 0 else _hms(el / self.computed * left)
        return (f"{self.done}/{self.total} done ({self.failed} failed), {self.running()} running, "
                f"{_hms(el)} elapsed, ETA {eta if left else '0:00'}")

    def finished(self, row: dict, reused: bool = False, timed: bool = True):
        """Count a finished row (``reused``: kept from an earlier sweep; ``timed``: it ran now, so it counts
        for the ETA)."""
        self.done += 1
        self.failed += row["status"] != "ok"
        self.computed += timed and not reused
        msg = (f"[{self.done}/{self.total}] {row['name']}: {row['status']}" + (" (kept)" if reused else
               f" ({row.get('run_s') or 0:.1f} s)") + (f" -- {row['error']}" if row.get("error") else ""))
        if self.tty:
            if row["status"] != "ok":
                print("\r\033[K" + msg, file=self.stream, flush=True)
            self.draw(force=True)
        else:
            print(msg + f"  [{self.text()}]", file=self.stream, flush=True)
            self._last = time.perf_counter()

    def draw(self, force: bool = False):
        now = time.perf_counter()
        if self.tty:
            width = 24
            fill = int(width * self.done / max(self.total, 1))
            print(f"\r\033[K{self.name} [{'#' * fill}{'-' * (width - fill)}] {self.text()}", end="",
                  file=self.stream, flush=True)
        elif force or now - self._last >= LINE_EVERY:
            print(f"{self.name}: {self.text()}", file=self.stream, flush=True)
            self._last = now

    def close(self):
        if self.tty:
            print(file=self.stream, flush=True)


# ----------------------------------------------------------------------------------------------
# where the runs go
# ----------------------------------------------------------------------------------------------
class _DaskPool:
    """Tasks on a Dask cluster: a ``LocalCluster`` of ``workers`` processes (one thread each), or the
    scheduler at ``address``."""

    def __init__(self, workers: int, address: Optional[str], log):
        import logging

        from distributed import Client, LocalCluster

        self.cluster = None
        if address:
            self.client = Client(address, timeout="30s")
            log(f"Dask scheduler {address}: {len(self.client.nthreads())} workers, "
                f"{sum(self.client.nthreads().values())} threads")
        else:
            import dask

            # non-daemonic workers may fork the runs from a template with the imports done (sweep_launch)
            with dask.config.set({"distributed.worker.daemon": False}):
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            log(f"local Dask cluster: {workers} worker processes, one thread each")
        self.futures = {}

    def slots(self) -> int:
        try:
            return sum(self.client.nthreads().values())
        except Exception:                         # the scheduler is going away
            return 0

    def submit(self, tasks: List[dict]):
        for t in tasks:
            f = self.client.submit(execute, t, key=f"morphsim-run-{t['token'][:8]}-{t['index']}", retries=RETRIES,
                                   pure=False)
            self.futures[f] = t

    def results(self, timeout: float = 0.5):
        """Yield ``(task, row)`` as runs finish; a task that failed on the cluster (its worker lost too often,
        or an exception) gives a failed row.  ``None`` now and then (so the caller can draw progress)."""
        from distributed import as_completed

        ac = as_completed(list(self.futures))
        while self.futures:
            got = False
            for f in ac.next_batch(block=False) if ac.has_ready() else []:
                got = True
                t = self.futures.pop(f)
                try:
                    row = f.result()
                except Exception as exc:          # KilledWorker, or an error of execute itself
                    row = _lost_row(t, exc)
                f.release()                       # in the table now: never recomputed when a worker is lost
                yield t, row
            if not got:
                time.sleep(0.2 if timeout else 0)
                yield None

    def close(self):
        for f in list(self.futures):
            f.cancel()
        try:
            self.client.close(timeout=10)
        finally:
            if self.cluster is not None:
                self.cluster.close(timeout=10)


class _ThreadPool:
    """Without Dask: ``workers`` threads of this process, each starting one run's process at a time."""

    def __init__(self, workers: int, log):
        from concurrent.futures import ThreadPoolExecutor

        self.n = workers
        self.pool = ThreadPoolExecutor(max_workers=workers)
        self.futures = {}
        log(f"Dask is not installed: {workers} runs at a time from this process (pip install 'morphsim[sweep]' "
            "for Dask, and --scheduler for a cluster)")

    def slots(self) -> int:
        return self.n

    def submit(self, tasks: List[dict]):
        for t in tasks:
            self.futures[self.pool.submit(execute, t)] = t

    def results(self, timeout: float = 0.5):
        from concurrent.futures import FIRST_COMPLETED, wait

        while self.futures:
            done, _ = wait(list(self.futures), timeout=timeout, return_when=FIRST_COMPLETED)
            if not done:
                yield None
            for f in done:
                t = self.futures.pop(f)
                try:
                    row = f.result()
                except Exception as exc:
                    row = _lost_row(t, exc)
                yield t, row

    def close(self):
        for f in self.futures:
            f.cancel()
        self.pool.shutdown(wait=False, cancel_futures=True)


def _lost_row(t: dict, exc: Exception) -> dict:
    name = type(exc).__name__
    msg = (f"its worker was lost while running it, too many times ({exc})" if name == "KilledWorker"
           else f"{name}: {exc}")
    return {"run": t["index"], "name": t["name"], "params": t["params"], "status": "failed", "exit_code": None,
            "error": msg, "run_s": None, "attempts": None, "worker": None, "out_dir": t["run_dir"], "figures": {}}


def make_pool(workers: int, scheduler: Optional[str], log):
    """A Dask pool when Dask is installed (local cluster, or ``scheduler``), else the thread pool."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        if scheduler:
            from morphsim.base.errors import SweepError

            raise SweepError(f"--scheduler = {scheduler!r}: Dask is not installed; allowed: pip install "
                             "'morphsim[sweep]', or leave --scheduler out to run on this machine")
        return _ThreadPool(workers, log)
    return _DaskPool(workers, scheduler, log)


# ----------------------------------------------------------------------------------------------
# the sweep
# ----------------------------------------------------------------------------------------------
class SweepResult:
    """What :func:`run_sweep` did: the rows (table form, by run), how many runs it computed (the others
    were complete already or rejected before running), and whether it was interrupted."""

    def __init__(self, rows, columns, computed, kept, interrupted, out):
        self.rows, self.columns, self.computed, self.kept = rows, columns, computed, kept
        self.interrupted, self.out = interrupted, out

    @property
    def ok(self) -> bool:
        return not self.interrupted and all(r["status"] == "ok" for r in self.rows)


def _task(spec, point, run_dir, token, resume, stop_file) -> dict:
    return {"index": point.index, "name": point.name, "params": point.params, "run_dir": run_dir,
            "collect": spec.collect, "timeout_s": spec.timeout_s, "token": token, "resume": resume,
            "stop_file": stop_file}


def _rejected_row(point, run_dir, message) -> dict:
    return {"run": point.index, "name": point.name, "params": point.params, "status": "failed", "exit_code": 2,
            "error": message, "run_s": 0.0, "attempts": 0, "worker": None, "out_dir": run_dir, "figures": {}}


def prepare(spec, out: str, resume: bool, token: str, log):
    """Write each run's folder (``scene.yaml``, ``task.json``, ``params.json``); returns ``(tasks to run,
    rows already known)``: complete runs (with ``resume``) and runs whose scene rejects a value."""
    import yaml

    from morphsim.base.errors import SceneError
    from morphsim.sweep.spec import point_scene

    runs = os.path.join(out, RUNS)
    os.makedirs(runs, exist_ok=True)
    stop = os.path.join(out, STOP)
    tasks, known = [], []
    for pt in spec.points:
        d = os.path.join(runs, pt.name)
        if resume:
            old = is_complete(d, spec.collect)
            if old is not None:
                known.append(dict(old, reused=True))
                continue
        os.makedirs(d, exist_ok=True)
        _write_json(os.path.join(d, "params.json"), pt.params)
        try:
            scene = point_scene(spec, pt, out_dir=d)
        except SceneError as exc:
            known.append(_rejected_row(pt, d, str(exc)))
            continue
        with open(os.path.join(d, "scene.yaml"), "w", encoding="utf-8") as fh:
            fh.write(f"# run {pt.index} of sweep {spec.name!r}: {pt.name}\n")
            yaml.safe_dump(scene.raw, fh, sort_keys=False)
        _write_json(os.path.join(d, "task.json"), {"collect": spec.collect, "runner": spec.runner})
        tasks.append(_task(spec, pt, d, token, resume, stop))
    return tasks, known


def _meta(spec, out: str) -> dict:
    from morphsim.sweep.figures import FIGURES

    base = spec.base if isinstance(spec.base, str) else "<inline>"
    return {"name": spec.name, "description": spec.description, "file": spec.path, "base": base,
            "keys": spec.keys, "axes": [list(ax[0]) for ax in spec.axes], "collect": spec.collect, "fixed": spec.fixed, "runs": spec.n_runs,
            "figures": {k: FIGURES.get(k, "summary.json: " + k) for k in spec.collect}}


def run_sweep(spec, out: str, workers: Optional[int] = None, scheduler: Optional[str] = None,
              resume: bool = False, log: Callable[[str], None] = lambda m: None, progress_stream=None,
              pool=None) -> SweepResult:
    """Run every point of ``spec`` (:class:`morphsim.sweep.spec.SweepSpec`) into ``out``; see the module's
    docstring.  ``pool``: an object like :func:`make_pool`'s (tests, tools); else one is made and closed.
    A ``KeyboardInterrupt`` stops the runs in flight, writes the table and returns ``interrupted``."""
    out = os.path.abspath(out)
    os.makedirs(out, exist_ok=True)
    token = uuid.uuid4().hex
    stop_file = os.path.join(out, STOP)
    if os.path.exists(stop_file):
        os.remove(stop_file)
    _write_json(os.path.join(out, "sweep.json"), _meta(spec, out))
    columns = ["run", "name", *spec.keys, *spec.collect, *ROW_TAIL]
    tasks, known = prepare(spec, out, resume, token, log)
    rows = {r["run"]: flat_row(r, spec.keys, spec.collect) for r in known}
    kept = sum(1 for r in known if r.get("reused"))
    log(f"sweep {spec.name!r}: {spec.n_runs} runs" + (f", {kept} complete already" if resume else "")
        + (f", {len(known) - kept} rejected by the scene" if len(known) > kept else "")
        + f"; running {len(tasks)}; outputs in {out}")
    prog = Progress(spec.n_runs, lambda: 0, progress_stream, spec.name)
    for r in known:
        prog.finished(r, reused=bool(r.get("reused")), timed=False)
    write_table(list(rows.values()), columns, out)
    computed, interrupted, own = 0, False, pool is None
    if tasks:
        pool = pool or make_pool(workers or os.cpu_count() or 1, scheduler, log)
        prog.slots = pool.slots
        last = time.perf_counter()
        try:
            pool.submit(tasks)
            for got in pool.results():
                if got is None:
                    prog.draw()
                    continue
                t, row = got
                if row["status"] == "interrupted":
                    continue
                rows[t["index"]] = flat_row(row, spec.keys, spec.collect)
                computed += not row.get("reused")
                prog.finished(row, reused=bool(row.get("reused")))
                if time.perf_counter() - last > TABLE_EVERY:
                    write_table(list(rows.values()), columns, out)
                    last = time.perf_counter()
        except KeyboardInterrupt:
            interrupted = True
            _stop(pool, stop_file, log)
        finally:
            # rows a run wrote that did not reach this process yet (Ctrl-C, a cluster going away)
            for t in tasks:
                old = None if t["index"] in rows else is_complete(t["run_dir"], spec.collect)
                if old is not None and old.get("token") == token:
                    rows[t["index"]] = flat_row(old, spec.keys, spec.collect)
                    computed += 1
            write_table(list(rows.values()), columns, out)
            prog.close()
            if own:
                try:
                    pool.close()
                except Exception:             # a cluster going away on Ctrl-C
                    pass
    else:
        prog.close()
    done = sorted(rows.values(), key=lambda r: r["run"])
    log(f"wrote {os.path.join(out, 'results.csv')} and results.parquet: {len(done)} of {spec.n_runs} rows, "
        + ", ".join(f"{sum(r['status'] == s for r in done)} {s}" for s in STATUS)
        + (" (interrupted: --resume runs the rest)" if interrupted else ""))
    return SweepResult(done, columns, computed, kept, interrupted, out)


def _stop(pool, stop_file: str, log):
    """Ctrl-C: tell the runs in flight to stop (the STOP file) and wait a little for them to do so."""
    with open(stop_file, "w") as fh:
        fh.write("stopped by the user\n")
    log(f"interrupted: stopping the runs in flight (up to {STOP_WAIT:.0f} s)")
    t = time.perf_counter()
    try:
        for got in pool.results():
            if time.perf_counter() - t > STOP_WAIT:
                break
    except KeyboardInterrupt:
        pass


# ----------------------------------------------------------------------------------------------
# command line
# ----------------------------------------------------------------------------------------------
def add_arguments(ap):
    """The options of ``morphsim sweep``."""
    ap.add_argument("args", nargs="+", metavar="SWEEP.yaml | report DIR",
                    help="a sweep file to run, or 'report DIR' to draw the figures of a sweep's results")
    ap.add_argument("--out", help="output folder (default: out/sweeps/<sweep name>)")
    ap.add_argument("--workers", type=int, help="local worker processes, one run at a time each (default: CPU count)")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    ap.add_argument("--resume", action="store_true", help="keep complete runs of an earlier sweep into --out")


def main(args) -> int:
    """``morphsim sweep`` for parsed :func:`add_arguments` options.  Bad input raises
    :class:`~morphsim.base.errors.SweepError` (the command line: ``morphsim: error: ...``, exit status 2);
    0 every run ok, 1 some failed, 130 interrupted."""
    from morphsim.base.errors import SweepError
    from morphsim.io.examples import resolve
    from morphsim.sweep.spec import load_sweep

    def log(msg):
        print(f"morphsim: {msg}", file=sys.stderr, flush=True)

    if args.args[0] == "report" and len(args.args) == 2:
        from morphsim.sweep.report import report

        print(report(args.args[1], log=log))
        return 0
    if len(args.args) != 1:
        raise SweepError(f"sweep {' '.join(args.args)!r}: expected one sweep file, or report DIR")
    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers = {args.workers}: must be >= 1")
    spec = load_sweep(resolve(args.args[0], "sweep file", SweepError))
    out = args.out or os.path.join("out", "sweeps", spec.name)
    if args.scheduler and args.workers:
        log("--workers is for the local cluster; the scheduler's workers run the sweep")
    res = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume, log=log)
    if res.interrupted:
        return 130
    return 0 if res.ok else 1
