"""Argument checks shared by every layer: arrays of points, positive numbers.  Imports nothing of morphsim."""
from __future__ import annotations
import math
import numpy as np


# ----------------------------------------------------------------------------------------------
# input helpers
# ----------------------------------------------------------------------------------------------
def as_points(points, name: str = "points") -> np.ndarray:
    """Return ``points`` as a float64 ``(N, 2)`` array; a single point ``(2,)`` becomes ``(1, 2)``."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 1:
        p = p.reshape(1, -1)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name}: expected an (N, 2) array of reference points, got shape {np.shape(points)}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: contains NaN or Inf; allowed: finite coordinates")
    return p


def check_positive(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected a positive number") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
    return v


def check_array(x, name, shape_tail, dtype=np.float64):
    """``x`` as an array of shape ``(N, *shape_tail)`` (None: any size), finite when float; else ValueError
    naming ``name``."""
    a = np.asarray(x, dtype=dtype)
    if a.ndim != 1 + len(shape_tail) or any(s is not None and a.shape[1 + i] != s
                                             for i, s in enumerate(shape_tail)):
        want = "(N, " + ", ".join("*" if s is None else str(s) for s in shape_tail) + ")"
        raise ValueError(f"{name}: expected an array of shape {want}, got shape {np.shape(x)}")
    if dtype == np.float64 and not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or Inf; allowed: finite values")
    return a
