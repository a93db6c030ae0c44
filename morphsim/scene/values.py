"""Checks of the values a scene or sweep file holds, each raising :class:`SceneError` as
``path = value: allowed``."""
from __future__ import annotations
import math
from morphsim.base.errors import SceneError


# ----------------------------------------------------------------------------------------------
# validation helpers
# ----------------------------------------------------------------------------------------------
def fail(path: str, value, allowed: str):
    raise SceneError(f"{path} = {value!r}: {allowed}")


def as_mapping(v, path):
    if not isinstance(v, dict):
        fail(path, v, "expected a mapping (key: value)")
    return v


def check_keys(d, path, allowed, required=()):
    for k in d:
        if k not in allowed:
            raise SceneError(f"{path}.{k}: unknown key; allowed keys: {', '.join(allowed)}")
    for k in required:
        if k not in d:
            raise SceneError(f"{path}.{k}: missing (required); allowed keys: {', '.join(allowed)}")


def as_number(v, path, lo=None, hi=None, lo_open=False, integer=False, allow_none=False):
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        fail(path, v, "expected an integer" if integer else "expected a number")
    if integer and not float(v).is_integer():
        fail(path, v, "expected an integer")
    x = int(v) if integer else float(v)
    if not math.isfinite(x):
        fail(path, v, "expected a finite number")
    if lo is not None and (x <= lo if lo_open else x < lo):
        fail(path, v, f"must be {'>' if lo_open else '>='} {lo}" + (f" and <= {hi}" if hi is not None else ""))
    if hi is not None and x > hi:
        fail(path, v, f"must be <= {hi}")
    return x


def as_point(v, path):
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        fail(path, v, "expected a point [x, y]")
    return (as_number(v[0], path + "[0]"), as_number(v[1], path + "[1]"))


def as_choice(v, path, choices):
    if v not in choices:
        fail(path, v, f"allowed: {', '.join(map(str, choices))}")
    return v


def as_bool(v, path):
    if not isinstance(v, bool):
        fail(path, v, "expected true or false")
    return v
