"""Run a scene end to end: assemble, relax (on a coarse mesh first where ``solver.coarse`` says so), observe,
write the outputs.  Orchestration only: the physics is in the modules it calls, the outputs' content in
:mod:`morphsim.io.output`.

Used by the command line and by the tests; everything a script needs is here, the CLI only parses
arguments.  Outputs are written even when the run stops early (blow-up, Ctrl-C, step limit).
"""
from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from morphsim.pipeline.assemble import Assembly, assemble, scene_initial_shape
from morphsim.scene.parse import Scene

__all__ = ["run_scene", "RunResult", "make_backend"]


@dataclass
class RunResult:
    """What :func:`run_scene` returns: ``summary`` (the content of ``summary.json``, a dict), ``assembly``
    (the mesh, the model and the traced interfaces), ``x`` (n, 3) the final positions in the scene's length
    unit, ``solve`` (the solver's result), ``out_dir`` (where the outputs are) and ``recording`` (the path of
    this run's ``.rrd``; None when it was run without one)."""

    summary: dict
    assembly: Assembly
    x: np.ndarray
    solve: object
    out_dir: str
    recording: Optional[str] = None

    def to_dict(self) -> dict:
        """The run's arrays and summary as one dict (NumPy arrays; lengths in the scene's unit): ``x`` (n, 3)
        final positions, ``reference`` (n, 2) the flat sheet's vertices, ``triangles`` (m, 3) vertex indices,
        ``strain`` (m,) the RMS principal strain of each triangle against its programmed metric at the last
        actuation level (dimensionless), ``outside`` (m,) bool: outside the blunted zones (the triangles the
        summary's ``strain.outside`` counts), ``region`` (m,) the index of each triangle's pattern in
        ``patterns`` (the pattern names), ``summary`` (the ``summary.json`` dict), ``out_dir``."""
        ev = self.assembly.evaluate(self.x, self.assembly.scene.actuation[-1])
        return {"x": np.asarray(self.x), "reference": np.asarray(self.assembly.mesh.V),
                "triangles": np.asarray(self.assembly.model.T), "strain": ev["strain"], "outside": ev["mask"],
                "region": np.asarray(self.assembly.mesh.region), "patterns": list(self.assembly.names),
                "summary": self.summary, "out_dir": self.out_dir}

    def show(self, width="auto", height=None) -> None:
        """Show the run in Rerun's viewer inline in the current Jupyter cell (needs the ``notebook`` extra):
        the run's recording (every logged frame, both timelines), or for a run made without one its final
        state as one frame (written to ``out_dir/final_state.rrd``), coloured by strain.  ``width`` /
        ``height`` in pixels or ``"auto"`` (default: the cell's width,
        :data:`morphsim.io.notebook.DEFAULT_HEIGHT`).  Returns None; for a handle on the widget use
        :func:`morphsim.io.notebook.show_recording`."""
        from morphsim.io.notebook import DEFAULT_HEIGHT, show_recording, write_final_recording

        path = self.recording
        if path is None:
            asm = self.assembly
            finite = np.all(np.isfinite(self.x))
            strain = asm.evaluate(self.x, asm.scene.actuation[-1])["strain"] if finite else None
            path = write_final_recording(os.path.join(self.out_dir, "final_state.rrd"), asm.scene.name,
                                         asm.model.T, self.x, strain, asm.interface_curves_3d(self.x))
        show_recording(path, width=width, height=DEFAULT_HEIGHT if height is None else height)


def make_backend(model, solver: dict, log: Optional[Callable[[str], None]] = None, note: str = ""):
    """``(backend, set-up seconds)``: the kernels of ``solver.backend`` for ``model``; ``log`` gets a line
    saying which (with ``note`` appended)."""
    from morphsim.sim.backends import load_backend

    cls = load_backend(solver["backend"])
    t = time.perf_counter()
    be = cls(model, device=solver["device"], precision=solver["precision"], threads=solver["threads"])
    setup_s = time.perf_counter() - t
    if log is not None:
        log(f"backend: {be.name} on {be.device}, {be.precision} (set-up {setup_s:.2f} s){note}")
    return be, setup_s


def _state(asm: Assembly, x: np.ndarray, s: float):
    """``(evaluation, stretch energies, bend energies)`` of the state ``x`` at actuation ``s`` (NaN strains
    for a state that cannot be evaluated, e.g. crumpled)."""
    from morphsim.io.output import failed_evaluation
    from morphsim.sim.terms.assembly import per_triangle_energies

    try:
        ev = asm.evaluate(x, s)
    except ValueError:
        ev = failed_evaluation(asm.model.n_triangles)
    es, eb = per_triangle_energies(asm.model, x, s)
    return ev, es, eb


def _fields(asm: Assembly, x: np.ndarray, s: float, state=None) -> dict:
    """The cell fields of ``final.vtu`` for the state ``x`` at actuation ``s`` (``state``: its
    :func:`_state`, when already computed)."""
    from morphsim.io.output import cell_fields
    from morphsim.sim.measures import triangle_curvatures, triangle_stress

    model = asm.model
    ev, es, eb = state if state is not None else _state(asm, x, s)
    fields = cell_fields(asm, ev, es, eb, s)
    if np.all(np.isfinite(x)):
        # mean (1/length, negative towards +z) and Gaussian (angle deficit, 1/length^2) curvature
        fields["mean_curvature"], fields["gaussian_curvature"] = triangle_curvatures(x, model.T, model.hinges,
                                                                                   model.hinge_tris)
        # the membrane Cauchy stress (units of mu; 9 components, row by row) and its principal values
        sig, prin = triangle_stress(model, x, s)
        fields["stress"] = sig.reshape(-1, 9)
        fields["stress_max"], fields["stress_min"] = prin[:, 0], prin[:, 1]
    return fields


def _write_state(asm: Assembly, x: np.ndarray, s: float, path: Optional[str], field_data: Optional[dict] = None,
                 series=None, last: bool = False, step: Optional[int] = None):
    """``(evaluation, stretch energies, bend energies)`` of the state ``x`` at actuation ``s`` (:func:`_state`),
    written to the VTU ``path`` unless None (``field_data``: the provenance) and to the time ``series``
    (:class:`morphsim.io.series.Series`) unless None (``last``: the final state, which closes it)."""
    from morphsim.io.output import write_vtu

    model = asm.model
    ev, es, eb = _state(asm, x, s)
    if path is not None or series is not None:
        fields = _fields(asm, x, s, (ev, es, eb))
        if path is not None:
            write_vtu(path, x, model.X, model.T, fields, field_data=field_data)
        if series is not None:
            (series.close if last else series.add)(s, x, model.X, model.T, fields, step=step)
    return ev, es, eb


class _Watch:
    """Observers and the progress display of one mesh level: the recording's frames on ``asm``'s mesh
    and the strain p95 of each displayed frame (evaluated once when both need it)."""

    def __init__(self, asm: Assembly, recorder, progress: Optional[Callable], energies: Optional[Callable],
                 step0: int = 0, t0: float = 0.0, series=None):
        self.asm, self.recorder, self._progress, self.energies = asm, recorder, progress, energies
        self.series = series                          # the ParaView time series (output.vtu_every), or None
        self._last = (None, float("nan"))             # (step, strain p95) of the last evaluated frame
        self.step0, self.t0 = step0, t0               # frames of a later stage go on from the earlier ones

    def _p95(self, fr, ev=None) -> float:
        if self._last[0] != fr.step:
            ev = ev or self.asm.evaluate(fr.x, fr.s)
            self._last = (fr.step, ev["summary"]["outside"]["p95"])
        return self._last[1]

    def observe(self, fr):
        ev = self.asm.evaluate(fr.x, fr.s)
        self._p95(fr, ev)
        # Newton frames carry their energies (the backend holds another state during the finish)
        se, be = fr.energies if fr.energies is not None else self.energies(fr.s)
        summ = ev["summary"]["outside"]
        self.recorder.log_frame(self.step0 + fr.step, self.t0 + fr.time, fr.x, ev["strain"],
                                {"residual": fr.residual, "kinetic": fr.kinetic, "stretch_energy": se,
                                 "bend_energy": be, "strain_rms": summ["rms"], "strain_p95": summ["p95"], "s": fr.s,
                                 "phase": 1.0 if fr.phase == "newton" else 0.0, **self._slides(fr)},
                                self.asm.interface_curves_3d(fr.x))

    def _slides(self, fr) -> dict:
        """The slides' forces of a frame (the dynamic phase's soft penalties, or the frame's own), or {}."""
        m = self.asm.model
        if not m.slide_k:
            return {}
        lo, up = fr.slide_forces if fr.slide_forces is not None else m.slide_forces(fr.x, fr.s)
        return {"slide_force_lower": lo, "slide_force_upper": up, "slide_gap": m.slide_z(fr.s) - m.table_z}

    def series_frame(self, fr):
        """Every ``output.vtu_every``-th recorded frame into the time series (the final frame is written
        by the caller, on the scene's mesh)."""
        if not fr.final and self.series.due(fr.s):
            self.series.add(fr.s, fr.x, self.asm.model.X, self.asm.model.T, _fields(self.asm, fr.x, fr.s),
                            step=self.step0 + fr.step)

    @property
    def observers(self) -> list:
        return ([self.observe] if self.recorder is not None else []) + (
            [self.series_frame] if self.series is not None else [])

    @property
    def progress(self) -> Optional[Callable]:
        """The solver's progress callback: ``progress(frame, strain_p95)`` of the caller."""
        if self._progress is None:
            return None
        return lambda fr: self._progress(fr, self._p95(fr))


def _level_assembly(scene: Scene, level) -> Assembly:
    """The scene on the mesh of coarse ``level`` (:class:`morphsim.pipeline.coarse.Level`), its sheet thickened
    as the level says."""
    from dataclasses import replace

    from morphsim.pipeline.coarse import coarse_scene

    asm_c = assemble(coarse_scene(scene, level.edge))
    return replace(asm_c, model=asm_c.model.thickened(level.thickening))


def _thickness_note(level) -> str:
    """The log's note on a coarse level's thickened sheet ("" where it has the scene's thickness)."""
    return f", sheet {level.thickening:.3g} times as thick" if level.thickening != 1.0 else ""


def _multilevel(scene: Scene, asm: Assembly, levels: list, recorder, progress, log, series=None):
    """Ramp and Newton on the coarsest of ``levels`` (:mod:`morphsim.pipeline.coarse`), then Newton on each finer
    level's mesh from the shape carried from the one before, ``asm``'s mesh last.  Returns ``(result,
    backend, setup_s, note)``: ``result`` None when a level did not reach an equilibrium (``note`` says why;
    the caller then runs the single-level path)."""
    from morphsim.pipeline.coarse import CARRIED_MAX_ITER, carry_shape
    from morphsim.solvers.relax import SolveResult, finish_only, solve

    t = time.perf_counter()
    first = levels[0]
    asm_c = _level_assembly(scene, first)
    mc = asm_c.model
    finer = (f"{len(levels) - 1} finer coarse mesh{'es' if len(levels) > 2 else ''} and " if len(levels) > 1 else "")
    log(f"coarse ramp: mesh edge {first.edge:g}, {mc.n_vertices} vertices, {mc.n_triangles} triangles "
        f"(mesh {asm_c.timings['mesh_s']:.2f} s){_thickness_note(first)}; then Newton on {finer}the scene's mesh")
    backend, setup_s = make_backend(mc, scene.solver, log)
    if recorder is not None:
        recorder.set_mesh(mc.T)
    watch = _Watch(asm_c, recorder, progress, backend.energies, series=series)
    rc = solve(backend, mc, scene.solver, scene_initial_shape(asm_c), every=scene.output["every"],
               observers=watch.observers, progress=watch.progress)
    rc = _coarse_retry(scene, asm_c, backend, rc, recorder, progress, log, series)
    if rc.reason == "interrupted":            # keep what was reached, on the scene's mesh
        rc.x = carry_shape(mc, rc.x, asm.model)[0]
        rc.phases["dynamic"]["mesh"] = "coarse"
        return rc, backend, setup_s, ""
    if not rc.converged:
        return None, backend, setup_s, (f"the ramp on the coarse mesh (edge {first.edge:g}) stopped ({rc.reason}: "
                                        f"{rc.message}); ramped again on the scene's mesh")
    coarse_s = time.perf_counter() - t
    last = rc.steps + rc.phases.get("newton", {}).get("iterations", 0)
    local = dict(scene.solver, finish_max_iter=min(scene.solver["finish_max_iter"], CARRIED_MAX_ITER))
    m_from, x, outside, records = mc, rc.x, 0, []
    for level in levels[1:] + [None]:
        tl = time.perf_counter()
        a_l = asm if level is None else _level_assembly(scene, level)
        x0, outside = carry_shape(m_from, x, a_l.model)
        if recorder is not None:
            recorder.set_mesh(a_l.model.T)
        # the level's energies and forces from the run's float64 kernels (finish_only's NumPy terms otherwise): at a
        # million triangles 0.5 s an energy and gradient against 2.9 s for the NumPy terms (the same energies);
        # made by finish_only, which frees them while it factorises
        remake = ((lambda m=a_l.model: make_backend(m, scene.solver)[0]) if scene.solver["precision"] == "f64"
                  else None)
        watch = _Watch(a_l, recorder, progress, None, series=series)
        rf = finish_only(a_l.model, local, x0, observers=watch.observers, progress=watch.progress, step0=last,
                         t0=rc.time, remake=remake)
        where = "the scene's mesh" if level is None else f"the coarse mesh of edge {level.edge:g}"
        if not rf.converged and rf.reason != "interrupted":
            return None, backend, setup_s, (f"Newton on {where} from the coarser mesh's shape stopped "
                                            f"({rf.reason}: {rf.message}); ramped again on the scene's mesh")
        if level is not None:
            nw = rf.phases["newton"]
            records.append({"edge": level.edge, "thickening": level.thickening, "vertices": a_l.model.n_vertices,
                            "triangles": a_l.model.n_triangles, "newton_iterations": nw["iterations"],
                            "energy": nw.get("energy"), "wall_s": time.perf_counter() - tl})
            log(f"coarse mesh of edge {level.edge:g} ({a_l.model.n_triangles} triangles{_thickness_note(level)}): "
                f"{nw['iterations']} Newton iterations")
            last += nw["iterations"]
            if rf.reason == "interrupted":
                rf.x = carry_shape(a_l.model, rf.x, asm.model)[0]
                break
        m_from, x = a_l.model, rf.x
    phases = {"dynamic": dict(rc.phases["dynamic"], mesh="coarse"),
              "coarse_newton": rc.phases.get("newton"),
              "newton": rf.phases["newton"],
              "coarse": {"edge": first.edge, "thickening": first.thickening, "vertices": mc.n_vertices,
                         "triangles": mc.n_triangles, "wall_s": coarse_s, "setup_s": setup_s,
                         "extrapolated_vertices": outside, "levels": [lv.edge for lv in levels],
                         "finer_levels": records}}
    result = SolveResult(x=rf.x, v=rf.v, steps=rc.steps, time=rc.time, converged=rf.converged, reason=rf.reason,
                         residual=rf.residual, kinetic=0.0, dt_stable=rc.dt_stable, wall_s=rc.wall_s + rf.wall_s,
                         ramp_steps=rc.ramp_steps, rescue=rc.rescue, message=rf.message, history=rc.history,
                         phases=phases, energy_history=rf.energy_history)
    return result, backend, setup_s, ""


def _coarse_retry(scene: Scene, asm_c: Assembly, backend, rc, recorder, progress, log, series=None):
    """The coarse level's result, or a second one: where the coarse equilibrium's strain p95 exceeds
    ``COARSE_RETRY_P95`` (:mod:`morphsim.pipeline.coarse`), the coarse mesh ramps again over
    ``COARSE_RETRY_RAMP`` times the steps and the lower-energy equilibrium of the two is carried."""
    from morphsim.pipeline.coarse import COARSE_RETRY_P95, COARSE_RETRY_RAMP
    from morphsim.solvers.relax import solve

    if not rc.converged or "newton" not in rc.phases or asm_c.model.slide_k:
        # (slides hold the sheet off its programmed metric: its strain says nothing of crumpling there)
        return rc
    p95 = asm_c.evaluate(rc.x, 1.0)["summary"]["outside"]["p95"]
    if not p95 > COARSE_RETRY_P95:
        return rc
    ramp = int(COARSE_RETRY_RAMP * rc.ramp_steps)
    log(f"the coarse equilibrium's strain p95 is {p95:.3g} (> {COARSE_RETRY_P95:g}): the coarse mesh ramps "
        f"again over {ramp} steps")
    step0 = rc.steps + rc.phases["newton"]["iterations"]
    watch = _Watch(asm_c, recorder, progress, backend.energies, step0=step0, t0=rc.time, series=series)
    r2 = solve(backend, asm_c.model, dict(scene.solver, ramp_steps=ramp), scene_initial_shape(asm_c),
               every=scene.output["every"], observers=watch.observers, progress=watch.progress)
    e1, e2 = rc.phases["newton"]["energy"], (r2.phases.get("newton") or {}).get("energy", math.inf)
    keep = r2 if r2.converged and e2 < e1 else rc
    log(f"coarse equilibria: energy {e1:.6g} after {rc.ramp_steps} ramp steps, {e2:.6g} after {ramp}; "
        f"carried: the {'second' if keep is r2 else 'first'}")
    keep.phases["dynamic"]["retry"] = {"p95_first": p95, "ramp_steps": [rc.ramp_steps, ramp],
                                       "energies": [e1, e2], "kept": "second" if keep is r2 else "first",
                                       "steps": rc.steps + r2.steps}
    return keep


def _staged(scene: Scene, asm: Assembly, x_start, recorder, progress, log, out_dir: str, series=None,
            field_data=None):
    """The staged actuation ``scene.actuation = [s_1, s_2, ...]``: ramp from the previous level to the next
    and relax there (dynamics, then the Newton finish at that level), writing ``final_<s>.vtu`` at each.
    Stops at the first stage that does not reach an equilibrium.  Returns ``(last result, backend, set-up
    seconds, per-stage records)``."""
    from morphsim.solvers.relax import solve

    model = asm.model
    backend, setup_s = make_backend(model, scene.solver, log, f"; staged actuation {list(scene.actuation)}")
    x, s_prev, step0, t0 = x_start, 0.0, 0, 0.0
    stages, result = [], None
    for s_k in scene.actuation:
        watch = _Watch(asm, recorder, progress, backend.energies, step0=step0, t0=t0, series=series)
        result = solve(backend, model, scene.solver, x, every=scene.output["every"], observers=watch.observers,
                       progress=watch.progress, s_range=(s_prev, s_k))
        x = result.x
        ev, es, eb = _write_state(asm, x, s_k, os.path.join(out_dir, f"final_{s_k:g}.vtu") if scene.output["vtu"]
                                  else None, field_data, series, step=step0 + result.steps)
        nw = result.phases.get("newton") or {}
        stages.append({"s": s_k, "converged": bool(result.converged), "reason": result.reason,
                       "dynamic_steps": result.steps, "newton_iterations": nw.get("iterations", 0),
                       "residual": result.residual, "stretch_energy": float(np.sum(es)), "bend_energy": float(np.sum(eb)),
                       "strain": ev["summary"], "vtu": f"final_{s_k:g}.vtu" if scene.output["vtu"] else None})
        log(f"stage s = {s_k:g}: {'converged' if result.converged else result.reason}, residual {result.residual:.3g}, "
            f"strain p95 {ev['summary']['outside'].get('p95', float('nan')):.3g}")
        step0 += result.steps + nw.get("iterations", 0)
        t0 += result.time
        s_prev = s_k
        if not result.converged:
            break
    return result, backend, setup_s, stages


def _experiment_summary(summary: dict, model, result, x, s: float):
    """The constraints' and contact's reactions into ``summary`` (the penalties the finish ended with)."""
    from dataclasses import replace

    from morphsim.pipeline.loads import clamp_reaction, slide_forces, table_reaction

    c = ((result.phases.get("newton") or {}).get("contact") if result is not None else None) or {}
    if c:
        model = replace(model, table_k=c["table_k"], slide_k=c["slide_k"])
        summary["contact_rounds"] = c["rounds"]
    summary["clamp_reaction"] = clamp_reaction(model, x, s)
    summary["total_load"] = [float(v) for v in model.external_forces().sum(axis=0)]
    summary["table_reaction"] = table_reaction(model, x)
    if model.table_k and not model.slide_k:
        summary["table_penetration_max"] = float(np.max(model.table_penetration(x)))
    if model.slide_k:
        summary["slides"] = slide_forces(model, x, s)
    if model.pressure:
        # the volume between the sheet and the origin's cones, and the pressure's total force on the sheet
        # (p times its area vector)
        summary["pressure"] = {"p": model.pressure, "volume": model.enclosed_volume(x),
                               "force": [float(v) for v in model.pressure_follower(x).sum(axis=0)]}


def _last_step(result) -> Optional[int]:
    """The step count of a result's last frame: dynamic steps plus Newton iterations (None: no result)."""
    return None if result is None else result.steps + (result.phases.get("newton") or {}).get("iterations", 0)


def run_scene(scene: Scene, out_dir: Optional[str] = None, record: Optional[bool] = None,
              progress: Optional[Callable] = None, log: Callable[[str], None] = lambda m: None,
              asm: Optional[Assembly] = None, x0: Optional[np.ndarray] = None) -> RunResult:
    """Run ``scene``; ``record`` overrides ``output.record``; ``out_dir`` overrides ``output.dir``;
    ``x0`` starts from an actuated shape on ``asm``'s mesh (no coarse ramp)."""
    from morphsim.pipeline.coarse import coarse_levels, ramp_fits
    from morphsim.io.output import run_summary, write_summary
    from morphsim.solvers.relax import solve

    from morphsim.base.machine import peak_memory_gb
    from morphsim.scene.provenance import provenance

    out_dir = out_dir or scene.output["dir"]
    record = scene.output["record"] if record is None else record
    t_all = time.perf_counter()
    prov = provenance(scene)                   # the scene as given (its hash: morphsim/scene/provenance.py)
    if asm is None:
        asm = assemble(scene)
    scene = asm.scene                          # as run: model.stretch: auto resolved
    model = asm.model
    log(f"mesh: {model.n_vertices} vertices, {model.n_triangles} triangles, {len(asm.interfaces)} interfaces"
        f" (trace {asm.timings['trace_s']:.2f} s, mesh {asm.timings['mesh_s']:.2f} s, "
        f"model {asm.timings['model_s']:.2f} s)")
    if asm.stretch_note:
        log(asm.stretch_note)
    if asm.fit_note:
        log(asm.fit_note)
    for w in asm.warnings:
        log(f"warning: {w}")

    os.makedirs(out_dir, exist_ok=True)
    recorder = None
    if record:
        from morphsim.io.record import Recorder

        recorder = Recorder(os.path.join(out_dir, "recording.rrd"), scene.name, model.T, properties=prov)
    series = None
    if scene.output.get("vtu_every"):
        from morphsim.io.series import Series

        series = Series(out_dir, scene.output["vtu_every"], field_data=prov)
    x_start = scene_initial_shape(asm) if x0 is None else x0
    # a staged actuation ramps on the scene's mesh (the coarse start ends at s = 1)
    levels = coarse_levels(scene, model) if x0 is None and len(scene.actuation) == 1 else []
    if levels and not ramp_fits(scene.solver, model):
        levels = []

    result = backend = fine_backend = None
    compile_s, note, stages = 0.0, "", None
    try:
        if levels:
            result, backend, compile_s, note = _multilevel(scene, asm, levels, recorder, progress, log, series)
            if note:
                log(note)
                if recorder is not None:
                    recorder.set_mesh(model.T)
                if series is not None:
                    series.restart()
        if result is None and len(scene.actuation) > 1:
            result, backend, compile_s, stages = _staged(scene, asm, x_start, recorder, progress, log, out_dir,
                                                         series, prov)
            fine_backend = backend
        elif result is None:
            backend, compile_s = make_backend(model, scene.solver, log)
            fine_backend = backend
            watch = _Watch(asm, recorder, progress, backend.energies, series=series)
            result = solve(backend, model, scene.solver, x_start, every=scene.output["every"],
                           observers=watch.observers, progress=watch.progress)
            if note:
                result.message = f"{note}. {result.message}".strip()
    finally:
        x = result.x if result is not None else fine_backend.get_state()[0] if fine_backend is not None else x_start
        # written even when the run stopped early (a crumpled state gets NaN strains)
        ev, es, eb = _write_state(asm, x, scene.actuation[-1],
                                  os.path.join(out_dir, "final.vtu") if scene.output["vtu"] else None, prov, series,
                                  last=True, step=_last_step(result))
        summary = run_summary(scene, asm, backend, result, ev, np.sum(es), np.sum(eb), time.perf_counter() - t_all,
                              compile_s)
        summary.update(prov)
        # the process's peak resident memory at the end of the run (one scene per `morphsim scene` process)
        summary["peak_memory_gb"] = peak_memory_gb()
        if series is not None:
            summary["series"] = {"pvd": "series.pvd", "frames": len(series.frames)}
        if stages is not None:
            summary["stages"] = stages
        if model.free is not None or model.f_ext is not None or model.has_contact or model.pressure:
            _experiment_summary(summary, model, result, x, scene.actuation[-1])
        write_summary(os.path.join(out_dir, "summary.json"), summary)
        if recorder is not None:
            recorder.close()
    return RunResult(summary=summary, assembly=asm, x=x, solve=result, out_dir=out_dir,
                     recording=recorder.path if recorder is not None else None)
