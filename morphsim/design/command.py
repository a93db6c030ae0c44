"""``morphsim design FILE``: design a pattern for a target, write the designed scene, run it and report how
far the simulated sheet is from the target (issue 13).

FILE is either a **design file** (``scenes/design/*.yaml``)::

    design: surface                       # or crease
    name: designed_sphere
    material: {lambda_par: 0.85, thickness: 0.005}
    target: {sphere: {radius: 1.5}}       # surface: any target of morphsim.theory.targets.parse_target
    disc: 0.8                             # reference disc radius (default: min(1, 0.9 x the reachable radius))
    mesh: {edge: 0.02}
    solver: {...}                         # optional, passed to the scene

    design: crease
    target: {total: -0.6, half_length: 0.6}     # or {profile: [[y, dOmega/dl], ...], half_length: 0.6}
    spacing: 0.4                                # half the distance of the centres; null: free
    cones_only: true
    disc: 1.0

or a **scene file** with ``kind: designed`` patterns.  Written to ``--out`` (default ``out/<name>``): the
scene (``<name>.yaml``), ``final.vtu`` and ``summary.json`` of the run, ``design.json`` (the numbers) and
``design.png`` (target and result overlaid).

Surfaces: distance between the simulated vertices and the target surface after the best rigid alignment
(:func:`morphsim.validation.targets.surface_distance`; for a sphere ``| |x - c| - R |``), every vertex and those outside
the blunted zones.  Creases: measured total curvature (angle deficits in the crease strip,
:func:`morphsim.validation.targets.measured_total`) against the target.

Exit status: 0 ran and converged, 1 did not converge, 2 bad input (the message names the key).
"""
from __future__ import annotations

import os
import sys
from typing import Optional

import numpy as np

__all__ = ["DESIGN_KEYS", "load_design", "run_design", "report_json", "add_arguments", "main"]

DESIGN_KEYS = ("design", "name", "description", "material", "target", "disc", "mesh", "solver", "spacing",
               "cones_only", "center")


def _error(msg):
    from morphsim.base.errors import SceneError

    return SceneError(msg)


def _surface_scene(raw: dict) -> dict:
    from morphsim.theory.targets import revolution
    from morphsim.base.errors import DesignError
    from morphsim.theory.patterns import LCE

    mat = raw["material"]
    if not isinstance(mat, dict) or "lambda_par" not in mat:
        raise _error(f"material = {mat!r}: expected a mapping with lambda_par (and thickness)")
    try:
        lce = LCE(mat["lambda_par"], mat.get("lambda_perp"))
    except ValueError as exc:
        raise _error(f"material.{exc}") from None
    center = raw.get("center", [0.0, 0.0])
    try:
        d = revolution(raw["target"], lce, center=tuple(center), path="target")
    except DesignError as exc:
        raise _error(str(exc)) from None
    disc = raw.get("disc")
    if disc is None:
        disc = float(f"{min(1.0, 0.9 * d.reachable_radius):.3g}")
    elif isinstance(disc, bool) or not isinstance(disc, (int, float)) or not disc > 0:
        raise _error(f"disc = {disc!r}: expected a reference disc radius > 0")
    if disc > d.reachable_radius:
        raise _error(f"target: {d.text} is reachable out to reference radius {d.reachable_radius:.4g}, {d.limit}; "
                     f"disc = {disc:g} exceeds it: give disc <= {d.reachable_radius:.4g} (or leave it out: "
                     f"{min(1.0, 0.9 * d.reachable_radius):.3g})")
    return {"name": raw["name"], "description": raw.get("description", f"designed: {d.text}"),
            "material": mat, "domain": {"disc": {"radius": float(disc), "center": list(center)}},
            "mesh": raw.get("mesh", {"edge": 0.02}),
            "patterns": {"A": {"kind": "designed", "center": list(center), "target": raw["target"], "buckle": "up"}},
            "solver": raw.get("solver", {"precision": "f64"}), "output": {"record": False}}


def _crease_design(raw: dict):
    from morphsim.base.errors import CreaseDesignError
    from morphsim.theory.crease_design import crease
    from morphsim.theory.patterns import LCE

    mat = raw["material"]
    t = raw["target"]
    if not isinstance(t, dict) or ("total" in t) == ("profile" in t):
        raise _error(f"target = {t!r}: a crease design takes {{total: RADIANS}} or {{profile: [[y, dOmega/dl], ...]}} "
                     "(and optionally half_length)")
    for k in t:
        if k not in ("total", "profile", "half_length"):
            raise _error(f"target.{k}: unknown key; allowed keys: total, profile, half_length")
    try:
        lce = LCE(mat["lambda_par"], mat.get("lambda_perp"))
        return crease(lce, total=t.get("total"), profile=t.get("profile"), half_length=t.get("half_length", 0.6),
                      spacing=raw.get("spacing", 0.4), cones_only=raw.get("cones_only", True), path="target")
    except CreaseDesignError as exc:
        raise _error(str(exc)) from None
    except (ValueError, KeyError, TypeError) as exc:
        raise _error(f"material or target: {exc}") from None


def load_design(path: str):
    """``(kind, scene mapping, crease design or None, raw)`` of a design file or a scene with designed patterns.
    Raises :class:`~morphsim.SceneError` naming the key."""
    from morphsim.base.errors import SceneError
    from morphsim.base.files import read_yaml

    raw = read_yaml(path, "design file", SceneError)
    if not isinstance(raw, dict):
        raise _error(f"design file = {path!r}: expected a mapping (design: surface | crease, ...)")
    if "patterns" in raw:                                  # a scene file
        pats = [p for p in (raw["patterns"] or {}).values() if isinstance(p, dict)]
        mats = [raw.get("material")] + [p.get("material") for p in pats]
        if "designed" not in [p.get("kind") for p in pats] and not any(
                isinstance(m, dict) and isinstance(m.get("swelling"), dict) for m in mats):
            raise _error(f"design file = {path!r}: a scene without kind: designed patterns or a designed gel swelling; allowed: a "
                         "design file (design: surface | crease) or a scene with a designed pattern")
        return "surface", raw, None, raw
    for k in raw:
        if k not in DESIGN_KEYS:
            raise _error(f"{k}: unknown key; allowed keys: {', '.join(DESIGN_KEYS)}")
    for k in ("design", "name", "material", "target"):
        if k not in raw:
            raise _error(f"{k}: missing (required); allowed keys: {', '.join(DESIGN_KEYS)}")
    kind = raw["design"]
    if kind not in ("surface", "crease"):
        raise _error(f"design = {kind!r}: allowed: surface, crease")
    if kind == "surface":
        for k in ("spacing", "cones_only"):
            if k in raw:
                raise _error(f"{k}: not used by design: surface (a crease key)")
        return kind, _surface_scene(raw), None, raw
    d = _crease_design(raw)
    m = raw["material"]
    disc = raw.get("disc", 1.0)
    scene = d.scene(raw["name"], disc_radius=disc, edge=(raw.get("mesh") or {}).get("edge", 0.02),
                    thickness=m.get("thickness", 0.005), solver=raw.get("solver"))
    scene["material"] = dict(m)
    scene["description"] = raw.get("description", f"designed crease: {d.why}")
    return kind, scene, d, raw


# ----------------------------------------------------------------------------------------------
# run and compare
# ----------------------------------------------------------------------------------------------
def surface_report(scene, res, design) -> dict:
    """The numbers of a designed surface against its simulation (all vertices and outside the blunted
    zones)."""
    from morphsim.validation.targets import surface_distance
    from morphsim.validation.references import outside_vertices

    asm = res.assembly
    R = design.profile.sphere_radius
    out = {"target": design.text, "reachable_radius": design.reachable_radius, "limit": design.limit}
    for label, mask in (("all", None), ("outside_blunted", outside_vertices(asm))):
        sd = surface_distance(design, asm.model.X, res.x, mask, sphere_radius=R)
        out[label] = {"surface_max": sd.normal_max, "surface_rms": sd.normal_rms, "point_rms": sd.rms,
                      "point_max": sd.max, "vertices": sd.vertices}
        if label == "all":
            out["_aligned"] = sd
    return out


def crease_report(res, design) -> dict:
    from morphsim.validation.targets import measured_total

    m = measured_total(res.assembly, res.x, design)
    return {"alpha": design.alpha, "spacing": design.spacing, "half_length": design.half_length,
            "target_total": design.target, "design_total": design.total, "reachable": list(design.reachable),
            "why": design.why, "residual": design.residual,
            "measured_total": m.measured, "predicted_total_same_bins": m.predicted, "target_same_bins": m.target,
            "span": [m.y0, m.y1], "bins": m.bins, "relative_error": m.relative_error, "_m": m}


def run_design(path: str, out_dir: Optional[str] = None, edge: Optional[float] = None, log=print,
               picture: bool = True) -> dict:
    """Design, write the scene, run it, compare; returns the report (also written as ``design.json``)."""
    import yaml

    from morphsim.pipeline.run import run_scene
    from morphsim.scene.parse import load_scene

    any_surface = _any_surface(path, out_dir, edge, log, picture)   # design: surface of a mesh or height target
    if any_surface is not None:
        return any_surface
    kind, scene_raw, crease_d, raw = load_design(path)
    name = scene_raw["name"]
    out_dir = out_dir or os.path.join("out", name)
    os.makedirs(out_dir, exist_ok=True)
    if edge is not None:
        scene_raw = dict(scene_raw, mesh=dict(scene_raw.get("mesh") or {}, edge=edge))
    scene = load_scene(dict(scene_raw, output=dict(scene_raw.get("output") or {}, dir=out_dir)))
    scene_file = os.path.join(out_dir, f"{name}.yaml")
    with open(scene_file, "w", encoding="utf-8") as fh:
        fh.write(f"# Written by morphsim design {path}\n# {scene.description}\n")
        yaml.safe_dump({k: v for k, v in scene_raw.items() if k != "output"}, fh, sort_keys=False)
    log(f"design {name!r} ({kind}): scene written to {scene_file}")
    res = run_scene(scene, out_dir=out_dir, record=False)
    s = res.summary
    report = {"name": name, "kind": kind, "file": path, "scene": scene_file, "converged": s["converged"],
              "wall_s": s["wall_s"], "triangles": s["triangles"], "edge": scene.edge,
              "thickness": scene.material.thickness, "strain_p95_outside": s["strain"]["outside"]["p95"]}
    if kind == "surface":
        from morphsim.scene.designed import pattern_design

        designed = [pattern_design(p) for p in scene.patterns.values() if pattern_design(p) is not None]
        reps = [surface_report(scene, res, d) for d in designed]
        report["surfaces"] = reps
        if picture:
            report["picture"] = surface_picture(res, designed[0], reps[0], os.path.join(out_dir, "design.png"), name)
    else:
        rep = crease_report(res, crease_d)
        report["crease"] = rep
        if picture:
            report["picture"] = crease_picture(res, crease_d, rep, os.path.join(out_dir, "design.png"), name)
    from morphsim.base.files import write_json

    write_json(os.path.join(out_dir, "design.json"), report_json(report))
    return report


def _any_surface(path, out_dir, edge, log, picture):
    """The report of a ``design: surface`` file with a ``{mesh: FILE}`` or ``{height: EXPR}`` target
    (:func:`morphsim.design.surface_design.run_file`, issue 20), or None for any other file."""
    from morphsim.base.errors import DesignError, SceneError
    from morphsim.base.files import read_yaml
    from morphsim.design.surface_design import is_surface_file, run_file

    raw = read_yaml(path, "design file", SceneError)
    if not is_surface_file(raw):
        return None
    try:
        des = run_file(path, out_dir, edge, log, picture, raw)
    except DesignError as exc:
        raise SceneError(str(exc)) from None
    rep = des.report()
    runs = [r.summary for r in des.results.values()]
    rep.update(kind="any_surface", file=path, converged=all(r["converged"] for r in runs))
    return rep


def report_json(report):
    """A design report as JSON values: the keys starting with ``_`` (the aligned surfaces, the measured
    profile: objects for the pictures) left out, NumPy values as Python ones, non-finite floats as None."""
    from morphsim.base.files import json_clean

    def strip(o):
        if isinstance(o, dict):
            return {k: strip(v) for k, v in o.items() if not str(k).startswith("_")}
        if isinstance(o, (list, tuple)):
            return [strip(v) for v in o]
        if isinstance(o, np.ndarray):
            return o.tolist()
        return o

    return json_clean(strip(report))


# ----------------------------------------------------------------------------------------------
# pictures
# ----------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def surface_picture(res, design, rep, path, title=""):
    """Left: the meridian -- every simulated vertex in the target's frame (distance from the axis against
    height) over the target profile; right: the distance to the target surface on the reference disc."""
    plt = _plt()
    sd = rep["_aligned"]
    asm = res.assembly
    X, x = asm.model.X, res.x
    exact = design.target_map(X)
    # the simulation in the target's frame: the isometry taking the aligned target back onto the target
    # (improper when the mirror image was the closer one)
    from morphsim.geometry.align import rigid_align

    R, t, _ = rigid_align(sd.aligned, exact, allow_reflection=True)
    xs = x @ R.T + t
    prof = design.profile
    from morphsim.validation.targets import center_of as center_of

    tt = np.linspace(0.0, float(design.t_of_r(np.array([np.hypot(*(X - center_of(design)).T).max()]))[0]), 400)
    fig, ax = plt.subplots(1, 2, figsize=(10.0, 4.2))
    rad = np.hypot(xs[:, 0], xs[:, 1])
    ax[0].plot(rad, xs[:, 2], ".", ms=1.0, color="tab:red", alpha=0.35, label="simulation (every vertex)")
    ax[0].plot(prof.f(tt), prof.z(tt), "-", color="k", lw=1.2, label=f"target: {prof.text}")
    ax[0].plot(-prof.f(tt), prof.z(tt), "-", color="k", lw=1.2)
    ax[0].plot(-rad, xs[:, 2], ".", ms=1.0, color="tab:red", alpha=0.35)
    ax[0].set_aspect("equal")
    zr = float(np.ptp(xs[:, 2]))
    ax[0].set_ylim(float(xs[:, 2].min()) - 1.2 * zr - 0.05, float(xs[:, 2].max()) + 0.2 * zr + 0.05)
    ax[0].set_xlabel("distance from the axis")
    ax[0].set_ylabel("height")
    a = rep["all"]
    ax[0].set_title(f"{title}: meridian, max distance {a['surface_max']:.2g}, rms {a['surface_rms']:.2g}", fontsize=9)
    ax[0].legend(fontsize=7, loc="lower center")
    # distance of each vertex to its target point, on the reference sheet
    e = np.linalg.norm(sd.aligned - x, axis=1)
    tri = ax[1].tripcolor(X[:, 0], X[:, 1], asm.model.T, e, shading="gouraud", cmap="viridis")
    fig.colorbar(tri, ax=ax[1], label="|simulated - target point| after alignment")
    ax[1].set_aspect("equal")
    ax[1].set_title(f"reference disc: point-to-point distance (rms {a['point_rms']:.2g})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def crease_picture(res, design, rep, path, title=""):
    """The crease curvature along the interface: binned angle deficits of the simulation against the
    designed pair's crease_gc, and the target total on the span."""
    plt = _plt()
    m = rep["_m"]
    cp = m.profile
    P = np.asarray(res.assembly.interfaces[0].points, float)
    P = P[np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-12]]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    yb = np.interp(cp.l, arc, P[:, 1])
    y = np.linspace(P[:, 1].min(), P[:, 1].max(), 400)
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4.0), gridspec_kw={"width_ratios": [1.4, 1]})
    ax[0].plot(y, design.profile(y), "-", color="k", lw=1.2, label=f"designed pair: crease_gc (alpha {design.alpha:.4f})")
    ax[0].plot(yb[cp.used], cp.predicted[cp.used], "o", mfc="none", color="k", ms=4, label="crease_gc, bin means")
    ax[0].plot(yb[cp.used], cp.measured[cp.used], "s", color="tab:red", ms=4, label="simulation (angle deficits per bin)")
    ax[0].axvspan(m.y0, m.y1, color="0.9", zorder=0, label=f"target span |y| <= {design.half_length:g}")
    ax[0].axhline(0, color="0.6", lw=0.6)
    ax[0].set_xlabel("y along the interface x = 0")
    ax[0].set_ylabel("dOmega/dl (per reference length)")
    tgt = design.target if design.target is not None else design.total
    ax[0].set_title(f"{title}: total on the span: target {tgt:.3f}, simulated {m.measured:.3f} rad "
                    f"({100 * m.relative_error:.1f} %)", fontsize=9)
    ax[0].legend(fontsize=7)
    asm = res.assembly
    X, z = asm.model.X, res.x[:, 2] - res.x[:, 2].min()
    tri = ax[1].tripcolor(X[:, 0], X[:, 1], asm.model.T, z, shading="gouraud", cmap="viridis")
    fig.colorbar(tri, ax=ax[1], label="simulated height")
    ax[1].plot(P[:, 0], P[:, 1], "-", color="tab:red", lw=1.2, label="interface (crease)")
    for c in asm.centers:
        ax[1].plot(*c, "k+", ms=8)
    ax[1].set_aspect("equal")
    ax[1].legend(fontsize=7, loc="lower right")
    ax[1].set_title("reference disc: height of the simulated sheet (centres +)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------------------------
# command line
# ----------------------------------------------------------------------------------------------
def add_arguments(p):
    p.add_argument("file", help="design file (scenes/design/*.yaml) or a scene with kind: designed patterns")
    p.add_argument("--out", help="output folder (default out/<name>)")
    p.add_argument("--edge", type=float, help="mesh.edge override")
    p.add_argument("--no-picture", action="store_true", help="do not draw design.png")


def _print_any_surface(r):
    def line(label, d):
        print(f"  {label}: distance to the target surface max {d['surface_max']:.3e} ({100 * d['surface_max_fraction']:.3f} % "
              f"of the diameter {d['diameter']:.4g}), rms {d['surface_rms']:.3e} ({100 * d['surface_rms_fraction']:.3f} %); "
              f"point-to-point max {d['point_max']:.3e}, rms {d['point_rms']:.3e}")

    print(f"{r['name']}: {r['material']['kind']} pattern for {r['target']} ({r['triangles']} triangles): "
          f"{'converged' if r['converged'] else 'NOT converged'}")
    print(f"  direct method: {', '.join(f'{k} {v:.4g}' if isinstance(v, float) else f'{k} {v}' for k, v in r['direct'].items())}")
    for b, d in r["distance_direct"].items():
        line(f"direct, from {b}", d)
    for b, d in r.get("distance_refined", {}).items():
        line(f"refined ({r['refinement_evaluations']} adjoint evaluations), from {b}", d)
    print("  time per phase: " + ", ".join(f"{k} {v:.2f} s" for k, v in r["timings_s"].items()))
    print(f"  outputs: {', '.join(str(v) for v in r['files'].values())}")


def _print_report(r):
    if r.get("kind") == "any_surface":
        return _print_any_surface(r)
    print(f"{r['name']}: {'converged' if r['converged'] else 'NOT converged'} in {r['wall_s']:.1f} s, "
          f"{r['triangles']} triangles (edge {r['edge']:g}, h {r['thickness']:g}); strain p95 outside the blunted "
          f"zones {r['strain_p95_outside']:.2e}")
    for s in r.get("surfaces", []):
        a, o = s["all"], s["outside_blunted"]
        print(f"  target: {s['target']}; reachable out to r = {s['reachable_radius']:.4g}")
        print(f"  distance to the target surface after rigid alignment: max {a['surface_max']:.3e}, rms "
              f"{a['surface_rms']:.3e} (outside the blunted zones: max {o['surface_max']:.3e}); point-to-point rms "
              f"{a['point_rms']:.3e}, max {a['point_max']:.3e}")
    if "crease" in r:
        c = r["crease"]
        print(f"  designed pair: alpha +-{c['alpha']:.6f} at (-+{c['spacing']:g}, 0); {c['why']}")
        print(f"  crease curvature on y in [{c['span'][0]:.3g}, {c['span'][1]:.3g}] ({c['bins']} bins): measured "
              f"{c['measured_total']:.4f} rad against the target {c['target_same_bins']:.4f} "
              f"({100 * c['relative_error']:.1f} %); crease_gc over the same bins {c['predicted_total_same_bins']:.4f}")
    if r.get("picture"):
        print(f"  picture: {r['picture']}")
    print(f"  outputs in {os.path.dirname(r['scene'])}/: {os.path.basename(r['scene'])}, final.vtu, summary.json, "
          "design.json")


def main(args) -> int:
    """``morphsim design`` for parsed :func:`add_arguments` options (bad input raises ``SceneError``: the
    command line reports it, exit status 2)."""
    from morphsim.base.errors import SceneError
    from morphsim.io.examples import resolve

    path = resolve(args.file, "design file", SceneError)
    r = run_design(path, out_dir=args.out, edge=args.edge, picture=not args.no_picture,
                   log=lambda m: print(f"morphsim: {m}", file=sys.stderr, flush=True))
    _print_report(r)
    return 0 if r["converged"] else 1
