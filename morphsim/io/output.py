"""Run outputs, the one place that owns them: ``final.vtu`` (meshio; its cell fields) and ``summary.json``
(its schema, and the judgement of the final strain against the evidence's bar).  No solving here."""
from __future__ import annotations

import os
from typing import Any, Dict, Optional

import numpy as np
from morphsim.base.files import json_clean, write_json

__all__ = ["write_vtu", "field_arrays", "field_text", "write_summary", "cell_fields", "run_summary", "judge_strain", "failed_evaluation",
           "STRAIN_BAR", "STRAIN_EDGE_EXPONENT"]

#: the strain bar of the evidence (strain p95 outside the blunted zones): an equilibrium above it is not the
#: programmed surface (crumpled at the mesh scale, or a mesh too coarse for the thickness)
STRAIN_BAR = 3e-3
#: under mesh refinement the strain p95 of a strongly contracting sheet falls about as edge^this (the
#: refinement study of docs/extreme_auto.md, edges 0.04 / 0.02 / 0.01: lambda_par 0.3 h 0.002 1.76e-2 /
#: 6.1e-3 / 2.3e-3, exponents 1.5 and 1.4; lambda_par 0.45 h 0.002 3.8e-3 / 1.5e-3 / 7.9e-4, 1.4 and 0.9);
#: the strain-bar message suggests the edge this predicts, less 10 %
STRAIN_EDGE_EXPONENT = 1.4


def write_vtu(path: str, x: np.ndarray, X: np.ndarray, T: np.ndarray, cell_data: Dict[str, np.ndarray],
              field_data: Optional[Dict[str, Any]] = None):
    """Deformed mesh as VTU: points = deformed positions, point data ``reference`` = (X, Y, 0);
    ``field_data``: values for the whole file (:func:`field_arrays`: text as UTF-8 bytes, numbers as
    float64), e.g. the provenance (``morphsim_version``, ``scene_sha256``)."""
    import meshio

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ref = np.zeros((len(X), 3))
    ref[:, :2] = X
    cells = [("triangle", np.asarray(T, dtype=np.int64))]
    mesh = meshio.Mesh(points=np.asarray(x, dtype=np.float64), cells=cells, point_data={"reference": ref},
                       cell_data={k: [np.asarray(v)] for k, v in cell_data.items()})
    mesh.write(path)
    if field_data:
        _add_field_data(path, field_arrays(field_data))


def _add_field_data(path: str, arrays: Dict[str, np.ndarray]):
    """Insert a ``<FieldData>`` block (ASCII arrays) into a VTU meshio wrote: meshio 5.3.5 reads field data
    but does not write it."""
    from xml.sax.saxutils import quoteattr

    rows = []
    for name, a in arrays.items():
        kind, text = ("UInt8", " ".join(map(str, a.tolist()))) if a.dtype == np.uint8 else \
            ("Float64", " ".join(repr(float(v)) for v in a))
        rows.append(f'<DataArray type="{kind}" Name={quoteattr(name)} NumberOfTuples="{len(a)}" '
                    f'format="ascii">{text}</DataArray>')
    with open(path, encoding="utf-8") as fh:
        xml = fh.read()
    xml = xml.replace("<UnstructuredGrid>", "<UnstructuredGrid>\n<FieldData>\n" + "\n".join(rows) + "\n</FieldData>", 1)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(xml)


def field_arrays(values: Dict[str, Any]) -> Dict[str, np.ndarray]:
    """VTU field data of plain values: a text as its UTF-8 bytes (a uint8 array: VTK's XML field data holds
    numbers; read it back with :func:`field_text`), a number as a float64 array of one value."""
    out = {}
    for k, v in values.items():
        if isinstance(v, str):
            out[k] = np.frombuffer(v.encode("utf-8"), dtype=np.uint8).copy()
        elif v is not None:
            out[k] = np.atleast_1d(np.asarray(v, dtype=np.float64))
    return out


def field_text(mesh, name: str) -> str:
    """A text field of a VTU read with meshio (``meshio.read(path)``), as :func:`field_arrays` wrote it."""
    return bytes(np.asarray(mesh.field_data[name], dtype=np.uint8)).decode("utf-8")






def write_summary(path: str, summary: dict):
    write_json(path, json_clean(summary), indent=2)


def failed_evaluation(n_triangles: int) -> dict:
    """What :meth:`Assembly.evaluate` would return for a state it cannot evaluate (a crumpled sheet):
    NaN strains, so that the outputs are still written."""
    nan = float("nan")
    stats = {"rms": nan, "p95": nan, "max": nan}
    return {"strain": np.full(n_triangles, np.nan), "mask": np.ones(n_triangles, bool),
            "summary": {"all": dict(stats), "outside": dict(stats, count=0)}}


def cell_fields(asm, ev: dict, stretch_energy: np.ndarray, bend_energy: np.ndarray,
                s: float = 1.0) -> Dict[str, np.ndarray]:
    """The cell data of ``final.vtu``: ``region`` (pattern index), ``director`` (radians from the x axis),
    ``metric`` (programmed at actuation ``s``, a11 a12 a22), ``strain`` (RMS principal strain), ``stretch_energy`` and
    ``bend_energy`` (per triangle, units mu h length^2), ``blunted`` (1 inside the blunted zones)."""
    model = asm.model
    angle = np.full(model.n_triangles, np.nan)
    cents = model.X[model.T].mean(axis=1)
    for r in range(len(asm.names)):
        sel = asm.mesh.region == r
        if np.any(sel):
            angle[sel] = asm.region_pattern(r).angle(cents[sel])
    abar = model.programmed_metric(s)
    return {"region": asm.mesh.region.astype(np.int32), "director": angle,
            "metric": np.stack([abar[:, 0, 0], abar[:, 0, 1], abar[:, 1, 1]], -1),
            "strain": ev["strain"], "stretch_energy": stretch_energy, "bend_energy": bend_energy,
            "blunted": (~ev["mask"]).astype(np.int32)}


def _message(result, asm) -> str:
    """The solver's stop message, plus the assembly's set-up warnings when the run did not converge."""
    msg = result.message if result else ""
    if (result is None or not result.converged) and asm.warnings:
        msg = (msg + " " if msg else "") + "Set-up warning: " + "; ".join(asm.warnings)
    return msg


def run_summary(scene, asm, backend, result, ev: dict, stretch_energy: float, bend_energy: float,
                wall_s: float, setup_s: float) -> dict:
    """The content of ``summary.json`` (``result``: the solver's ``SolveResult``, or None after an error;
    ``backend``: the kernels that ran the dynamics, or None)."""
    r = result
    model = asm.model
    summary = {
        "scene": scene.name, "backend": backend.name if backend else scene.solver["backend"],
        "device": backend.device if backend else scene.solver["device"],
        "precision": backend.precision if backend else scene.solver["precision"],
        "vertices": model.n_vertices, "triangles": model.n_triangles,
        "steps": r.steps if r else None, "wall_s": wall_s,
        "finish": scene.solver["finish"], "phases": r.phases if r else None,
        "energy_last_iterations": r.energy_history if r else None,
        "solve_s": r.wall_s if r else None, "setup_s": setup_s,
        "converged": bool(r.converged) if r else False,
        "reason": r.reason if r else "error", "message": _message(r, asm),
        "residual": r.residual if r else None, "kinetic": r.kinetic if r else None,
        "stretch_energy": float(stretch_energy), "bend_energy": float(bend_energy),
        "dt_stable": r.dt_stable if r else None, "ramp_steps": r.ramp_steps if r else None,
        "fire_rescue": r.rescue if r else None, "simulated_time": r.time if r else None,
        "strain": ev["summary"], "thickness": model.thickness, "edge": scene.edge,
        "metric": scene.model["metric"], "stretch": scene.model["stretch"],
        "stretch_choice": asm.stretch_note, "damping": scene.solver["damping"],
        "interface_mismatch": {"max": asm.programmed.interface.max, "rms": asm.programmed.interface.rms},
        "centroid_fallback_triangles": int(len(asm.programmed.fallback)),
        "timings": asm.timings, "warnings": list(asm.warnings),
    }
    strain = ev.get("strain")
    judge_strain(summary, scene, None if strain is None else (lambda: asm.bar_zone(strain, STRAIN_BAR)))
    return summary


def judge_strain(summary: dict, scene, zone=None) -> None:
    """Add ``strain_ok`` and, for an equilibrium above :data:`STRAIN_BAR`, say so in the message.  ``zone()``:
    the blunted zones the bar would need (:meth:`Assembly.bar_zone`), made only where the p95 is above the bar
    (``strain_bar_zone``)."""
    out = summary["strain"]["outside"]
    p95 = out.get("p95", float("nan"))
    above = bool(np.isfinite(p95) and p95 > STRAIN_BAR)
    if above and zone is not None:
        summary["strain_bar_zone"] = zone()
    if getattr(getattr(scene, "contact", None), "gap", None) is not None:
        # slides squash the sheet off its programmed metric on purpose: the bar does not judge that
        summary["strain_bar"] = None
        summary["strain_ok"] = True
        return
    ok = not (out.get("count", 0) > 0 and above)
    summary["strain_bar"] = STRAIN_BAR
    summary["strain_ok"] = bool(ok)
    if summary["converged"] and not ok:
        h = scene.material.thickness
        membrane = ("" if scene.model["stretch"] == "neo_hookean"       # the advice only where it is not taken
                    else "use model.stretch: neo_hookean for strong contraction, ")
        # the strain falls about as edge^STRAIN_EDGE_EXPONENT under refinement: the edge that should meet the bar
        guess = 0.9 * scene.edge * (STRAIN_BAR / p95) ** (1.0 / STRAIN_EDGE_EXPONENT)
        note = (f"equilibrium reached, but the strain p95 outside the blunted zones is {p95:.3g} > {STRAIN_BAR:g}: "
                f"the sheet did not take its programmed metric (crumpled or frustrated); refine mesh.edge (now "
                f"{scene.edge:g}; thickness {h:g}; about {guess:.2g} should meet the bar where the strain is the "
                f"mesh's), {membrane}or lengthen solver.ramp_steps")
        zone = summary.get("strain_bar_zone") or {}
        k = zone.get("thicknesses")
        if k is not None:
            # measured (docs/extreme_profile.md): under strong contraction the strain is a function of the distance
            # in thicknesses from a centre, mesh-converged; its zone then grows with the thickness, not the edge
            note += (f".  Outside {k:.3g} thicknesses of the pattern centres and interfaces (the blunted zones "
                     f"assumed: {zone['assumed']:g}) it is within the bar: where refining does not lower it, the "
                     f"sheet's own blunted zones reach that far (thick for this contraction), and a thinner sheet "
                     f"takes the metric closer to the centres")
        elif zone.get("searched"):
            note += (f".  Even outside {zone['searched']:g} thicknesses of the pattern centres and interfaces (or with a "
                     f"quarter of the triangles left outside) it is above the bar: where refining does not lower it, "
                     f"the sheet is too thick for this contraction over most of its area, and a thinner sheet or a "
                     f"weaker contraction takes the metric")
        summary["message"] = f"{summary['message']} {note}".strip()
