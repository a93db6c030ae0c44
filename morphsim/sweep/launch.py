"""How a sweep's run gets its own process: forked from a per-worker template process that has the heavy
Python modules imported already (numpy, scipy, meshio, the mesher, warp, morphsim), or, where that is not
available (not Linux; a daemonic worker process -- ``dask worker`` with its nanny, unless
``DASK_DISTRIBUTED__WORKER__DAEMON=False``), a fresh ``python -m morphsim.sweep.task`` process.

Either way each run is its own OS process with its own Taichi / Warp runtime: the template imports modules
but never initialises a kernel runtime (no ``warp.init``, no ``ti.init``), so every forked run starts one of
its own.  The template is Python's ``multiprocessing`` forkserver (Linux): it saves each run the imports
(about 0.6 s on a 2-core Xeon) that a fresh interpreter pays.  ``MORPHSIM_SWEEP_LAUNCH=subprocess`` in the
worker's environment forces fresh interpreters.

A run's process starts a new session (a terminal's Ctrl-C goes to the sweep, which stops its runs itself),
writes stdout and stderr to the run's log, and ends itself once the process that started it (the worker,
or the template the worker owns) is gone.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from typing import Dict, Optional

__all__ = ["launch", "PRELOAD", "BLAS_ENV"]

#: modules the template imports (an ImportError is skipped); no kernel runtime is initialised
PRELOAD = ["numpy", "scipy.sparse", "scipy.sparse.linalg", "scipy.spatial", "yaml", "meshio", "triangle", "cvxopt",
           "warp", "morphsim.scene.parse", "morphsim.pipeline.assemble", "morphsim.pipeline.run", "morphsim.io.output", "morphsim.solvers.relax",
           "morphsim.solvers.newton", "morphsim.pipeline.coarse", "morphsim.validation.check_scenes", "morphsim.validation.references",
           "morphsim.sweep.task"]
#: one BLAS thread per run unless the environment says otherwise (read when numpy loads: set before the template)
BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

_lock = threading.Lock()
_ctx = None


def _forkserver():
    """The forkserver context, started once per worker process with :data:`PRELOAD`; None where forking is
    not available or ``MORPHSIM_SWEEP_LAUNCH=subprocess``."""
    global _ctx
    import multiprocessing as mp

    if (os.environ.get("MORPHSIM_SWEEP_LAUNCH", "forkserver") != "forkserver" or sys.platform != "linux"
            or mp.current_process().daemon):       # a daemonic process (a Dask nanny's worker) has no children
        return None
    with _lock:
        if _ctx is None:
            for k, v in BLAS_ENV.items():
                os.environ.setdefault(k, v)
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _ctx = ctx
    return _ctx


def _forked_main(run_dir: str, log_path: str):
    """The forked run: its own session, its output to the log, then :func:`morphsim.sweep.task.main`."""
    os.setsid()
    fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)
    from morphsim.sweep.task import main

    code = main([run_dir, "--parent", str(os.getppid())])
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


class _Forked:
    def __init__(self, proc):
        self.proc = proc
        self.pid = proc.pid

    def poll(self) -> Optional[int]:
        return None if self.proc.is_alive() else self.proc.exitcode

    def wait(self, timeout: Optional[float] = None) -> Optional[int]:
        self.proc.join(timeout)
        if self.proc.is_alive():
            raise subprocess.TimeoutExpired("sweep run", timeout)
        return self.proc.exitcode

    def terminate(self):
        self.proc.terminate()

    def kill(self):
        self.proc.kill()

    @property
    def returncode(self) -> Optional[int]:
        return self.proc.exitcode


class _Fresh:
    def __init__(self, run_dir: str, log_path: str, env: Dict[str, str]):
        self._log = open(log_path, "w", encoding="utf-8")
        self.proc = subprocess.Popen([sys.executable, "-m", "morphsim.sweep.task", run_dir, "--parent",
                                      str(os.getpid())], stdout=self._log, stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)
        self.pid = self.proc.pid

    def poll(self):
        rc = self.proc.poll()
        if rc is not None:
            self._log.close()
        return rc

    def wait(self, timeout=None):
        rc = self.proc.wait(timeout)
        self._log.close()
        return rc

    def terminate(self):
        self.proc.terminate()

    def kill(self):
        self.proc.kill()

    @property
    def returncode(self):
        return self.proc.returncode


def launch(run_dir: str, log_path: str):
    """Start the run in ``run_dir`` in its own process; returns a handle with ``poll()``, ``wait(timeout)``,
    ``terminate()``, ``kill()``, ``returncode`` (as ``morphsim scene``'s exit status; negative: a signal)
    and ``pid``."""
    ctx = _forkserver()
    if ctx is not None:
        p = ctx.Process(target=_forked_main, args=(run_dir, log_path), daemon=True)
        p.start()
        return _Forked(p)
    env = dict(os.environ)
    for k, v in BLAS_ENV.items():
        env.setdefault(k, v)
    return _Fresh(run_dir, log_path, env)
