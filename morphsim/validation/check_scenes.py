"""The validation table: run scenes and compare each with what the theory predicts
(``morphsim check-scenes [NAMES...] [--edge E]``; ``tools/validate_scenes.py`` writes the shipped
``docs/validation.md`` with it).

Per scene (every ``*.yaml`` of the scenes folder, or those named): converged, steps, wall seconds,
triangles; the strain outside the blunted zones (rms / p95 / max; the paper's supplement: <~ 0.003 away
from tips and creases); the branch (:func:`morphsim.validation.references.centre_branches`); and where the scene has
one, the exact reference (:mod:`morphsim.validation.references`: cone, twisted cone, two-cone isometry) and the crease
curvature of every interface against ``crease_gc``.  Writes a Markdown table with a section per scene and
the same numbers as JSON; for the fig. 9 scenes a side-by-side PNG (crease curvature and surface).

Distances are in the scene's length unit (disc radius 1), angles in degrees in the report.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import time
from typing import List, Optional

import numpy as np
from morphsim.viz.crease import fig9_plot
from morphsim.viz.crease import crease_text, fmt

__all__ = ["FIG9", "scene_paths", "load", "analyse", "run_one", "write_reports", "machine", "add_arguments",
           "run", "main"]

#: scenes whose crease curvature the paper computes (fig. 9): a PNG each next to the report
FIG9 = ("flat_spirals_twinning", "spirals_pm125_twinning", "spirals_identical_continuous")


# ----------------------------------------------------------------------------------------------
# scenes
# ----------------------------------------------------------------------------------------------
def default_scenes_dir() -> str:
    """``./scenes`` when it exists, else the shipped examples (:data:`morphsim.io.examples.EXAMPLES_DIR`: the
    checkout's ``scenes/``, or the installed copy)."""
    from morphsim.io.examples import EXAMPLES_DIR

    here = os.path.join(os.getcwd(), "scenes")
    return here if os.path.isdir(here) else EXAMPLES_DIR


def scene_paths(names=None, scenes_dir: Optional[str] = None) -> List[str]:
    """Paths of the scene files: every ``*.yaml`` of ``scenes_dir``, or those named (a file, a name in
    ``scenes_dir`` with or without ``.yaml``, or a shipped example's name).  An unknown name raises ``SceneError``."""
    from morphsim.base.errors import SceneError
    from morphsim.io.examples import example_path

    scenes_dir = scenes_dir or default_scenes_dir()
    if not names:
        if not os.path.isdir(scenes_dir):
            raise SceneError(f"scenes folder = {scenes_dir!r}: not found; allowed: a folder of scene files (YAML)")
        return sorted(os.path.join(scenes_dir, f) for f in os.listdir(scenes_dir) if f.endswith(".yaml"))
    out = []
    for i, n in enumerate(names):
        p = n if os.path.isfile(n) else os.path.join(scenes_dir, n if n.endswith(".yaml") else n + ".yaml")
        if not os.path.isfile(p):
            p = example_path(n) or p
        if not os.path.isfile(p):
            raise SceneError(f"scenes[{i}] = {n!r}: no such scene (looked for {p}); allowed: a scene file, a "
                             f"name in {scenes_dir} or a shipped example (morphsim examples)")
        out.append(p)
    return out


def load(path: str, edge: Optional[float] = None, backend: Optional[str] = None, solver: Optional[dict] = None,
         out_dir: Optional[str] = None):
    """Load a scene file, optionally with another ``mesh.edge``, backend, solver settings and output folder
    (the thickness and everything else unchanged; a sheet from ``mesh.file`` keeps the file's mesh)."""
    from morphsim.base.errors import SceneError
    from morphsim.base.files import read_yaml
    from morphsim.scene.parse import parse_scene

    raw = read_yaml(path, "scene file", SceneError)
    if not isinstance(raw, dict) or not isinstance(raw.get("mesh"), dict):
        return parse_scene(raw, path)               # the scene's own message for what is missing
    if edge is not None and "file" not in raw["mesh"]:
        raw["mesh"]["edge"] = float(edge)
    sv = dict(raw.get("solver") or {})
    if backend is not None:
        sv["backend"] = backend
    sv.update(solver or {})
    raw["solver"] = sv
    if out_dir is not None:
        raw["output"] = dict(raw.get("output") or {}, dir=out_dir)
    return parse_scene(raw, path)


def scene_header(path: str) -> str:
    """The leading comment block of a scene file (its description), as one paragraph."""
    lines = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            lines.append(line[1:].strip())
    return " ".join(lines)


# ----------------------------------------------------------------------------------------------
# analysis of one state
# ----------------------------------------------------------------------------------------------
def _record(obj):
    return dataclasses.asdict(obj) if obj is not None else None


def analyse(asm, x, summary: Optional[dict] = None, crease: bool = True) -> dict:
    """Every check of :mod:`morphsim.validation.references` that applies to the deformed state ``x`` of an assembled
    scene, as one record: ``strain_outside`` / ``strain_all``, ``branches``, and where they apply
    ``cone``, ``two_cone``, ``twisted_cone`` and ``crease`` (one entry per interface); with the run's
    ``summary`` also converged, steps, wall_s, reason, residual, backend, device."""
    from morphsim.validation import references as v
    from morphsim.validation.crease import crease_profiles

    ev = asm.evaluate(x)
    vmask = v.outside_vertices(asm, ev["mask"])
    res = {"scene": asm.scene.name, "edge": asm.scene.edge, "thickness": asm.scene.material.thickness,
           "triangles": int(asm.model.n_triangles), "strain_outside": ev["summary"]["outside"],
           "strain_all": ev["summary"]["all"], "interface_mismatch_max": float(asm.programmed.interface.max),
           "branches": [dataclasses.asdict(b) for b in v.centre_branches(asm, x)]}
    if summary is not None:
        for k in ("converged", "steps", "wall_s", "reason", "residual", "backend", "device"):
            res[k] = summary.get(k)
    for key, check in (("cone", v.cone_check), ("two_cone", v.two_cone_check), ("twisted_cone", v.twisted_cone_check),
                       ("designed", v.designed_check)):
        r = _record(check(asm, x, vmask))
        if r is not None:
            res[key] = r
    if crease:
        res["crease"] = [dataclasses.asdict(c) for c in crease_profiles(asm, x)]
    return res


# ----------------------------------------------------------------------------------------------
# running and reading back
# ----------------------------------------------------------------------------------------------
def read_result(scene, out_dir: str):
    """Assemble ``scene`` and read ``final.vtu`` / ``summary.json`` of an earlier run from ``out_dir``:
    ``(asm, x, summary)``, or None when absent or not on the same mesh."""
    import meshio

    from morphsim.pipeline.assemble import assemble

    vtu, sj = os.path.join(out_dir, "final.vtu"), os.path.join(out_dir, "summary.json")
    if not (os.path.isfile(vtu) and os.path.isfile(sj)):
        return None
    with open(sj, encoding="utf-8") as fh:
        summary = json.load(fh)
    if summary.get("edge") is not None and not math.isclose(summary["edge"], scene.edge, rel_tol=1e-9):
        return None
    asm = assemble(scene)
    m = meshio.read(vtu)
    if m.points.shape[0] != asm.model.n_vertices or not np.allclose(m.point_data["reference"][:, :2], asm.model.X):
        return None
    return asm, np.asarray(m.points, float), summary


def run_one(path: str, edge=None, backend=None, record=False, reuse=False, log=print, solver=None,
            out_root: str = "out", scene=None):
    """Run (or with ``reuse`` read back) one scene and analyse it: ``(record dict, asm, x)``.  Outputs go to
    the scene's ``output.dir`` (default ``out/<name>``), with an ``edge`` override to
    ``<out_root>/coarse-<edge>/<name>`` (so that a coarse look does not overwrite the shipped outputs);
    relative folders are taken from the parent of ``out_root``.  ``scene``: ``path`` already loaded with
    these settings."""
    from morphsim.pipeline.run import run_scene

    scene = scene if scene is not None else load(path, edge=edge, backend=backend, solver=solver)
    base = os.path.dirname(os.path.abspath(out_root))
    out_dir = scene.output["dir"] if edge is None else os.path.join(out_root, f"coarse-{edge:g}", scene.name)
    out_dir = out_dir if os.path.isabs(out_dir) else os.path.join(base, out_dir)
    got = read_result(scene, out_dir) if reuse else None
    if got is None:
        log(f"[{scene.name}] running (edge {scene.edge}, {scene.solver['backend']}) ...")
        r = run_scene(scene, out_dir=out_dir, record=record)
        asm, x, summary = r.assembly, r.x, r.summary
    else:
        asm, x, summary = got
        log(f"[{scene.name}] reusing {out_dir}/final.vtu")
    res = analyse(asm, x, summary)
    res["file"] = os.path.relpath(path, base)
    res["header"] = scene_header(path)
    res["out_dir"] = out_dir
    res["stages"] = [{"s": st["s"], "vtu": st.get("vtu"), "converged": st.get("converged")}
                     for st in summary.get("stages") or []]
    return res, asm, x










# ----------------------------------------------------------------------------------------------
# reports
# ----------------------------------------------------------------------------------------------
def machine() -> str:
    """The CPU's model name and core count, for the reports' notes."""
    from morphsim.base.machine import cpu_name

    name = cpu_name()
    return f"{name}, {os.cpu_count()} CPU cores (shared)"




def record_json(obj):
    """A record of :func:`analyse` (or a list of them) as JSON values: the dense crease profiles (``dense_l``,
    ``dense_f``) left out, arrays as lists, NumPy values as Python ones, non-finite floats as None."""
    from morphsim.base.files import json_clean

    def strip(o):
        if isinstance(o, dict):
            return {k: strip(v) for k, v in o.items() if k not in ("dense_l", "dense_f")}
        if isinstance(o, (list, tuple)):
            return [strip(v) for v in o]
        if isinstance(o, np.ndarray):
            return strip(o.tolist())
        return o

    return json_clean(strip(obj))




def exact_rms(r) -> Optional[float]:
    """The record's distance to its exact reference (two-cone, cone, twisted cone, designed target), or None."""
    for k in ("two_cone", "cone", "twisted_cone", "designed"):
        if k in r:
            return r[k]["shape_rms"]
    return None




def branch_text(res) -> str:
    """The record's branches, e.g. ``A@(-0.4,0): up/peak, B@(0.4,0): up/peak (covered by A)``."""
    return ", ".join(f"{b['pattern']}@({b['center'][0]:.2g},{b['center'][1]:.2g}): {b['side']}/{b['local']}"
                     + ("" if b["region"] == b["pattern"] or b["pattern"] == "junction" else " (on the interface)"
                        if b["region"] == "interface" else f" (covered by {b['region']})")
                     for b in res.get("branches", []))


def _cell(text: str) -> str:
    """``text`` on one line of a Markdown table cell."""
    return " ".join(str(text).split()).replace("|", "\\|")


def table_rows(results: List[dict]) -> List[str]:
    """The Markdown summary table, one row per record."""
    rows = ["| scene | conv. | steps | wall s | tris | strain rms | p95 | max | exact shape RMS | cone angle err (deg) "
            "| crease L2 rel | branch |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        if r.get("failed"):
            rows.append(f"| {r['scene']} | FAILED | – | – | – | – | – | – | – | – | – | {_cell(r['error'])} |")
            continue
        so = r["strain_outside"]
        shape_s = fmt(exact_rms(r))
        if "two_cone" in r:
            shape_s += f" ({r['two_cone']['family']}, {r['two_cone']['relative']})"
        if "designed" in r:
            shape_s += f" (to the target; surface max {r['designed']['surface_max']:.2g})"
        ang = r.get("cone", r.get("twisted_cone", {})).get("half_angle_error_deg")
        cr = "; ".join(crease_text(c) for c in r.get("crease", []))
        rows.append(f"| {r['scene']} | {'yes' if r.get('converged') else 'NO'} | {r.get('steps')} | "
                    f"{fmt(r.get('wall_s'), '{:.0f}')} | {r['triangles']} | {fmt(so['rms'], '{:.2e}')} | "
                    f"{fmt(so['p95'], '{:.2e}')} | {fmt(so['max'], '{:.2e}')} | {shape_s} | {fmt(ang, '{:+.2f}')} | "
                    f"{cr or '–'} | {branch_text(r)} |")
    return rows


def _crease_line(c) -> str:
    c = dict({"rms_abs": None, "pred_rms": None, "programmed_vs_crease_gc_l2": None, "closed_form_max_rel": None,
              "paper_sign_l2_rel": None}, **c)
    return (f"* interface {c['interface']} ({c['family']}, {c['left']} on the left): crease L2 rel "
            f"{fmt(c['l2_rel'], '{:.3f}')}, rms error {fmt(c['rms_abs'], '{:.3f}')} (prediction rms "
            f"{fmt(c['pred_rms'], '{:.3f}')}) over {c['bins_used']} bins of {c['bin']:.3f}; total over them measured "
            f"{c['total_measured']:+.3f} vs predicted {c['total_predicted']:+.3f} rad; strip {c['strip']:.3f}; side "
            f"agreement {c['side_agreement']:.2f}; programmed metric's crease deficits vs crease_gc L2 "
            f"{fmt(c['programmed_vs_crease_gc_l2'], '{:.3f}')}"
            + ("" if c["paper_sign_l2_rel"] is None else
               f"; with eq. 4.5's printed -xi' sign: L2 rel {c['paper_sign_l2_rel']:.3f}")
            + ("" if c["closed_form_max_rel"] is None else
               f"; crease_gc vs closed form (eq. 4.9/4.10) max rel diff {c['closed_form_max_rel']:.1e}"))


def scene_section(r: dict) -> List[str]:
    """The Markdown section of one record: its header, exact references, creases and branches."""
    text = [f"## {r['scene']}", "", f"`{r.get('file', '')}` — {r.get('header', '')}", ""]
    if r.get("failed"):
        return text + [f"* FAILED: {_cell(r['error'])}", ""]
    if "cone" in r:
        c = r["cone"]
        text.append(f"* cone half-angle {c['half_angle_deg']:.2f} deg (exact {c['exact_deg']:.2f}; rings from r = "
                    f"{c['r_min']:.2f}), shape RMS {c['shape_rms']:.2e}")
    if "twisted_cone" in r:
        c = r["twisted_cone"]
        text.append(f"* twisted cone (each region its own cone, unrotated circle r0 = {c['r0']:.2f}, twist constants "
                    f"b = {c['twist_b'][0]:+.4f} / {c['twist_b'][1]:+.4f}): shape RMS {c['shape_rms']:.2e} (against "
                    f"region A's cone everywhere, no twist jump: {c['single_cone_rms']:.2e}); half-angle "
                    f"{c['half_angle_deg']:.2f} deg (exact {c['exact_deg']:.2f})")
    if "two_cone" in r:
        t = r["two_cone"]
        cands = ", ".join(f"{k}: {fmt(v['shape_rms'])}" if "shape_rms" in v else f"{k}: no placement"
                          for k, v in t["candidates"].items())
        text.append(f"* two-cone isometry ({t['family']}; every centre assignment and up choice): {cands}; kept "
                    f"{t['branch']} ({t['relative']})")
    text += [_crease_line(c) for c in r.get("crease", [])]
    if r.get("png"):
        text.append(f"\n![{r['scene']} crease]({os.path.basename(r['png'])})")
    heights = ", ".join(f"{b['pattern']} {b['height']:+.3f} / {b['local_height']:+.4f}" for b in r.get("branches", []))
    text += [f"* branch: {branch_text(r)} (height above the rim plane / against its ring: {heights})", ""]
    return text


DEFINITIONS = (
    "Strain: the paper's measure (rms of the principal strains relative to the programmed metric) over "
    "triangles outside the blunted zones (10 thicknesses from centres and interfaces).  Exact shape RMS: "
    "distance to the exact isometry after the best rigid alignment (mirror tried), vertices outside the blunted "
    "zones, in units of the disc radius; two-cone scenes: the closest of every centre assignment and up choice; "
    "designed scenes (`kind: designed`, a designed gel swelling): to the target surface (`morphsim.validation.targets."
    "surface_distance`), with the largest distance to the target surface.  "
    "Cone angle: rings from r = max(0.2, 12 h).  Crease L2 rel (`morphsim.validation.crease.crease_profile`): angle "
    "deficits within a strip of max(10 h, 3 edge) of the interface, binned in bins of max(0.1, 3 edge), against "
    "`crease_gc` (plus the strip's smooth curvature), length-weighted L2 over the bins whose strip lies inside "
    "the domain and outside the blunted tips (one value per interface; an absolute rms where the prediction is "
    "~0).  Branch: per pattern centre, up/down relative to the rim plane and peak/pit/flat (within one "
    "thickness) relative to the ring around it.")


def write_reports(results: List[dict], md_path: str, json_path: str, note: str = "", command: str = ""):
    """``json_path``: the records (dense profiles left out); ``md_path``: the table and a section per scene."""
    from morphsim.base.files import write_json

    for p in (md_path, json_path):
        os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)
    write_json(json_path, record_json(results))
    text = ["# Scene validation", "",
            f"Generated by `{command or 'morphsim check-scenes'}`" + (f" ({note})" if note else "") + ".  "
            + DEFINITIONS, "", *table_rows(results), ""]
    for r in results:
        text += scene_section(r)
    tmp = f"{md_path}.{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write("\n".join(text))
    os.replace(tmp, md_path)


# ----------------------------------------------------------------------------------------------
# command line
# ----------------------------------------------------------------------------------------------
def add_arguments(ap: argparse.ArgumentParser):
    """The options of ``morphsim check-scenes`` (and ``tools/validate_scenes.py``)."""
    from morphsim.scene.parse import BACKENDS

    ap.add_argument("scenes", nargs="*", metavar="NAMES", help="scene names or files (default: every scene file)")
    ap.add_argument("--edge", type=float, default=None, help="another mesh.edge (e.g. 0.05 for a quick, coarse look)")
    ap.add_argument("--scenes-dir", default=None,
                    help="folder of the scene files (default: ./scenes, else the shipped examples)")
    ap.add_argument("--backend", choices=BACKENDS, default=None)
    ap.add_argument("--reuse", action="store_true", help="analyse out/<name>/final.vtu when it matches the mesh")
    ap.add_argument("--record", action="store_true", help="also write the Rerun recording")
    ap.add_argument("--threads", type=int, default=None, help="solver.threads")
    ap.add_argument("--note", default=None, help="how the runs were made (machine, threads), added to the report")
    ap.add_argument("--md", default=None, help="Markdown report (default: REPORT_DIR/validation.md)")
    ap.add_argument("--json", default=None, help="JSON report (default: REPORT_DIR/validation.json)")
    ap.add_argument("--report-dir", default=None,
                    help="folder of the reports and figures (default: out/check-scenes, coarse: out/coarse-EDGE)")


def _previous(json_path, names):
    """Earlier records of the report (kept for the scenes not run now, so one scene can be redone)."""
    if not names or not os.path.isfile(json_path):
        return {}
    with open(json_path, encoding="utf-8") as fh:
        return {r["scene"]: r for r in json.load(fh)}


def _all_scenes(scenes_dir):
    from morphsim.base.errors import SceneError

    try:
        return scene_paths(None, scenes_dir)
    except SceneError:
        return []


def failed_record(path: str, scene_name: str, exc: BaseException, base: str) -> dict:
    """The table's record of a scene whose run or analysis failed: the error instead of the numbers."""
    return {"scene": scene_name, "file": os.path.relpath(path, base), "header": scene_header(path),
            "converged": False, "failed": True, "error": f"{type(exc).__name__}: {exc}"}


def run(args, out_root: str = "out", command: str = "") -> int:
    """Run the table for parsed :func:`add_arguments` options.  Every scene is loaded first: bad input (an
    unknown name, a scene file with an error, ``--edge <= 0``) raises :class:`~morphsim.base.errors.SceneError`
    before anything runs (the command line: exit status 2).  The report folder is made first and the table
    (Markdown and JSON) written after each scene, so an interrupt or a failure keeps the rows so far; a scene
    whose run fails is a failed row and the others still run.  Exit status 0 when every scene run now
    converged, 1 otherwise."""
    from morphsim.base.errors import SceneError

    rep = args.report_dir or (os.path.join(out_root, "check-scenes") if args.edge is None
                              else os.path.join(out_root, f"coarse-{args.edge:g}"))
    md = args.md or os.path.join(rep, "validation.md")
    js = args.json or os.path.join(rep, "validation.json")
    if args.edge is not None and not args.edge > 0:
        raise SceneError(f"--edge = {args.edge!r}: allowed: a length > 0")
    paths = scene_paths(args.scenes, args.scenes_dir)
    solver = None if args.threads is None else {"threads": args.threads}
    scenes = [load(p, edge=args.edge, backend=args.backend, solver=solver) for p in paths]
    for p in (md, js):
        os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)
    old = _previous(js, args.scenes)
    order = {os.path.splitext(os.path.basename(p))[0]: i for i, p in enumerate(_all_scenes(args.scenes_dir))}
    note = (f"mesh.edge overridden to {args.edge}" if args.edge else "shipped resolution") + f"; {machine()}" + (
        f"; {args.note}" if args.note else "")
    results = []

    def table():
        done = {r["scene"] for r in results}
        merged = sorted(results + [r for n, r in old.items() if n not in done],
                        key=lambda r: order.get(r["scene"], 1e9))
        write_reports(merged, md, js, note, command)
        return merged

    for p, scene in zip(paths, scenes):
        t = time.perf_counter()
        try:
            res, asm, x = run_one(p, edge=args.edge, backend=args.backend, record=args.record, reuse=args.reuse,
                                  solver=solver, out_root=out_root, scene=scene)
            if res["scene"] in FIG9 and res.get("crease"):
                png = os.path.join(os.path.dirname(os.path.abspath(md)), f"crease_{res['scene']}.png")
                res["png"] = os.path.basename(fig9_plot(res, asm, x, png))
        except Exception as exc:                 # one scene's failure: a row, and the others still run
            res = failed_record(p, scene.name, exc, os.path.dirname(os.path.abspath(out_root)))
            results.append(res)
            print(f"[{scene.name}] FAILED: {res['error']} ({time.perf_counter() - t:.0f} s)", flush=True)
            table()
            continue
        results.append(res)
        print(f"[{res['scene']}] converged={res.get('converged')} steps={res.get('steps')} "
              f"strain p95={res['strain_outside']['p95']:.2e} shape={fmt(exact_rms(res))} "
              f"crease={[crease_text(c) for c in res.get('crease', [])]} ({time.perf_counter() - t:.0f} s)", flush=True)
        table()
    merged = table()
    print("\n".join(table_rows(merged)))
    print(f"wrote {md} and {js}")
    return 0 if all(r.get("converged") for r in results) else 1


def main(argv=None) -> int:
    """``python -m morphsim.validation.check_scenes``: the same as ``morphsim check-scenes``."""
    ap = argparse.ArgumentParser(prog="morphsim check-scenes", description=__doc__.split("\n\n")[0])
    add_arguments(ap)
    return run(ap.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
