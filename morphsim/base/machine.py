"""What the benchmark tools (``tools/``) share: the machine's name and a ``morphsim scene`` job timed in a
fresh process (Taichi's runtime is global to a process, and a user's run starts one); and the process's peak
memory, which every run's summary states.  No physics here."""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from typing import Optional, Sequence

__all__ = ["cpu_name", "scene_job", "peak_memory_gb", "release_free_heap"]


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``, else ``platform``)."""
    try:
        with open("/proc/cpuinfo") as fh:
            return next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def release_free_heap() -> None:
    """Hand the C heap's free pages back to the system (glibc's ``malloc_trim``; nothing elsewhere): arrays
    under glibc's mmap threshold (up to 32 MB once larger ones have been freed) come from the heap, and their
    pages stay resident after they are freed.  Called before the large factorisations, the run's peak."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):          # not glibc
        pass


def peak_memory_gb() -> Optional[float]:
    """This process's peak resident memory so far, in GB (1e9 bytes; ``getrusage``: kilobytes on Linux, bytes
    on macOS), or None where the platform does not say."""
    try:
        import resource
    except ImportError:                        # Windows
        return None
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 1e9 if sys.platform == "darwin" else rss * 1024 / 1e9


def scene_job(scene_path: str, out_dir: str, args: Sequence[str] = (), cwd: Optional[str] = None,
              timeout: Optional[float] = None) -> dict:
    """Run ``morphsim scene SCENE --out OUT --quiet ARGS`` in a fresh process; returns ``wall_s`` (the whole
    process: interpreter start, imports, meshing, kernel load, solve, outputs), ``rc``, the tail of
    ``stderr``, the run's ``summary`` (``{}`` when it wrote none) and ``timed_out``: the process was
    stopped (SIGINT, so that it writes what it reached, then killed) after ``timeout`` seconds."""
    import signal

    os.makedirs(out_dir, exist_ok=True)
    cmd = [sys.executable, "-m", "morphsim", "scene", scene_path, "--out", out_dir, "--quiet", *args]
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    timed_out = False
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        p.send_signal(signal.SIGINT)
        try:
            _, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
    wall = time.perf_counter() - t
    try:
        with open(os.path.join(out_dir, "summary.json"), encoding="utf-8") as fh:
            summary = json.load(fh)
    except (OSError, ValueError):
        summary = {}
    return {"wall_s": wall, "rc": p.returncode, "stderr": (err or "")[-2000:], "summary": summary,
            "timed_out": timed_out}
