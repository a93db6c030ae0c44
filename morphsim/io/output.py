"""Run outputs, the one place that owns them: ``final.vtu`` (meshio; its cell fields) and ``summary.json``
(its schema, and the judgement of the final strain against the evidence's bar).  No solving here."""
from __future__ import annotations

import os
from typing import Dict

import numpy as np
from morphsim.base.files import json_clean, write_json

__all__ = ["write_vtu", "write_summary", "cell_fields", "run_summary", "judge_strain", "failed_evaluation",
           "STRAIN_BAR"]

#: the strain bar of the evidence (strain p95 outside the blunted zones): an equilibrium above it is not the
#: programmed surface (crumpled at the mesh scale, or a mesh too coarse for the thickness)
STRAIN_BAR = 3e-3


def write_vtu(path: str, x: np.ndarray, X: np.ndarray, T: np.ndarray, cell_data: Dict[str, np.ndarray]):
    """Deformed mesh as VTU: points = deformed positions, point data ``reference`` = (X, Y, 0)."""
    import meshio

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ref = np.zeros((len(X), 3))
    ref[:, :2] = X
    cells = [("triangle", np.asarray(T, dtype=np.int64))]
    mesh = meshio.Mesh(points=np.asarray(x, dtype=np.float64), cells=cells, point_data={"reference": ref},
                       cell_data={k: [np.asarray(v)] for k, v in cell_data.items()})
    mesh.write(path)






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
    judge_strain(summary, scene)
    return summary


def judge_strain(summary: dict, scene) -> None:
    """Add ``strain_ok`` and, for an equilibrium above :data:`STRAIN_BAR`, say so in the message."""
    out = summary["strain"]["outside"]
    p95 = out.get("p95", float("nan"))
    if getattr(getattr(scene, "contact", None), "gap", None) is not None:
        # slides squash the sheet off its programmed metric on purpose: the bar does not judge that
        summary["strain_bar"] = None
        summary["strain_ok"] = True
        return
    ok = not (out.get("count", 0) > 0 and np.isfinite(p95) and p95 > STRAIN_BAR)
    summary["strain_bar"] = STRAIN_BAR
    summary["strain_ok"] = bool(ok)
    if summary["converged"] and not ok:
        h = scene.material.thickness
        membrane = ("" if scene.model["stretch"] == "neo_hookean"       # the advice only where it is not taken
                    else "use model.stretch: neo_hookean for strong contraction, ")
        note = (f"equilibrium reached, but the strain p95 outside the blunted zones is {p95:.3g} > {STRAIN_BAR:g}: "
                f"the sheet did not take its programmed metric (crumpled or frustrated); refine mesh.edge (now "
                f"{scene.edge:g}; thickness {h:g}), {membrane}or lengthen solver.ramp_steps")
        summary["message"] = f"{summary['message']} {note}".strip()
