"""Silence a C library's writes to the process's stdout and stderr (file descriptors 1 and 2)."""
import contextlib
import os
import sys

__all__ = ["quiet_fds"]


@contextlib.contextmanager
def quiet_fds():
    """Silence the C library's writes to file descriptors 1 and 2 for the duration."""
    fds = []
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
            fds.append(stream.fileno())
        except (AttributeError, ValueError, OSError):
            pass
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as null:
            for fd in fds:
                os.dup2(null.fileno(), fd)
            yield
    finally:
        for fd, sv in zip(fds, saved):
            os.dup2(sv, fd)
            os.close(sv)


def init_warp():
    """Initialise Warp without its greeting, module-load lines and CUDA-driver notice (the CPU kernels need
    no driver); returns the ``warp`` module."""
    import warp as wp

    wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)
    wp.config.quiet = True
    with quiet_fds():
        wp.init()
    return wp
