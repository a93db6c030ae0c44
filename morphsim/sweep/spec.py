"""Sweep files: their schema, defaults (the one place they live) and validation, and the grid of runs.

A sweep file is a YAML mapping::

    name: cone_lambda                 # optional; default: the file's stem
    base: ../cone.yaml                # a scene file (relative to this file) or an inline scene mapping
    set:                              # optional: the same scene keys for every run
      mesh.edge: 0.1
    vary:                             # scene keys by their dotted path (as Scene.with_overrides takes them)
      material.lambda_par: [0.8, 0.9]                  # a list
      material.thickness: {linspace: [0.005, 0.02, 4]} # start, stop (both included), count
      mesh.edge: {logspace: [0.05, 0.1, 3]}            # geometric: the end VALUES (> 0), not exponents
      zip:                                             # groups whose lists vary together
        - {patterns.A.alpha: [1.0, 1.2], patterns.B.alpha: [-1.0, -1.2]}
    collect: [strain_p95, steps, cone_angle_deg, summary.phases.newton.iterations]
    timeout_s: 600                    # optional: a run taking longer is stopped and is a failed row

The runs are the grid (Cartesian product) of the axes in file order -- each plain key is an axis, each
``zip`` group one axis -- the last axis changing fastest.  ``vary: {base: [a.yaml, b.yaml]}`` varies the
scene file itself (the other keys then apply to each).

Errors: anything wrong with the sweep file itself -- its keys, the syntax of a list / linspace / logspace /
zip group, a ``collect`` name, an unknown scene key in ``set`` or ``vary`` (a key the scene does not have,
whatever its value) -- raises :class:`SweepError` with a message ``path = value: allowed`` naming the key
as the file wrote it (``vary.material.lambda_pr: unknown scene key; allowed keys: ...``): the command
exits 2 before any run.  A *value* the scene rejects for one combination (a negative thickness, an edge
too large for the domain) is not an error of the file: that combination becomes a failed row with the
scene's message, and the others run.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple
from morphsim.base.errors import SweepError
from morphsim.base.files import read_yaml

__all__ = ["SweepSpec", "Point", "load_sweep", "parse_sweep", "SWEEP_DEFAULTS", "DEFAULT_COLLECT", "run_name",
           "scene_key_error", "SWEEP_KEYS", "SPACES"]

#: what every run of a sweep gets unless the sweep's ``set`` / ``vary`` says otherwise: no Rerun recording
#: (it costs time and disk per run); one CPU thread per run (``solver.threads``; each worker slot is one core)
SWEEP_DEFAULTS: Dict[str, Any] = {"output.record": False, "solver.threads": 1}
#: the figures collected when the sweep has no ``collect``
DEFAULT_COLLECT = ("converged", "steps", "wall_s", "strain_rms", "strain_p95", "stretch_energy", "bend_energy")
#: run-folder names longer than this get a short hash instead of their tail
MAX_NAME = 120

_TOP = ("name", "description", "base", "set", "vary", "collect", "timeout_s", "runner")
_SPACES = ("linspace", "logspace")
#: the sweep file's keys and the spaced-value forms by their public names (the JSON Schema reads them:
#: morphsim/sweep/schema.py)
SWEEP_KEYS = _TOP
SPACES = _SPACES




@dataclass(frozen=True)
class Point:
    """One run of the sweep: its index in the grid, its parameters (dotted scene key -> value, ``base``
    for the scene file) and its folder name under the sweep's output folder."""

    index: int
    params: Dict[str, Any]
    name: str


@dataclass
class SweepSpec:
    """A parsed sweep file.  ``axes``: one list of parameter dicts per axis (a plain key: one entry per
    value; a zip group: one per position); ``bases``: scene-file path (or ``"<inline>"``) -> its raw mapping;
    ``path``: the sweep file (None for a mapping)."""

    name: str
    base: Any                                  # the scene file's path, or the inline mapping
    fixed: Dict[str, Any]
    axes: List[List[Dict[str, Any]]]
    keys: List[str]                            # the varied keys in file order (zip members one by one)
    collect: List[str]
    timeout_s: Optional[float] = None
    runner: Optional[str] = None
    description: str = ""
    path: Optional[str] = None
    bases: Dict[str, Any] = field(default_factory=dict, repr=False)   # base id -> (Scene, its file or "<inline>")
    points: List[Point] = field(default_factory=list)

    @property
    def n_runs(self) -> int:
        return len(self.points)


# ----------------------------------------------------------------------------------------------
# validation helpers
# ----------------------------------------------------------------------------------------------
def _fail(path: str, value, allowed: str):
    raise SweepError(f"{path} = {value!r}: {allowed}")


def _number(v, path) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        _fail(path, v, "expected a finite number")
    return float(v)


def _plain(v):
    """YAML / numpy scalars as plain Python values (a float stays a float, an int an int)."""
    if hasattr(v, "item") and not isinstance(v, (list, dict, str)):
        return v.item()
    return v


def _values(v, path: str) -> list:
    """The values of one ``vary`` entry: a non-empty list, ``{linspace: [a, b, n]}`` or
    ``{logspace: [a, b, n]}`` (``n`` values from ``a`` to ``b``, both included; logspace geometric, so
    ``a`` and ``b`` must be > 0 and of one sign)."""
    allowed = ("expected a non-empty list of values, {linspace: [start, stop, count]} or "
               "{logspace: [start, stop, count]}")
    if isinstance(v, list):
        if not v:
            _fail(path, v, allowed)
        return [_plain(x) for x in v]
    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) in _SPACES:
        kind, args = next(iter(v.items()))
        where = f"{path}.{kind}"
        if not isinstance(args, list) or len(args) != 3:
            _fail(where, args, "expected [start, stop, count]")
        a, b = _number(args[0], f"{where}[0]"), _number(args[1], f"{where}[1]")
        n = args[2]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            _fail(f"{where}[2]", n, "expected a whole number of values >= 1")
        if kind == "logspace" and not (a > 0 and b > 0):
            _fail(where, args, "start and stop are the end values themselves (both > 0), not exponents: "
                  "e.g. {logspace: [0.001, 0.01, 3]} gives 0.001, 0.00316, 0.01")
        if n == 1:
            return [a]
        if kind == "linspace":
            vals = [a + (b - a) * i / (n - 1) for i in range(n)]
        else:
            vals = [math.exp(math.log(a) + (math.log(b) - math.log(a)) * i / (n - 1)) for i in range(n)]
        # 12 significant digits: 0.015, not 0.015000000000000001 (the run folders are named by the values)
        return [a] + [float(f"{v:.12g}") for v in vals[1:-1]] + [b]
    _fail(path, v, allowed)


_VALUE_ERROR = re.compile(r"^[^\s:]+ = ")


def scene_key_error(message: str) -> bool:
    """Whether a :class:`morphsim.base.errors.SceneError` message is about a *key* (unknown, not a section, a list
    index out of range, not used by the pattern's kind), not about a value: the scene's value errors all
    read ``path = value: allowed``."""
    return not _VALUE_ERROR.match(message)


def _key_message(label: str, key: str, message: str) -> str:
    """``label: <what the scene says>`` (``label``: the key as the sweep file wrote it, e.g.
    ``vary.material.lambda_pr``), the scene's own leading path dropped when it is the key."""
    for lead in (key, re.sub(r"\.(\d+)(?=\.|$)", r"[\1]", key)):
        if message.startswith(lead + ":"):
            message = message[len(lead) + 1:].strip()
            break
    message = re.sub(r"^unknown key", "unknown scene key", message)
    return f"{label}: {message}"


# ----------------------------------------------------------------------------------------------
# names of the runs
# ----------------------------------------------------------------------------------------------
def _fmt(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "_".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return "_".join(f"{k}-{_fmt(x)}" for k, x in v.items())
    return str(v)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=+-]", "_", text)


def _param_text(key: str, v) -> str:
    if key == "base" and isinstance(v, str):
        v = os.path.splitext(os.path.basename(v))[0]
    return f"{key}={_fmt(v)}"


def run_name(params: Dict[str, Any]) -> str:
    """The run's folder name: ``key=value`` joined by ``__`` in the sweep's key order
    (``material.lambda_par=0.8__mesh.edge=0.1``), characters outside ``[A-Za-z0-9._=+-]`` replaced by
    ``_``; longer than :data:`MAX_NAME`: its head plus ``__h`` and 10 hex digits of a hash of the values."""
    if not params:
        return "base"
    name = _safe("__".join(_param_text(k, v) for k, v in params.items()))
    if len(name) > MAX_NAME:
        name = name[:MAX_NAME - 13].rstrip("_.") + "__h" + _digest(params)
    return name


def _digest(params) -> str:
    return hashlib.sha1(json.dumps(params, sort_keys=True, default=str).encode()).hexdigest()[:10]


# ----------------------------------------------------------------------------------------------
# the parser
# ----------------------------------------------------------------------------------------------
def _load_base(v, where: str, folder: str):
    """``(scene, label)`` of a ``base`` value: a scene file (relative to ``folder``) or an inline mapping."""
    from morphsim.base.errors import SceneError
    from morphsim.scene.parse import load_scene

    if isinstance(v, dict):
        src, label = v, "<inline>"
    elif isinstance(v, str) and v:
        src = v if os.path.isabs(v) else os.path.normpath(os.path.join(folder, v))
        if not os.path.isfile(src):
            _fail(where, v, f"scene file not found (looked for {src}); allowed: a scene file relative to the "
                  "sweep file, or an inline scene mapping")
        label = src
    else:
        _fail(where, v, "expected a scene file (relative to the sweep file) or an inline scene mapping")
    try:
        return load_scene(src), label
    except SceneError as exc:
        raise SweepError(f"{where}: not a valid scene: {exc}") from None


def _collect(v) -> List[str]:
    from morphsim.sweep.figures import FIGURES, SUMMARY_PREFIX

    if v is None:
        return list(DEFAULT_COLLECT)
    if not isinstance(v, list) or not v:
        _fail("collect", v, "expected a list of figure names")
    out = []
    for i, name in enumerate(v):
        ok = isinstance(name, str) and (name in FIGURES or (name.startswith(SUMMARY_PREFIX)
                                                              and len(name) > len(SUMMARY_PREFIX)))
        if not ok:
            _fail(f"collect[{i}]", name, f"unknown figure; allowed: {', '.join(FIGURES)}, or "
                  f"{SUMMARY_PREFIX}<dotted path in summary.json> (e.g. summary.phases.newton.iterations)")
        if name not in out:
            out.append(name)
    return out


def _axes(vary, path: str) -> Tuple[List[List[Dict[str, Any]]], List[str]]:
    if vary is None:
        return [], []
    if not isinstance(vary, dict):
        _fail(path, vary, "expected a mapping of scene keys (dotted paths) to lists of values, and zip groups")
    axes, keys = [], []

    def add_key(k, where):
        if k in keys:
            raise SweepError(f"{where}: varied twice (each key may vary in one place only)")
        keys.append(k)

    for k, v in vary.items():
        if k == "zip":
            groups = v if isinstance(v, list) else [v]
            for g, grp in enumerate(groups):
                where = f"{path}.zip[{g}]"
                if not isinstance(grp, dict) or not grp:
                    _fail(where, grp, "expected a mapping of scene keys to lists of values of one length")
                cols = {str(kk): _values(vv, f"{where}.{kk}") for kk, vv in grp.items()}
                lengths = {kk: len(vals) for kk, vals in cols.items()}
                if len(set(lengths.values())) != 1:
                    _fail(where, grp, "the lists of a zip group must have one length; got "
                          + ", ".join(f"{kk}: {n}" for kk, n in lengths.items()))
                for kk in cols:
                    add_key(kk, f"{where}.{kk}")
                n = next(iter(lengths.values()))
                axes.append([{kk: cols[kk][i] for kk in cols} for i in range(n)])
        else:
            if not isinstance(k, str) or not k or any(not p for p in k.split(".")):
                _fail(f"{path}.{k}", v, "expected a dotted scene key such as material.thickness")
            add_key(k, f"{path}.{k}")
            axes.append([{k: x} for x in _values(v, f"{path}.{k}")])
    return axes, keys


def _check_key(scene, label: str, key: str, values: Sequence, fixed: Dict[str, Any]):
    """A :class:`SweepError` when the scene has no key ``key`` (whatever its value): tried with each value,
    a key error (:func:`scene_key_error`) on any of them is one."""
    from morphsim.base.errors import SceneError

    node, parts = scene.raw, key.split(".")
    for i, part in enumerate(parts):          # a list entry needs the list (the scene would make a mapping)
        if isinstance(node, list):
            node = node[int(part)] if part.isdigit() and int(part) < len(node) else None
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            if any(q.isdigit() for q in parts[i + 1:]):
                raise SweepError(f"{label}: the scene has no {'.'.join(parts[:i + 1])}, so there is no list entry "
                                 f"{key} to set; allowed: keys of the base scene's lists")
            break
    for v in values:
        try:
            scene.with_overrides(dict(fixed, **{key: v}))
        except SceneError as exc:
            if scene_key_error(str(exc)):
                raise SweepError(_key_message(label, key, str(exc))) from None


def parse_sweep(raw: Any, path: Optional[str] = None) -> SweepSpec:
    """Validate a sweep mapping (see the module's docstring) and expand its grid into
    :attr:`SweepSpec.points`.  Every run's scene is parsed (no meshing): an unknown key fails here; a
    value the scene rejects does not (it is the run's failed row)."""
    if not isinstance(raw, dict):
        _fail("sweep", raw, "expected a mapping with base, vary and collect")
    for k in raw:
        if k not in _TOP:
            raise SweepError(f"{k}: unknown key; allowed keys: {', '.join(_TOP)}")
    if "base" not in raw:
        raise SweepError(f"base: missing (required); allowed keys: {', '.join(_TOP)}")
    folder = os.path.dirname(os.path.abspath(path)) if path else os.getcwd()
    name = raw.get("name", os.path.splitext(os.path.basename(path))[0] if path else "sweep")
    if not isinstance(name, str) or not name or re.search(r"[/\\\s]", name):
        _fail("name", name, "expected a non-empty name without spaces or slashes")
    desc = raw.get("description", "")
    if not isinstance(desc, str):
        _fail("description", desc, "expected text")
    timeout = raw.get("timeout_s")
    if timeout is not None and not (_number(timeout, "timeout_s") > 0):
        _fail("timeout_s", timeout, "expected seconds > 0")
    runner = raw.get("runner")
    if runner is not None and not (isinstance(runner, str) and ":" in runner):
        _fail("runner", runner, "expected 'file.py:function' or 'module:function'")
    if runner is not None and runner.split(":")[0].endswith(".py") and not os.path.isabs(runner):
        runner = os.path.normpath(os.path.join(folder, runner))

    fixed_raw = raw.get("set") or {}
    if not isinstance(fixed_raw, dict):
        _fail("set", fixed_raw, "expected a mapping of scene keys (dotted paths) to values")
    if "base" in fixed_raw:
        raise SweepError("set.base: the scene file is the top-level base (or varies under vary.base)")
    fixed = dict(SWEEP_DEFAULTS)
    fixed.update({str(k): _plain(v) for k, v in fixed_raw.items()})
    axes, keys = _axes(raw.get("vary"), "vary")
    collect = _collect(raw.get("collect"))

    # the scenes: the base (or each varied base), checked with the fixed keys and every varied key
    from morphsim.base.errors import SceneError

    base_axis = next((ax for ax in axes if "base" in ax[0]), None)
    base_where = _where(raw["vary"], "base") if base_axis else "base"
    bases = {}
    for i, b in enumerate(dict.fromkeys(p["base"] for p in base_axis) if base_axis else [raw["base"]]):
        if _base_id(b) in bases:
            continue
        scene, label = _load_base(b, f"{base_where}[{i}]" if base_axis else "base", folder)
        bases[_base_id(b)] = (scene, label)
        for k, v in fixed.items():
            _check_key(scene, f"set.{k}", k, [v], SWEEP_DEFAULTS)
        try:
            scene.with_overrides(fixed)
        except SceneError as exc:
            raise SweepError(f"set: {exc}") from None
        for ax in axes:
            for k in ax[0]:
                if k != "base":
                    vals = [p[k] for p in ax if p.get("base", b) == b]
                    _check_key(scene, _where(raw["vary"], k), k, vals, fixed)

    spec = SweepSpec(name=name, base=raw["base"], fixed=fixed, axes=axes, keys=keys, collect=collect,
                     timeout_s=None if timeout is None else float(timeout), runner=runner, description=desc,
                     path=path, bases=bases)
    spec.points = _points(axes, keys)
    return spec


def _where(vary, key: str) -> str:
    """How the file wrote a varied key: ``vary.<key>`` or ``vary.zip[g].<key>``."""
    if key in vary:
        return f"vary.{key}"
    groups = vary.get("zip")
    groups = groups if isinstance(groups, list) else [groups]
    g = next(i for i, grp in enumerate(groups) if key in grp)
    return f"vary.zip[{g}].{key}"


def _base_id(b) -> str:
    return b if isinstance(b, str) else "<inline>"


def _points(axes, keys) -> List[Point]:
    pts = []
    for i, combo in enumerate(itertools.product(*axes) if axes else [()]):
        params = {}
        for part in combo:
            params.update(part)
        params = {k: params[k] for k in keys}
        pts.append(Point(index=i, params=params, name=run_name(params)))
    # names must be unique (two values may read the same once made filesystem-safe)
    seen: Dict[str, int] = {}
    for p in pts:
        seen[p.name] = seen.get(p.name, 0) + 1
    return [p if seen[p.name] == 1 else Point(p.index, p.params, p.name[:MAX_NAME - 13] + "__h" + _digest(p.params))
            for p in pts]


def point_scene(spec: SweepSpec, point: Point, out_dir: Optional[str] = None):
    """The scene of one run: its base with the fixed keys, its parameters and ``output.dir`` (when given).
    Raises :class:`morphsim.base.errors.SceneError` when the scene rejects a value."""
    b = point.params.get("base", spec.base)
    scene, _ = spec.bases[_base_id(b)]
    changes = dict(spec.fixed)
    changes.update({k: v for k, v in point.params.items() if k != "base"})
    if out_dir is not None:
        changes["output.dir"] = out_dir
    return scene.with_overrides(changes)


def load_sweep(path: str) -> SweepSpec:
    """Read and validate a sweep file (:func:`parse_sweep`)."""
    if not isinstance(path, (str, os.PathLike)):
        raise SweepError(f"sweep = {path!r}: expected a sweep file's path")
    path = os.fspath(path)
    return parse_sweep(read_yaml(path, "sweep file", SweepError), path)
