"""Run a scene end to end: assemble, relax on the chosen backend, observe, write the outputs.

Used by the command line and by the tests; everything a script needs is here, the CLI only parses
arguments.  Outputs are written even when the run stops early (blow-up, Ctrl-C, step limit).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .assemble import Assembly, assemble, scene_initial_shape
from .scene import Scene

__all__ = ["run_scene", "RunResult", "programmed_metric", "evaluate", "make_backend"]


@dataclass
class RunResult:
    summary: dict
    assembly: Assembly
    x: np.ndarray
    solve: object
    out_dir: str


def programmed_metric(model, s: float = 1.0) -> np.ndarray:
    """Each triangle's programmed metric at actuation ``s`` (m, 2, 2), from its rest lengths."""
    L2 = model.rest_lengths(s) ** 2
    c = np.einsum("mij,mj->mi", model.len2metric, L2)
    return np.stack([np.stack([c[:, 0], c[:, 1]], -1), np.stack([c[:, 1], c[:, 2]], -1)], -2)


def _interface_polylines_3d(asm: Assembly, x: np.ndarray):
    """The traced interfaces on the deformed sheet: nearest mesh vertex on each inserted curve."""
    from scipy.spatial import cKDTree

    out = []
    mesh = asm.mesh
    for i, itf in enumerate(asm.interfaces):
        ids = np.unique(mesh.interface_edges[np.asarray(mesh.curve_id) == i].reshape(-1))
        if len(ids) < 2:
            continue
        tree = cKDTree(mesh.V[ids])
        _, j = tree.query(itf.points)
        seq = ids[j]
        seq = seq[np.concatenate([[True], seq[1:] != seq[:-1]])]
        out.append(x[seq])
    return out


def evaluate(asm: Assembly, x: np.ndarray, s: float = 1.0) -> dict:
    """Strain per triangle and its summary inside/outside the blunted zones (10 thicknesses)."""
    from .analysis import strain, strain_summary, triangle_metric

    model = asm.model
    g = triangle_metric(x, model.T, model.Dinv)
    eps = strain(g, programmed_metric(model, s))
    mask = asm.outside_blunted()
    return {"strain": eps, "mask": mask, "summary": strain_summary(eps, mask)}


def make_backend(model, solver: dict):
    from kernels import load_backend

    cls = load_backend(solver["backend"])
    t = time.perf_counter()
    be = cls(model, device=solver["device"], precision=solver["precision"], threads=solver["threads"])
    return be, time.perf_counter() - t


def _message(result, asm: Assembly) -> str:
    """The solver's stop message, plus the assembly's set-up warnings when the run did not converge."""
    msg = result.message if result else ""
    if (result is None or not result.converged) and asm.warnings:
        msg = (msg + " " if msg else "") + "Set-up warning: " + "; ".join(asm.warnings)
    return msg


#: the strain bar of the evidence (strain p95 outside the blunted zones): an equilibrium above it is not the
#: programmed surface (crumpled at the mesh scale, or a mesh too coarse for the thickness)
STRAIN_BAR = 3e-3


def _judge_strain(summary: dict, scene: Scene) -> None:
    """Add ``strain_ok`` and, for an equilibrium above :data:`STRAIN_BAR`, say so in the message."""
    out = summary["strain"]["outside"]
    p95 = out.get("p95", float("nan"))
    ok = not (out.get("count", 0) > 0 and np.isfinite(p95) and p95 > STRAIN_BAR)
    summary["strain_bar"] = STRAIN_BAR
    summary["strain_ok"] = bool(ok)
    if summary["converged"] and not ok:
        h = scene.material.thickness
        note = (f"equilibrium reached, but the strain p95 outside the blunted zones is {p95:.3g} > {STRAIN_BAR:g}: "
                f"the sheet did not take its programmed metric (crumpled or frustrated); refine mesh.edge (now "
                f"{scene.edge:g}; thickness {h:g}), use model.stretch: neo_hookean for strong contraction, or "
                f"lengthen solver.ramp_steps")
        summary["message"] = f"{summary['message']} {note}".strip()


def _observer(asm: Assembly, recorder, energies: Callable):
    """A recording observer for frames on ``asm``'s mesh; ``energies(s)``: (stretch, bend) when the frame
    does not carry them."""

    def observe(fr):
        ev = evaluate(asm, fr.x, fr.s)
        # Newton frames carry their energies (the backend holds another state during the finish)
        se, be = fr.energies if fr.energies is not None else energies(fr.s)
        summ = ev["summary"]
        fr.strain_p95 = summ["outside"]["p95"]         # for the progress display of the same frame
        recorder.log_frame(fr.step, fr.time, fr.x, ev["strain"],
                           {"residual": fr.residual, "kinetic": fr.kinetic, "stretch_energy": se,
                            "bend_energy": be, "strain_rms": summ["outside"]["rms"],
                            "strain_p95": summ["outside"]["p95"], "s": fr.s,
                            "phase": 1.0 if fr.phase == "newton" else 0.0},
                           _interface_polylines_3d(asm, fr.x))
    return observe


def _progress_on(asm: Assembly, progress: Optional[Callable]):
    """``progress`` with the frame's strain p95 filled in (evaluated on ``asm``'s mesh)."""
    if progress is None:
        return None

    def with_strain(fr):
        if not np.isfinite(fr.strain_p95):
            fr.strain_p95 = evaluate(asm, fr.x, fr.s)["summary"]["outside"]["p95"]
        progress(fr)
    return with_strain


def _two_level(scene: Scene, asm: Assembly, edge_c: float, recorder, progress, log):
    """Ramp and Newton on a mesh of edge ``edge_c`` (:mod:`morphsim.coarse`), then Newton on ``asm``'s mesh
    from the carried shape.  Returns ``(result, backend, setup_s, note)``: ``result`` None when the coarse
    level did not reach an equilibrium or the scene's mesh not from its shape (``note`` says why; the caller
    then runs the single-level path)."""
    from .coarse import CARRIED_MAX_ITER, carry_shape, coarse_ramp_steps, coarse_scene
    from .solver import SolveResult, finish_only, solve

    t = time.perf_counter()
    asm_c = assemble(coarse_scene(scene, edge_c))
    mc = asm_c.model
    ramp = coarse_ramp_steps(scene.solver, asm.model, mc)
    if ramp is None:
        return None, None, 0.0, ""
    settings = dict(scene.solver, ramp_steps=ramp)
    backend, setup_s = make_backend(mc, scene.solver)
    log(f"coarse ramp: mesh edge {edge_c:g}, {mc.n_vertices} vertices, {mc.n_triangles} triangles "
        f"(mesh {asm_c.timings['mesh_s']:.2f} s); then Newton on the scene's mesh")
    obs = []
    if recorder is not None:
        recorder.set_mesh(mc.T)
        obs = [_observer(asm_c, recorder, backend.energies)]
    rc = solve(backend, mc, settings, scene_initial_shape(asm_c), every=scene.output["every"], observers=obs,
               progress=_progress_on(asm_c, progress))
    if rc.reason == "interrupted":            # keep what was reached, on the scene's mesh
        rc.x = carry_shape(mc, rc.x, asm.model)[0]
        rc.phases["dynamic"]["mesh"] = "coarse"
        return rc, backend, setup_s, ""
    if not rc.converged:
        return None, backend, setup_s, (f"the ramp on the coarse mesh (edge {edge_c:g}) stopped ({rc.reason}: "
                                        f"{rc.message}); ramped again on the scene's mesh")
    x0, outside = carry_shape(mc, rc.x, asm.model)
    coarse_s = time.perf_counter() - t
    if recorder is not None:
        recorder.set_mesh(asm.model.T)
    last = rc.steps + rc.phases.get("newton", {}).get("iterations", 0)
    obs = [_observer(asm, recorder, None)] if recorder is not None else []
    local = dict(scene.solver, finish_max_iter=min(scene.solver["finish_max_iter"], CARRIED_MAX_ITER))
    rf = finish_only(asm.model, local, x0, observers=obs, progress=_progress_on(asm, progress), step0=last,
                     t0=rc.time)
    if not rf.converged and rf.reason != "interrupted":
        return None, backend, setup_s, (f"Newton on the scene's mesh from the coarse mesh's shape stopped "
                                        f"({rf.reason}: {rf.message}); ramped again on the scene's mesh")
    phases = {"dynamic": dict(rc.phases["dynamic"], mesh="coarse"),
              "coarse_newton": rc.phases.get("newton"),
              "newton": rf.phases["newton"],
              "coarse": {"edge": edge_c, "vertices": mc.n_vertices, "triangles": mc.n_triangles,
                         "wall_s": coarse_s, "setup_s": setup_s, "extrapolated_vertices": outside}}
    result = SolveResult(x=rf.x, v=rf.v, steps=rc.steps, time=rc.time, converged=rf.converged, reason=rf.reason,
                         residual=rf.residual, kinetic=0.0, dt_stable=rc.dt_stable, wall_s=rc.wall_s + rf.wall_s,
                         ramp_steps=rc.ramp_steps, rescue=rc.rescue, message=rf.message, history=rc.history,
                         phases=phases, energy_history=rf.energy_history)
    return result, backend, setup_s, ""


def run_scene(scene: Scene, out_dir: Optional[str] = None, record: Optional[bool] = None,
              progress: Optional[Callable] = None, log: Callable[[str], None] = lambda m: None,
              asm: Optional[Assembly] = None, x0: Optional[np.ndarray] = None) -> RunResult:
    """Run ``scene``; ``record`` overrides ``output.record``; ``out_dir`` overrides ``output.dir``;
    ``x0`` starts from an actuated shape on ``asm``'s mesh (no coarse ramp)."""
    from .coarse import coarse_edge
    from .output import write_summary, write_vtu
    from .terms.assembly import per_triangle_energies
    from .solver import solve

    out_dir = out_dir or scene.output["dir"]
    record = scene.output["record"] if record is None else record
    t_all = time.perf_counter()
    if asm is None:
        asm = assemble(scene)
    model = asm.model
    log(f"mesh: {model.n_vertices} vertices, {model.n_triangles} triangles, {len(asm.interfaces)} interfaces"
        f" (trace {asm.timings['trace_s']:.2f} s, mesh {asm.timings['mesh_s']:.2f} s, "
        f"model {asm.timings['model_s']:.2f} s)")
    for w in asm.warnings:
        log(f"warning: {w}")

    os.makedirs(out_dir, exist_ok=True)
    recorder = None
    if record:
        from .record import Recorder

        recorder = Recorder(os.path.join(out_dir, "recording.rrd"), scene.name, model.T)
    x_start = scene_initial_shape(asm) if x0 is None else x0
    edge_c = coarse_edge(scene, model.n_triangles) if x0 is None else None

    result = backend = fine_backend = None
    compile_s, note = 0.0, ""
    try:
        if edge_c is not None:
            result, backend, compile_s, note = _two_level(scene, asm, edge_c, recorder, progress, log)
            if note:
                log(note)
                if recorder is not None:
                    recorder.set_mesh(model.T)
        if result is None:
            backend, compile_s = make_backend(model, scene.solver)
            fine_backend = backend
            log(f"backend: {backend.name} on {backend.device}, {backend.precision} (set-up {compile_s:.2f} s)")
            obs = [_observer(asm, recorder, backend.energies)] if recorder is not None else []
            result = solve(backend, model, scene.solver, x_start, every=scene.output["every"], observers=obs,
                           progress=_progress_on(asm, progress))
            if note:
                result.message = f"{note}. {result.message}".strip()
    finally:
        x = result.x if result is not None else fine_backend.get_state()[0] if fine_backend is not None else x_start
        try:
            ev = evaluate(asm, x, 1.0)
        except ValueError:          # e.g. a crumpled state: still write what was computed
            nan = float("nan")
            stats = {"rms": nan, "p95": nan, "max": nan}
            ev = {"strain": np.full(model.n_triangles, np.nan), "mask": np.ones(model.n_triangles, bool),
                  "summary": {"all": dict(stats), "outside": dict(stats, count=0)}}
        es, eb_tri = per_triangle_energies(model, x, 1.0)
        pats = [asm.region_pattern(r) for r in range(len(asm.names))]
        angle = np.full(model.n_triangles, np.nan)
        cents = model.X[model.T].mean(axis=1)
        for r, pat in enumerate(pats):
            sel = asm.mesh.region == r
            if np.any(sel):
                angle[sel] = pat.angle(cents[sel])
        abar = programmed_metric(model, 1.0)
        if scene.output["vtu"]:
            write_vtu(os.path.join(out_dir, "final.vtu"), x, model.X, model.T, {
                "region": asm.mesh.region.astype(np.int32), "director": angle,
                "metric": np.stack([abar[:, 0, 0], abar[:, 0, 1], abar[:, 1, 1]], -1),
                "strain": ev["strain"], "stretch_energy": es, "bend_energy": eb_tri,
                "blunted": (~ev["mask"]).astype(np.int32)})
        summary = {
            "scene": scene.name, "backend": backend.name if backend else scene.solver["backend"],
            "device": backend.device if backend else scene.solver["device"],
            "precision": backend.precision if backend else scene.solver["precision"], "vertices": model.n_vertices, "triangles": model.n_triangles,
            "steps": result.steps if result else None, "wall_s": time.perf_counter() - t_all,
            "finish": scene.solver["finish"], "phases": result.phases if result else None,
            "energy_last_iterations": result.energy_history if result else None,
            "solve_s": result.wall_s if result else None, "setup_s": compile_s,
            "converged": bool(result.converged) if result else False,
            "reason": result.reason if result else "error", "message": _message(result, asm),
            "residual": result.residual if result else None, "kinetic": result.kinetic if result else None,
            "stretch_energy": float(np.sum(es)), "bend_energy": float(np.sum(eb_tri)),
            "dt_stable": result.dt_stable if result else None,
            "ramp_steps": result.ramp_steps if result else None,
            "fire_rescue": result.rescue if result else None, "simulated_time": result.time if result else None,
            "strain": ev["summary"], "thickness": model.thickness, "edge": scene.edge,
            "metric": scene.model["metric"], "stretch": scene.model["stretch"],
            "damping": scene.solver["damping"],
            "interface_mismatch": {"max": asm.programmed.interface.max, "rms": asm.programmed.interface.rms},
            "centroid_fallback_triangles": int(len(asm.programmed.fallback)),
            "timings": asm.timings, "warnings": list(asm.warnings),
        }
        _judge_strain(summary, scene)
        write_summary(os.path.join(out_dir, "summary.json"), summary)
        if recorder is not None:
            recorder.close()
    return RunResult(summary=summary, assembly=asm, x=x, solve=result, out_dir=out_dir)
