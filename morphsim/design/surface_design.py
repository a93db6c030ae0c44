"""Inverse design of any surface (issue 20): a target mesh or height field -> the direct pattern (a gel's
conformal swelling, or an LCE's local/global director field) -> a data file and a scene that reads it -> the
pipeline's simulation -> its distance to the target -> refinement of the programmed field by the adjoint of
the Newton equilibrium -> the refined pattern, simulated again.

``surface(target, material, ...)`` is the API; ``run_file(path)`` serves ``morphsim design FILE`` for a design
file with ``design: surface`` and ``target: {mesh: FILE}`` or ``{height: EXPR, domain: ...}``::

    design: surface
    name: saddle_gel
    material: {kind: gel, thickness: 0.01, range: [0.8, 1.25], clip: false}   # or {kind: lce, lambda_par: 0.85}
    target: {height: "0.2*(x**2 - y**2)", domain: {disc: {radius: 1.0}}}    # or {mesh: file.stl, scale, offset}
    mesh: {edge: 0.05}                      # a height field's meshing edge
    refine: {max_iter: 40, smooth: 1e-5}    # or false

Distances (:func:`target_distance`): the simulated vertices after the best rigid motion (mirror image allowed)
onto their own target points (the target mesh's vertices: the flat sheet shares its triangles), point to
point and point to the target surface (exact closest points on the target's triangles), in the target's
unit and as fractions of its diameter (the largest distance between two of its points).

Outputs in ``out_dir``: ``pattern.vtu`` / ``<name>.yaml`` (the direct pattern; ``pattern.vtu`` also holds the
direct method's ``metric_error`` per triangle, and for an LCE ``beyond_range``: how far the fit's stretches
leave ``[l_par, l_perp]``), ``refined/pattern.vtu`` /
``refined/<name>_refined.yaml``, each run's ``final.vtu`` and ``summary.json``, ``distance.vtu`` (the
refined simulation with the per-vertex distances and the target's points), ``target.vtu``, ``design.png`` and
``design.json``.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from morphsim.base.errors import DesignError

__all__ = ["surface", "run_file", "parse_target", "parse_material", "target_distance", "SurfaceDesign",
           "direct_gel", "direct_lce", "refine", "SURFACE_KEYS", "REACH_TOL", "is_surface_file"]

SURFACE_KEYS = ("design", "name", "description", "material", "target", "mesh", "solver", "refine")
MATERIAL_KEYS = ("kind", "lambda_par", "lambda_perp", "thickness", "range", "clip", "method", "flat")
#: an LCE fit whose stretches leave [l_par, l_perp] by more than this fraction is refused (unreachable)
REACH_TOL = 0.1
#: the default smoothness weight of the refinement per material (the loss is a squared distance over the
#: diameter squared, ~1e-6 when designed; the director's penalty sums over ~1.5 pairs per triangle)
SMOOTH = {"gel": 1e-5, "lce": 1e-7}
#: the default sheet thickness, in units of the target's diameter
THICKNESS = 0.005


def is_surface_file(raw) -> bool:
    """A design file for this module: ``design: surface`` with a ``mesh`` or ``height`` target."""
    t = raw.get("target") if isinstance(raw, dict) else None
    return isinstance(raw, dict) and raw.get("design") == "surface" and isinstance(t, dict) and (
        "mesh" in t or "height" in t)


# ----------------------------------------------------------------------------------------------
# input
# ----------------------------------------------------------------------------------------------
def _domain(spec, path):
    from morphsim.geometry.domain import Disc, Rectangle

    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in ("disc", "rectangle"):
        raise DesignError(f"{path} = {spec!r}: allowed {{disc: {{radius, center}}}} or {{rectangle: {{width, "
                          "height, center}}}}")
    kind, v = next(iter(spec.items()))
    v = v or {}
    try:
        c = tuple(float(a) for a in v.get("center", (0.0, 0.0)))
        if kind == "disc":
            return Disc(float(v.get("radius", 1.0)), c)
        return Rectangle(float(v["width"]), float(v["height"]), c)
    except (KeyError, TypeError, ValueError) as exc:
        raise DesignError(f"{path}.{kind} = {v!r}: {exc}; allowed: disc {{radius > 0, center}}, rectangle "
                          "{width > 0, height > 0, center}") from None


def parse_target(spec, edge: float = 0.05, base_dir: str = ".", path: str = "target"):
    """A :class:`~morphsim.theory.surface_targets.SurfaceTarget` from ``{mesh: FILE, scale, offset}`` (any
    format meshio reads; relative to ``base_dir``) or ``{height: EXPR in x, y, domain: {disc: ...}}`` (the
    project's expression compiler), or a SurfaceTarget itself."""
    from morphsim.theory.surface_targets import SurfaceTarget, from_triangles, height_target

    if isinstance(spec, SurfaceTarget):
        return spec
    if not isinstance(spec, dict) or ("mesh" in spec) == ("height" in spec):
        raise DesignError(f"{path} = {spec!r}: allowed {{mesh: FILE}} or {{height: EXPR, domain: ...}}")
    for k in spec:
        if k not in ("mesh", "height", "domain", "scale", "offset"):
            raise DesignError(f"{path}.{k}: unknown key; allowed keys: mesh, height, domain, scale, offset")
    if "mesh" in spec:
        from morphsim.io.data import read_mesh

        f = os.path.join(base_dir, str(spec["mesh"]))
        if not os.path.isfile(f):
            raise DesignError(f"{path}.mesh = {spec['mesh']!r}: file not found (looked in {base_dir!r})")
        try:
            m = read_mesh(f)
        except ValueError as exc:
            raise DesignError(f"{path}.mesh = {spec['mesh']!r}: not a mesh meshio can read ({exc}); allowed: STL, "
                              "OBJ, PLY, VTU and the other formats meshio reads") from None
        tris = [np.asarray(b.data) for b in m.cells if b.type == "triangle"]
        if not tris:
            raise DesignError(f"{path}.mesh = {spec['mesh']!r}: holds no triangles")
        t = from_triangles(m.points, np.concatenate(tris), f"{path}.mesh", text=os.path.basename(f))
    else:
        from morphsim.base.errors import SceneError
        from morphsim.scene.expressions import xy_function

        try:
            fn = xy_function(spec["height"], f"{path}.height")
        except SceneError as exc:
            raise DesignError(str(exc)) from None
        dom = _domain(spec.get("domain", {"disc": {"radius": 1.0}}), f"{path}.domain")
        t = height_target(fn, dom, edge, str(spec["height"]), f"{path}.height")
    scale = spec.get("scale", 1.0)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not scale > 0:
        raise DesignError(f"{path}.scale = {scale!r}: allowed a number > 0")
    off = spec.get("offset", [0.0, 0.0, 0.0])
    if not isinstance(off, (list, tuple)) or len(off) != 3:
        raise DesignError(f"{path}.offset = {off!r}: allowed [x, y, z]")
    return t.placed(scale, off)


def parse_material(spec, diameter: float, path: str = "material") -> dict:
    """``{kind, lambda_par, lambda_perp, thickness, range, clip, method}`` from ``"gel"``, ``"lce"`` or a
    mapping (LCE: ``lambda_par`` required, ``lambda_perp`` default ``lambda_par^-1/2``)."""
    if isinstance(spec, str):
        spec = {"kind": spec}
    if not isinstance(spec, dict) or spec.get("kind") not in ("gel", "lce"):
        raise DesignError(f"{path} = {spec!r}: allowed gel, lce or a mapping {{kind: gel | lce, ...}}")
    for k in spec:
        if k not in MATERIAL_KEYS:
            raise DesignError(f"{path}.{k}: unknown key; allowed keys: {', '.join(MATERIAL_KEYS)}")
    m = {"kind": spec["kind"], "thickness": spec.get("thickness", THICKNESS * diameter),
         "range": spec.get("range"), "clip": bool(spec.get("clip", False)), "method": spec.get("method", "dirichlet"),
         "flat": spec.get("flat", "free")}
    if m["flat"] not in ("free", "fixed"):
        raise DesignError(f"{path}.flat = {m['flat']!r}: allowed free (an LCE's refinement moves the flat sheet "
                          "too, the default) or fixed")
    if m["kind"] == "lce":
        lp = spec.get("lambda_par")
        if isinstance(lp, bool) or not isinstance(lp, (int, float)) or not lp > 0 or lp == 1:
            raise DesignError(f"{path}.lambda_par = {lp!r}: allowed a number > 0, not 1 (required for an LCE)")
        lq = spec.get("lambda_perp", lp ** -0.5)
        if isinstance(lq, bool) or not isinstance(lq, (int, float)) or not lq > 0 or lq == lp:
            raise DesignError(f"{path}.lambda_perp = {lq!r}: allowed a number > 0 other than lambda_par")
        m.update(lambda_par=float(lp), lambda_perp=float(lq))
    rng = m["range"]
    if rng is not None and (not isinstance(rng, (list, tuple)) or len(rng) != 2 or not 0 < rng[0] < rng[1]):
        raise DesignError(f"{path}.range = {rng!r}: allowed [lo, hi] with 0 < lo < hi (the gel's printable swelling)")
    if not (isinstance(m["thickness"], (int, float)) and m["thickness"] > 0):
        raise DesignError(f"{path}.thickness = {m['thickness']!r}: allowed a number > 0")
    return m


# ----------------------------------------------------------------------------------------------
# direct methods
# ----------------------------------------------------------------------------------------------
def _where(target, t) -> str:
    c = target.V[target.F[t]].mean(0)
    return f"({c[0]:.3g}, {c[1]:.3g}, {c[2]:.3g})"


def _flat_areas(X, F):
    D = np.stack([X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]], -1)
    return 0.5 * np.linalg.det(D)


def direct_gel(target, mat: dict, path: str = "material"):
    """``(X (n, 2), s (m,), report)``: the conformal flattening and its swelling, scaled (the conformal factor
    is free up to scale) to ``s = 1`` on average or centred in ``mat['range']``; DesignError when the
    range cannot hold the swelling's spread (``clip: false``), else the clipped swelling and its metric
    error ``|s_clip^2 - s^2| / s^2`` (max, where)."""
    from morphsim.theory.conformal import flatten, scale_to_range

    fl = flatten(target, mat["method"])
    lo, hi = mat["range"] if mat["range"] is not None else (None, None)
    c, how = scale_to_range(fl, _flat_areas(fl.X, target.F), lo, hi)
    X, s = fl.X / c, fl.s * c
    rep = {"method": fl.method, "scale": how, "s_min": float(s.min()), "s_max": float(s.max()),
           "s_min_at": _where(target, int(np.argmin(s))), "s_max_at": _where(target, int(np.argmax(s))),
           "conformal_error_max": float(fl.error.max()), "conformal_error_rms": float(np.sqrt(np.mean(fl.error ** 2))),
           "_cells": {"metric_error": fl.error}}
    if lo is not None and (s.min() < lo * (1 - 1e-12) or s.max() > hi * (1 + 1e-12)):
        if not mat["clip"]:
            raise DesignError(
                f"{path}.range = [{lo:g}, {hi:g}]: the conformal swelling of the target spans {s.min():.4g} (at "
                f"{rep['s_min_at']}) to {s.max():.4g} (at {rep['s_max_at']}), a ratio {s.max() / s.min():.4g} beyond "
                f"hi / lo = {hi / lo:.4g} by {100 * (s.max() / s.min() / (hi / lo) - 1):.3g} %; widen the range, give "
                "clip: true (the swelling bounded, at a metric error reported), or a flatter or smaller target")
        sc = np.clip(s, lo, hi)
        err = np.abs(sc ** 2 - s ** 2) / s ** 2
        rep.update(clipped_triangles=int(np.sum(sc != s)), clip_error_max=float(err.max()),
                   clip_error_at=_where(target, int(np.argmax(err))))
        rep["_cells"]["clip_error"] = err
        s = sc
    return X, s, rep


def direct_lce(target, mat: dict, max_iter: int = 200, path: str = "target"):
    """``(X (n, 2), angle (m,), report)``: the local/global fit (:func:`morphsim.theory.lce_fit.fit_lce`) from
    the conformal flattening scaled to the LCE's area ratio, made smooth (:func:`~morphsim.theory.lce_fit.smooth_fit`),
    from two starts (the flattening scaled to the target's area over ``l_par l_perp``, and as it is over
    ``sqrt(l_par l_perp)``), the lower rms metric error kept: the smoothing's landscape has many minima
    (measured on the saddle z = 0.2 (x^2 - y^2), edge 0.08, l_par 0.85: local/global 15 % / 2.3 % and 14 % /
    2.1 % max / rms, smoothed 12 % / 1.8 % and 1.4 % / 0.32 %); DesignError where the fit's stretches leave
    ``[l_par, l_perp]`` by more than :data:`REACH_TOL` (where and by how much)."""
    from morphsim.theory.conformal import flatten
    from morphsim.theory.lce_fit import fit_lce, smooth_fit

    lp, lq = mat["lambda_par"], mat["lambda_perp"]
    fl = flatten(target, mat["method"])
    fits = []
    for scale in (np.sqrt(np.sum(target.areas) / np.sum(_flat_areas(fl.X, target.F))), 1.0):
        f = smooth_fit(target, fit_lce(target, lp, lq, fl.X * scale / np.sqrt(lp * lq), max_iter=max_iter))
        fits.append((float(np.sqrt(np.mean(f.error ** 2))), f))
    fit = min(fits, key=lambda v: v[0])[1]
    lo, hi = min(lp, lq), max(lp, lq)
    over = np.maximum(fit.sigma[:, 0] / hi - 1.0, 1.0 - fit.sigma[:, 1] / lo)
    t = int(np.argmax(over))
    rep = {"iterations": fit.iterations, "energy": fit.energy[-1], "metric_error_max": float(fit.error.max()),
           "metric_error_rms": float(np.sqrt(np.mean(fit.error ** 2))),
           "metric_error_at": _where(target, int(np.argmax(fit.error))), "stretch_min": float(fit.sigma[:, 1].min()),
           "stretch_max": float(fit.sigma[:, 0].max()), "beyond_range_max": float(max(over.max(), 0.0)),
           "beyond_range_at": _where(target, t), "triangles_beyond_range": int(np.sum(over > 1e-3)),
           "_cells": {"metric_error": fit.error, "beyond_range": np.maximum(over, 0.0)}}
    if over[t] > REACH_TOL:
        raise DesignError(
            f"{path}: not reachable with lambda_par {lp:g}, lambda_perp {lq:.4g}: the nearest flat sheet needs "
            f"stretches from {fit.sigma[:, 1].min():.4g} to {fit.sigma[:, 0].max():.4g}, {100 * over[t]:.3g} % beyond "
            f"[{lo:.4g}, {hi:.4g}] at {rep['beyond_range_at']} ({rep['triangles_beyond_range']} of {len(over)} "
            f"triangles beyond it; tolerance {100 * REACH_TOL:g} %; metric error up to {fit.error.max():.3g}); "
            "choose a material with more contrast (lambda_par further from 1), a flatter or smaller target")
    return fit.X, fit.angle, rep


# ----------------------------------------------------------------------------------------------
# pattern file, scene, simulation, distance
# ----------------------------------------------------------------------------------------------
def write_pattern(out_dir: str, name: str, X, F, kind: str, values, mat: dict, solver=None,
                  description: str = "", extra=None) -> str:
    """Write ``pattern.vtu`` (the flat sheet; cell data ``metric`` = ``(s^2, 0, s^2)`` and ``swelling`` for a
    gel, ``director_angle`` for an LCE; ``extra``: more cell data, e.g. the direct method's ``metric_error``
    and ``beyond_range`` per triangle, which the reader ignores) and the scene ``<name>.yaml`` reading it (``kind: data``,
    ``model: {metric: centroid, stretch: springs}``: each triangle its own cell's metric); returns the
    scene's path."""
    import meshio
    import yaml

    os.makedirs(out_dir, exist_ok=True)
    if kind == "gel":
        s = np.asarray(values)
        cells = {"metric": [np.stack([s * s, np.zeros_like(s), s * s], 1)], "swelling": [s]}
        material = {"kind": "gel", "swelling": 1.0, "thickness": float(mat["thickness"])}
    else:
        cells = {"director_angle": [np.asarray(values)]}
        material = {"lambda_par": mat["lambda_par"], "lambda_perp": mat["lambda_perp"],
                    "thickness": float(mat["thickness"])}
    cells.update({k: [np.asarray(v, float)] for k, v in (extra or {}).items()})
    meshio.write(os.path.join(out_dir, "pattern.vtu"),
                 meshio.Mesh(np.hstack([X, np.zeros((len(X), 1))]), [("triangle", np.asarray(F))], cell_data=cells))
    scene = {"name": name, "description": description or f"designed {kind} pattern for a target surface",
             "material": material, "mesh": {"file": "pattern.vtu"},
             "patterns": {"A": {"kind": "data", "buckle": "up"}},
             "model": {"metric": "centroid", "stretch": "springs"},
             "solver": dict(solver or {"precision": "f64"}), "output": {"record": False}}
    path = os.path.join(out_dir, f"{name}.yaml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"# Written by morphsim.design.surface: {scene['description']}\n")
        yaml.safe_dump(scene, fh, sort_keys=False)
    return path


def simulate(scene_path: str, log=lambda m: None):
    """Run the written scene through the pipeline (:func:`morphsim.pipeline.run.run_scene`) in its folder."""
    from morphsim.pipeline.run import run_scene
    from morphsim.scene.parse import load_scene

    scene = load_scene(scene_path)
    return run_scene(scene, out_dir=os.path.dirname(scene_path), record=False, log=log)


@dataclass
class Distance:
    """The simulated sheet against the target (module docstring): point-to-point ``rms`` / ``max``,
    point-to-surface ``normal_rms`` / ``normal_max`` (target unit), ``diameter``, per-vertex ``point``
    and ``surface`` distances, ``aligned`` (the simulation moved onto the target)."""

    rms: float
    max: float
    normal_rms: float
    normal_max: float
    diameter: float
    point: np.ndarray = field(repr=False)
    surface: np.ndarray = field(repr=False)
    aligned: np.ndarray = field(repr=False)

    def summary(self) -> dict:
        d = self.diameter
        return {"point_rms": self.rms, "point_max": self.max, "surface_rms": self.normal_rms,
                "surface_max": self.normal_max, "diameter": d, "surface_rms_fraction": self.normal_rms / d,
                "surface_max_fraction": self.normal_max / d, "point_rms_fraction": self.rms / d,
                "point_max_fraction": self.max / d}


def target_distance(target, x: np.ndarray) -> Distance:
    """The distances of the module docstring for simulated vertices ``x`` (n, 3) (vertex ``i`` is target
    vertex ``i``)."""
    from morphsim.design.adjoint import alignment_loss
    from morphsim.geometry.closest import point_to_mesh

    _, _, xa = alignment_loss(x, target.V, 1.0)
    dp = np.linalg.norm(xa - target.V, axis=1)
    ds, _ = point_to_mesh(xa, target.V, target.F)
    return Distance(rms=float(np.sqrt(np.mean(dp ** 2))), max=float(dp.max()), normal_rms=float(np.sqrt(np.mean(ds ** 2))),
                    normal_max=float(ds.max()), diameter=target.diameter, point=dp, surface=ds, aligned=xa)


# ----------------------------------------------------------------------------------------------
# refinement
# ----------------------------------------------------------------------------------------------
def refine(prog, p0, x0, target, thickness: float, ratio=None, bounds=None, smooth: float = 1e-5,
           max_iter: int = 40, log=lambda m: None, trust: float = 0.05, round_iter: int = 8):
    """Minimise the alignment loss of the Newton equilibrium (mean squared point distance / diameter^2) plus
    ``smooth`` x the programme's smoothness over ``p`` with L-BFGS-B and the adjoint gradient
    (:func:`morphsim.design.adjoint.loss_and_gradient`), in rounds of ``round_iter`` iterations inside a box
    of half-width ``trust`` about the best point (doubled after a round that gains over 30 % of the loss,
    quartered after one that gains under 1 %), each equilibrium started from the best one so far, until
    ``max_iter`` evaluations.  Returns ``(p, x, history)`` of the best point met."""
    from scipy.optimize import minimize

    from morphsim.design.adjoint import loss_and_gradient, model_of
    from morphsim.solvers.newton import newton

    D = target.diameter
    state = {"x": np.array(x0, float), "best": None}
    hist = []

    def fun(p):
        # each equilibrium from the best one so far: a trial step that jumped to another branch does not
        # carry the next ones there
        r = newton(model_of(prog, p, thickness, ratio), state["x"], tol=1e-10, max_iter=100)
        if not r.converged:
            r = newton(model_of(prog, p, thickness, ratio), x0, tol=1e-10, max_iter=200)
        L, g, parts = loss_and_gradient(prog, p, r.x, target.V, D, thickness, ratio, smooth)
        rms = float(np.sqrt(parts["shape"])) * D
        hist.append({"loss": L, "point_rms": rms, "newton_iterations": r.iterations, "converged": r.converged})
        if r.converged and (state["best"] is None or L < state["best"][0]):
            state["best"] = (L, p.copy(), r.x.copy())
            state["x"] = r.x
        log(f"refine {len(hist)}: loss {L:.4e}, point rms {rms:.3e} ({100 * rms / D:.3f} % of the diameter), "
            f"Newton {r.iterations} iterations")
        return L, g

    # L-BFGS-B in rounds inside a box of half-width ``step`` about the best point (a trust region: a long
    # step can snap the sheet to another equilibrium, which the next evaluations would follow)
    p_best = np.asarray(p0, float)
    lo_b = np.array([b[0] for b in bounds]) if bounds else np.full(len(p_best), -np.inf)
    hi_b = np.array([b[1] for b in bounds]) if bounds else np.full(len(p_best), np.inf)
    step, evals = trust, 0
    while evals < max_iter and step > 1e-4 * trust:
        before = state["best"][0] if state["best"] else np.inf
        box = list(zip(np.maximum(p_best - step, lo_b), np.minimum(p_best + step, hi_b)))
        n0 = len(hist)
        minimize(fun, p_best, jac=True, method="L-BFGS-B", bounds=box,
                 options={"maxiter": round_iter, "maxfun": max(2, min(round_iter + 5, max_iter - evals)),
                          "ftol": 1e-13, "gtol": 1e-13})
        evals += len(hist) - n0
        gain = before - state["best"][0] if state["best"] and np.isfinite(before) else 0.0
        p_best = state["best"][1]
        if np.isfinite(before):                             # (the first round has nothing to compare)
            step = step * 2.0 if gain > 0.3 * before else step if gain > 0.01 * before else step / 4.0
        log(f"refine: trust step {step:.3g}, best loss {state['best'][0]:.4e}")
    _, p, x = state["best"]
    return p, x, hist


# ----------------------------------------------------------------------------------------------
# the whole design
# ----------------------------------------------------------------------------------------------
@dataclass
class SurfaceDesign:
    """A designed surface: the ``target``, the material mapping, the flat sheet ``X`` (the refined one for an
    LCE whose refinement moves it) and the programmed field ``p`` (ln s per triangle for a gel, the director angle for an LCE) before (``p_direct``) and after
    refinement, the ``direct`` method's report, the distances (``distance_direct``, ``distance_refined``:
    :class:`Distance` of the pipeline's runs), the refinement ``history``, the written ``files`` and
    ``timings`` (seconds per phase)."""

    name: str
    target: object
    material: dict
    X: np.ndarray
    p_direct: np.ndarray
    p: np.ndarray
    direct: dict
    distance_direct: dict
    distance_refined: Optional[dict]
    history: list
    files: dict
    timings: dict
    results: dict = field(default_factory=dict, repr=False)

    def shown(self):
        """``(branch, Distance)``: the last simulation's branch ("flat": the pipeline from the flat sheet, or
        "tracked": Newton from the target shape or the refinement's equilibrium) nearer the target."""
        dd = self.distance_refined or self.distance_direct
        return min(dd.items(), key=lambda kv: kv[1].normal_max)

    def report(self) -> dict:
        out = {"name": self.name, "target": self.target.text, "material": self.material,
               "vertices": int(len(self.X)), "triangles": int(len(self.target.F)), "diameter": self.target.diameter,
               "direct": self.direct,
               "distance_direct": {k: v.summary() for k, v in self.distance_direct.items()},
               "refinement_evaluations": len(self.history), "files": self.files, "timings_s": self.timings}
        if self.distance_refined is not None:
            out["distance_refined"] = {k: v.summary() for k, v in self.distance_refined.items()}
            out["refinement_history"] = self.history
        return out


def _both_branches(scene_path, tgt, log, label, x_start):
    """``(pipeline result, Newton equilibrium from x_start (n, 3), {"flat": Distance, "tracked": Distance})``:
    the scene run from flat by the pipeline, and the same (pipeline-built) model's Newton equilibrium
    started from ``x_start`` -- the target surface itself for the direct pattern, the refinement's last
    equilibrium for the refined one: the branch the design tracks (a free sheet with nearly the same metric
    may also buckle into another shape from flat)."""
    from morphsim.solvers.newton import newton

    res = simulate(scene_path, log)
    r = newton(res.assembly.model, x_start, tol=1e-10, max_iter=300)
    d = {"flat": target_distance(tgt, res.x), "tracked": target_distance(tgt, r.x) if r.converged else None}
    for k, v in d.items():
        if v is not None:
            log(f"{label}, from {k}: surface distance max {v.normal_max:.3e} ({100 * v.normal_max / v.diameter:.3f} % of "
                f"the diameter), rms {v.normal_rms:.3e} ({100 * v.normal_rms / v.diameter:.3f} %)")
    if d["tracked"] is None:
        d["tracked"] = d["flat"]
    return res, r.x, d


def _programme(kind, X, F, mat, p0):
    """``(programme, thickness ratio, its start)``: a gel's ``ln s`` per triangle; an LCE's director angle
    and flat sheet (``material.flat: fixed`` keeps the sheet; the median edge is the sheet's unit)."""
    from morphsim.design.adjoint import GelProgramme, LCEProgramme, LCEShapeProgramme

    if kind == "gel":
        return GelProgramme(X, F), np.ones(len(F)), p0
    if mat.get("flat") == "fixed":
        return LCEProgramme(X, F, mat["lambda_par"], mat["lambda_perp"]), None, p0
    edge = float(np.median(np.linalg.norm(X[np.roll(F, -1, axis=1)] - X[F], axis=-1)))
    prog = LCEShapeProgramme(X, F, mat["lambda_par"], mat["lambda_perp"], edge)
    return prog, None, prog.start(p0)


def surface(target, material, name: str = "designed_surface", out_dir: Optional[str] = None, edge: float = 0.05,
            refine_options=None, solver=None, base_dir: str = ".", log=lambda m: None, picture: bool = True):
    """Design, simulate and refine (module docstring).  ``target``: a SurfaceTarget or a target mapping
    (:func:`parse_target`, meshed at ``edge``); ``material``: ``"gel"``, ``"lce"`` or a mapping
    (:func:`parse_material`); ``refine_options``: ``{max_iter, smooth}`` or False."""
    T0 = time.perf_counter()
    timings = {}
    tgt = parse_target(target, edge, base_dir)
    mat = parse_material(material, tgt.diameter)
    timings["target"] = time.perf_counter() - T0
    out_dir = out_dir or os.path.join("out", name)
    os.makedirs(out_dir, exist_ok=True)
    t = time.perf_counter()
    kind = mat["kind"]
    if kind == "gel":
        X, s, rep = direct_gel(tgt, mat)
        p0 = np.log(s)
    else:
        X, p0, rep = direct_lce(tgt, mat)
    timings["direct"] = time.perf_counter() - t
    cells = rep.pop("_cells")
    log(f"direct {kind} pattern: {rep}")
    t = time.perf_counter()
    field_of = (lambda p: np.exp(p)) if kind == "gel" else (lambda p: p)
    scene1 = write_pattern(out_dir, name, X, tgt.F, kind, field_of(p0), mat, solver, f"direct {kind} design: {tgt.text}",
                           cells)
    res1, x1, d1 = _both_branches(scene1, tgt, log, "direct", tgt.V)
    timings["simulate_direct"] = time.perf_counter() - t
    files = {"pattern": os.path.join(out_dir, "pattern.vtu"), "scene": scene1}
    opts = {"max_iter": 40} if refine_options in (None, True) else refine_options
    d2, hist, p, results = None, [], p0, {"direct": res1}
    if opts:
        t = time.perf_counter()
        prog, ratio, z0 = _programme(kind, X, tgt.F, mat, p0)
        bounds = None
        if kind == "gel" and mat["range"] is not None:
            bounds = [tuple(np.log(mat["range"]))] * len(p0)
        start = x1 if d1["tracked"].rms <= d1["flat"].rms else res1.x
        z, x_ref, hist = refine(prog, z0, start, tgt, mat["thickness"], ratio, bounds,
                                opts.get("smooth", SMOOTH[kind]), opts.get("max_iter", 40), log)
        X, p = prog.flat(z), z[:len(p0)]
        timings["refine"] = time.perf_counter() - t
        t = time.perf_counter()
        rdir = os.path.join(out_dir, "refined")
        scene2 = write_pattern(rdir, f"{name}_refined", X, tgt.F, kind, field_of(p), mat, solver,
                               f"refined {kind} design: {tgt.text}")
        res2, _, d2 = _both_branches(scene2, tgt, log, "refined", x_ref)
        results["refined"] = res2
        timings["simulate_refined"] = time.perf_counter() - t
        files.update(refined_pattern=os.path.join(rdir, "pattern.vtu"), refined_scene=scene2)
    des = SurfaceDesign(name=name, target=tgt, material=mat, X=X, p_direct=p0, p=p, direct=rep, distance_direct=d1,
                        distance_refined=d2, history=hist, files=files, timings=timings, results=results)
    t = time.perf_counter()
    write_outputs(des, out_dir, picture)
    timings["outputs"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - T0
    return des


def write_outputs(des: SurfaceDesign, out_dir: str, picture: bool = True):
    """``target.vtu``, ``distance.vtu`` (the last simulation aligned onto the target, point data
    ``point_distance``, ``surface_distance``, ``target``), ``design.png`` and ``design.json``."""
    import meshio

    from morphsim.base.files import json_clean, write_json

    tgt = des.target
    _, d = des.shown()
    F = [("triangle", np.asarray(tgt.F))]
    meshio.write(os.path.join(out_dir, "target.vtu"), meshio.Mesh(tgt.V, F))
    meshio.write(os.path.join(out_dir, "distance.vtu"), meshio.Mesh(
        d.aligned, F, point_data={"point_distance": d.point, "surface_distance": d.surface, "target": tgt.V}))
    des.files.update(target=os.path.join(out_dir, "target.vtu"), distance=os.path.join(out_dir, "distance.vtu"))
    if picture:
        des.files["picture"] = design_picture(des, os.path.join(out_dir, "design.png"))
    des.files["report"] = os.path.join(out_dir, "design.json")
    write_json(des.files["report"], json_clean(des.report()))


def design_picture(des: SurfaceDesign, path: str) -> str:
    """Three panels: the target (grey wireframe) with the simulated sheet overlaid (points coloured by their
    distance to the target surface); the programmed field on the flat sheet; the distance on the flat sheet."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (branch, d), tgt = des.shown(), des.target
    fig = plt.figure(figsize=(13.5, 4.3))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot_trisurf(tgt.V[:, 0], tgt.V[:, 1], tgt.V[:, 2], triangles=tgt.F, color="0.85", alpha=0.35, linewidth=0.1,
                    edgecolor="0.5")
    sc = ax.scatter(d.aligned[:, 0], d.aligned[:, 1], d.aligned[:, 2], c=d.surface, s=1.5, cmap="viridis")
    fig.colorbar(sc, ax=ax, shrink=0.6, label="distance to the target surface")
    ax.set_title(f"{des.name}: target (grey) and simulation (from {branch})\nmax {d.normal_max:.2e} ({100 * d.normal_max / d.diameter:.2f} "
                 f"% of the diameter), rms {d.normal_rms:.2e}", fontsize=8)
    X, F = des.X, tgt.F
    ax2 = fig.add_subplot(1, 3, 2)
    if des.material["kind"] == "gel":
        tp = ax2.tripcolor(X[:, 0], X[:, 1], F, facecolors=np.exp(des.p), cmap="coolwarm")
        fig.colorbar(tp, ax=ax2, label="swelling s")
        ax2.set_title("programmed swelling (refined)" if des.distance_refined else "programmed swelling", fontsize=8)
    else:
        c = X[F].mean(1)
        ax2.triplot(X[:, 0], X[:, 1], F, color="0.85", lw=0.3)
        step = max(1, len(F) // 600)
        ax2.quiver(c[::step, 0], c[::step, 1], np.cos(des.p[::step]), np.sin(des.p[::step]), headwidth=0, headlength=0,
                   headaxislength=0, pivot="middle", scale=40, color="tab:blue")
        ax2.set_title("director on the flat sheet (every %d-th triangle)" % step, fontsize=8)
    ax2.set_aspect("equal")
    ax3 = fig.add_subplot(1, 3, 3)
    tp = ax3.tripcolor(X[:, 0], X[:, 1], F, d.surface, shading="gouraud", cmap="viridis")
    fig.colorbar(tp, ax=ax3, label="distance to the target surface")
    ax3.set_aspect("equal")
    ax3.set_title("distance on the flat sheet", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_file(path: str, out_dir: Optional[str] = None, edge: Optional[float] = None, log=print,
             picture: bool = True, raw=None) -> SurfaceDesign:
    """``morphsim design FILE`` for a design file of this module (module docstring); bad input raises
    DesignError naming the key."""
    from morphsim.base.files import read_yaml

    raw = raw if raw is not None else read_yaml(path, "design file", DesignError)
    for k in raw:
        if k not in SURFACE_KEYS:
            raise DesignError(f"{k}: unknown key; allowed keys: {', '.join(SURFACE_KEYS)}")
    for k in ("name", "material", "target"):
        if k not in raw:
            raise DesignError(f"{k}: missing (required); allowed keys: {', '.join(SURFACE_KEYS)}")
    e = edge if edge is not None else (raw.get("mesh") or {}).get("edge", 0.05)
    ref = raw.get("refine", True)
    if ref is not True and ref is not False and not isinstance(ref, dict):
        raise DesignError(f"refine = {ref!r}: allowed true, false or {{max_iter: N, smooth: W}}")
    return surface(raw["target"], raw["material"], name=raw["name"], out_dir=out_dir or os.path.join("out", raw["name"]),
                   edge=e, refine_options=ref, solver=raw.get("solver"), base_dir=os.path.dirname(os.path.abspath(path)),
                   log=log, picture=picture)
