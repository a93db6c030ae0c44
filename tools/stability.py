"""Stability on stiff and extreme cases: run ``scenes/stability/*.yaml`` and write ``docs/stability.md``.

    python tools/stability.py                 # every case but the large mesh (about 5-10 min on 2 cores)
    python tools/stability.py --large         # also the ~200k-triangle mesh (4000 steps, a few minutes more)
    python tools/stability.py --cases thin sliver --no-measure

The cases are one sweep (:mod:`morphsim.sweep.engine`, ``vary: {base: [case files]}``): each case runs in its
own niced process through ``morphsim.pipeline.run.run_scene`` (the same path as ``morphsim scene``, called by
:func:`sweep_case`), into ``out/stability/runs/base=<case>/`` (``summary.json`` with this tool's row under
``stability``, ``final.vtu``); ``--workers`` cases at a time (default 1: the table reports wall times),
``--resume`` keeps the cases complete in ``out/stability``.  Per case the table
gives the outcome (converged, or stopped with the solver's message), steps, wall time, the final strain
(95th percentile outside the blunted zones; over all triangles when the blunted zones cover the sheet),
whether ``final.vtu`` holds finite positions, the mesh's minimum angle, and -- unless ``--no-measure`` --
the **measured stability limit** of the time step against the estimate ``morphsim.sim.scales.stable_dt``:
the largest ``dt`` whose undamped drift-kick dynamics from an equilibrium plus a small random perturbation
keeps its energy bounded over 300 steps (bisection, :func:`measured_dt_limit`), at the flat reference
(``s = 0``) and at the final state (``s = 1``, when converged).  The run uses ``dt_safety`` (1.2) times the
estimate, so a ratio ``limit / estimate`` below 1.2 means the default step is beyond the limit there.

A case passes when it converges, or stops with a message that says what to change, with finite
positions written -- never a silent NaN.  A run that hits its step limit while its residual has stopped
falling (less than a factor 2 over the second half of the s = 1 phase) is flagged as a problem: its
message (raise max_steps) does not say what to change.
"""
from __future__ import annotations

import argparse
import glob
import json
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASE_DIR = os.path.join(ROOT, "scenes", "stability")
ORDER = ["thin", "thick", "contraction_0.5", "contraction_0.3", "elongation_1.3", "swelling_1.2", "sliver",
         "abrupt_ramp", "large"]


# ----------------------------------------------------------------------------------------------
# the dynamic stability limit of the time step
# ----------------------------------------------------------------------------------------------
def measured_dt_limit(backend, model, x_eq, s: float, steps: int = 300, amplitude: float = 1e-6,
                      growth: float = 100.0, rel_tol: float = 0.01, seed: int = 0, dt_guess=None) -> dict:
    """Largest time step whose undamped dynamics stays bounded, by bisection.

    From the fixed state ``x_eq + dx`` (``x_eq`` an equilibrium at actuation ``s``; ``dx`` normal random,
    ``amplitude`` x the mean reference edge per component, seeded) with zero velocity, ``steps`` undamped
    drift-kick steps (``backend.step(s, dt, 0)``, the solver's own integrator) are taken; ``dt`` is stable
    when the excess energy ``kinetic + stretch + bend - E(x_eq)`` stays finite and below ``growth`` times
    its initial value (checked every 10 steps and at the end).  The bracket starts at
    ``[0.5, 4] x dt_guess`` (default ``stable_dt(model)``) and is widened until it brackets; bisection
    stops at ``rel_tol``.  Returns ``{"dt_limit", "estimate", "ratio", "evaluations"}``.
    """
    import numpy as np

    from morphsim.sim.scales import stable_dt

    est = stable_dt(model)
    guess = est if dt_guess is None else dt_guess
    x_eq = np.asarray(x_eq, dtype=np.float64)
    edge = float(np.mean(model.rest0))
    rng = np.random.default_rng(seed)
    x_p = x_eq + amplitude * edge * rng.standard_normal(x_eq.shape)
    zero = np.zeros_like(x_eq)

    def energy():
        return float(sum(backend.energies(s)))

    backend.set_state(x_eq, zero)
    e_eq = energy()
    backend.set_state(x_p, zero)
    e0 = energy() - e_eq
    if not e0 > 0:
        raise ValueError(f"the perturbation of amplitude {amplitude} adds no energy ({e0!r}); raise amplitude")
    calls = [0]

    def bounded(dt):
        calls[0] += 1
        backend.set_state(x_p, zero)
        for k in range(1, steps + 1):
            ke = float(backend.step(s, dt, 0.0)[0])
            if k % 10 == 0 or k == steps:
                e = ke + energy() - e_eq
                if not math.isfinite(e) or e > growth * e0:
                    return False
        return True

    lo, hi = 0.5 * guess, 4.0 * guess
    while not bounded(lo):
        hi, lo = lo, 0.5 * lo
        if lo < 1e-6 * guess:
            raise RuntimeError("no stable time step found down to 1e-6 x the estimate")
    while bounded(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1e3 * guess:
            raise RuntimeError("the dynamics stays bounded up to 1e3 x the estimate: no instability to find")
    while (hi - lo) > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        if bounded(mid):
            lo = mid
        else:
            hi = mid
    return {"dt_limit": lo, "estimate": est, "ratio": lo / est, "evaluations": calls[0]}


# ----------------------------------------------------------------------------------------------
# one case (in a subprocess)
# ----------------------------------------------------------------------------------------------
def run_case(path: str, out_root: str, measure: bool, max_steps=None, scene=None, out_dir=None) -> dict:
    """One case's row: ``path`` its scene file (``scene``: that scene as the sweep built it; ``out_dir``: its
    folder, default ``out_root/<case>``)."""
    import meshio
    import numpy as np

    from morphsim.pipeline.assemble import assemble
    from morphsim.geometry.mesh import mesh_quality
    from morphsim.pipeline.run import make_backend, run_scene
    from morphsim.scene.parse import load_scene

    scene = load_scene(path) if scene is None else scene
    case = os.path.splitext(os.path.basename(path))[0]
    if max_steps:
        scene = scene.with_overrides(solver={"max_steps": int(max_steps)})
    out_dir = out_dir or os.path.join(out_root, case)
    t = time.perf_counter()
    asm = assemble(scene)
    prep = time.perf_counter() - t
    q = mesh_quality(asm.mesh)
    res = run_scene(scene, out_dir=out_dir, record=False, asm=asm)
    s = res.summary
    vtu = os.path.join(out_dir, "final.vtu")
    finite = False
    if os.path.isfile(vtu):
        finite = bool(np.all(np.isfinite(meshio.read(vtu).points)))
    out_s = s["strain"]["outside"]
    row = {"case": case, "scene": scene.name, "triangles": s["triangles"], "min_angle": q.min_angle,
           "frac_below_10deg": None, "converged": s["converged"], "reason": s["reason"], "message": s["message"],
           "steps": s["steps"], "solve_s": s["solve_s"], "setup_s": s["setup_s"], "prep_s": prep,
           "strain_p95_outside": out_s["p95"], "outside_count": out_s["count"],
           "strain_p95_all": s["strain"]["all"]["p95"], "residual": s["residual"], "dt_stable": s["dt_stable"],
           "vtu_finite": finite, "summary_written": os.path.isfile(os.path.join(out_dir, "summary.json")),
           "thickness": scene.material.thickness, "edge": scene.edge, "damping": scene.solver["damping"],
           "stretch": scene.model["stretch"], "ramp_steps": s.get("ramp_steps"), "out_dir": out_dir}
    # is a run that hit its step limit still progressing?  residual at the end over the residual half-way
    # through the s = 1 phase (the history is kept every output.every steps)
    hist = [h for h in (res.solve.history if res.solve else []) if h["s"] >= 1.0]
    row["residual_trend"] = None
    if s["reason"] == "max_steps" and len(hist) >= 4:
        row["residual_trend"] = hist[-1]["residual"] / hist[len(hist) // 2]["residual"]
    X, T = asm.model.X, asm.model.T
    u = X[np.roll(T, -1, 1)] - X[T]
    v = X[np.roll(T, -2, 1)] - X[T]
    ang = np.degrees(np.arctan2(np.abs(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]), np.sum(u * v, -1))).min(1)
    row["frac_below_10deg"] = float(np.mean(ang < 10.0))
    if measure:
        be, _ = make_backend(asm.model, dict(scene.solver, backend="taichi"))
        flat = np.concatenate([X, np.zeros((len(X), 1))], axis=1)
        m0 = measured_dt_limit(be, asm.model, flat, 0.0)
        row["ratio_s0"] = m0["ratio"]
        if s["converged"]:
            m1 = measured_dt_limit(be, asm.model, res.x, 1.0)
            row["ratio_s1"] = m1["ratio"]
    return row


# ----------------------------------------------------------------------------------------------
# the table
# ----------------------------------------------------------------------------------------------
def verdict(r) -> str:
    if r.get("error"):
        return "PROBLEM: " + r["error"]
    if not r["vtu_finite"] or not r["summary_written"]:
        return "PROBLEM: outputs missing or not finite"
    if r["converged"] and r["message"]:
        return "ok: converged; the strain is over the bar and the message says what to change"
    if r["converged"]:
        return "ok"
    trend = r.get("residual_trend")
    if r["reason"] == "max_steps" and trend is not None and trend > 0.5 and "stalled" in r["message"]:
        return (f"stopped cleanly: stalled (residual x{trend:.2g} over the second half of the s = 1 phase), "
                "and the message says so")
    if r["reason"] == "max_steps" and trend is not None and trend > 0.5:
        return (f"PROBLEM: stalled (residual x{trend:.2g} over the second half of the s = 1 phase): the "
                "message's advice, more steps, does not help")
    if r["reason"] == "max_steps" and trend is not None and "stalled" in r["message"]:
        return f"PROBLEM: the message says stalled, but the residual fell x{trend:.2g} over the second half"
    if r["reason"] == "max_steps" and trend is not None:
        return f"slow: residual still falling (x{trend:.2g} over the second half); more steps help"
    if r["message"]:                                   # blowup, the finish's no_descent, ...
        return "stopped cleanly (message, finite state written)"
    return "PROBLEM: stopped without a message"


def fmt(v, spec=".3g"):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else format(v, spec)
    return str(v)


def write_markdown(rows, path):
    from morphsim.validation.check_scenes import machine

    L = ["# Stability on stiff and extreme cases", "",
         f"Generated by `tools/stability.py` on {machine()}, the default solver (Warp CPU, f64, the FIRE ramp on a "
         "coarse mesh where `solver.coarse: auto` gives one, then the Newton finish), dt_safety 1.2 unless the "
         "scene says otherwise (scenes: `scenes/stability/*.yaml`, each with a header comment; outputs in "
         "`out/stability/<case>/`).", "",
         "Columns: *outcome* -- converged, or the solver's stop reason and message; *wall* -- the solver loop "
         "(set-up and meshing apart); *strain p95* -- 95th percentile of the strain outside the blunted "
         "zones (10 thicknesses from the centres; marked *all* where those zones cover the whole sheet); "
         "*finite* -- `final.vtu` holds finite positions; *limit/est* -- the measured stability limit of the "
         "time step (bisection on undamped dynamics, energy bounded over 300 steps, from the flat state at "
         "s = 0 / from the final state at s = 1) over the estimate `stable_dt`: the run steps at 1.2 x the "
         "estimate, so a value below 1.2 is a step beyond the limit.", "",
         "| case | triangles | min angle (deg) | outcome | steps | wall (s) | strain p95 | finite | "
         "limit/est s=0 | limit/est s=1 | verdict |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("error"):
            L.append(f"| {r['case']} | | | error | | | | | | | {verdict(r)} |")
            continue
        outcome = "converged" if r["converged"] else f"stopped: {r['reason']} -- {r['message']}"
        if r["outside_count"]:
            strain = fmt(r["strain_p95_outside"])
        else:
            strain = f"{fmt(r['strain_p95_all'])} (all)"
        L.append(f"| {r['case']} | {r['triangles']} | {r['min_angle']:.1f} | {outcome} | {r['steps']} | "
                 f"{r['solve_s']:.1f} | {strain} | {'yes' if r['vtu_finite'] else 'NO'} | "
                 f"{fmt(r.get('ratio_s0'), '.2f')} | {fmt(r.get('ratio_s1'), '.2f')} | {verdict(r)} |")
    L += ["", NOTES, ""]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(L))


NOTES = """## Findings

**No silent NaN anywhere**: every case either converged or stopped with its reason and message, with
`summary.json` and a finite `final.vtu` written (the guard keeps the last checked state).  The time-step
estimate is a safe lower bound of the measured limit on every mesh here, thick (bending-dominated), thin,
sliver (3-degree triangles, springs and neo-Hookean) and strongly actuated: limit / estimate 1.36-1.94
(contractions: 2.7-7.2 at s = 0, because the estimate is the stiffer s = 1 bound).  Forcing the step
instead (`dt_safety` 5 straight into the solver, `tests/test_stability.py`) is caught at step 3
(undamped) or 6 (FIRE).

**With the Newton finish (the default since the end-game work; run through `morphsim.sweep.engine`)**: most
cases converge in the 2000-step ramp plus the finish; *thin* in 8814 (36897 with dynamics alone), both
*sliver* cases converge (they were slow at 100000 steps of dynamics), *abrupt_ramp* in the finish alone.
*contraction_0.3* and *abrupt_contraction_0.3* (springs at 70 % misfit) now stop in the finish (no positive
definite shifted Hessian: the crumpled spring membrane) with a message naming `model.stretch:
neo_hookean`, instead of blowing up in the dynamics.  *extreme_nh_0.45* (neo-Hookean, lambda_par 0.45, h
0.002, edge 0.04) converges with strain p95 0.0059 over the bar and says to refine the mesh (at edge 0.02:
2.45e-3, `docs/extreme_fine.md`).

**History: what changed since the first run of this suite** (the fixes it asked for, all applied; step
counts from dynamic relaxation before the Newton finish):

1. *kinetic_damping* locked into a flip-flop (velocity reset every other step): kinetic damping now caps the
   step at `sqrt(2) / omega_max`; it converges in about 5000 steps.
2. *contraction_0.5* stalled at residual 0.86 because the cone tip lay inside a triangle: the pattern centres
   are now mesh vertices (`assemble`, `conforming_mesh(points=...)`); it converges in 3243 steps.
3. *thin* (h = 0.001) wrinkled at the mesh scale under the 2000-step ramp and wandered for 100000 steps:
   `ramp_steps: auto` (0.1 periods of the slowest bending mode, about 9000 steps here) converges in 36897
   steps, strain p95 7e-4.
4. *contraction_0.3* (springs, 70 % circumferential misfit) still crumples and is caught by the guard; the
   assembly now warns that the programmed edges shrink to 0.30 of their length and names
   `model.stretch: neo_hookean` (a side run with it converged in 10177 steps, strain p95 0.0073), and the
   stop message carries that warning.
5. The step-limit message now tells a stalled run (median residual of the last quarter above 0.7 times the
   quarter before: more steps will not help, with what to try) from a slow one (raise `max_steps`): the
   two *sliver* cases are slow and say so (residual falling about x2 per 20000 steps; the 3-degree needles
   set a step 100 x smaller than the disc's).

6. ***abrupt_ramp*** (actuation switched on at once) **stalled** once the tip became a mesh vertex (it had
   converged in 4139 steps while the tip lay inside a triangle).  With the default bump (amplitude 0.1) the
   sheet reaches the cone but keeps a mesh-scale crumple (dihedral angles up to 0.7 rad, p99 0.2) in a FIRE
   limit cycle: residual 0.28, kinetic energy 8e-4 mu h area, strain 1-2 % everywhere, unchanged over
   100000 steps and at `dt_safety` 1.0 and 0.8 -- so not a time-step instability.  Side runs (30000 steps):
   FIRE at `dt_safety` 0.3 converges in 18589 steps, viscous damping in 16765, `initial_amplitude` 0.2 in
   2110.  **Fix (solver.py)**: when FIRE stalls at s = 1 with median residual above 1e-2 and kinetic energy
   above 2e-4 (after 20 logged frames), the driver hands over to viscous damping and says so; here the switch
   comes at step 10000 and the run converges at 24754 steps, strain p95 3.1e-4 (row above;
   `tests/test_stability.py`).  The thresholds keep clear of the plateaus of converging scenes (residual
   2e-4 - 4e-3, kinetic 1e-5 - 4.5e-5: a first version that switched at kinetic 1e-5 made `spirals` take
   108221 steps instead of 51567).  The same crumple signature (strain ~2e-2, kinetic ~6e-4, residual 0.27)
   was met on `scenes/axisym_twinning.yaml` at h = 0.005 with a 2000-step ramp; its shipped ramp of 6000
   steps avoids it.

**Large mesh** (198868 triangles, `--large`): 4000 steps stable at 36 ms a step, stopped by its step limit
with the state written, as designed (row from the first run of this suite); a converged run would need
~10^5 steps (about an hour here).
"""

NOTES_PLACEHOLDER = "<!-- notes -->"
#: environment of the sweep's runs: measure the stability limits ("1") or not ("0"); niceness of each run
MEASURE_ENV, NICE_ENV = "MORPHSIM_STABILITY_MEASURE", "MORPHSIM_STABILITY_NICE"


def sweep_case(scene, out_dir: str) -> dict:
    """The sweep's runner (``runner: tools/stability.py:sweep_case``): :func:`run_case` of the case in
    ``out_dir`` (its file from the run's ``params.json``, read as it is: the sweep varies only the file);
    returns the run's summary with the row under
    ``stability`` and writes it as the run's ``summary.json``."""
    from morphsim.io.output import write_summary

    os.nice(int(os.environ.get(NICE_ENV, "0")))
    with open(os.path.join(out_dir, "params.json")) as fh:
        path = json.load(fh)["base"]
    case = os.path.splitext(os.path.basename(path))[0]
    # the case file itself (its own solver.threads and all), not the sweep's defaults: the table as before
    row = run_case(path, os.path.dirname(out_dir), os.environ.get(MEASURE_ENV) == "1" and case != "large",
                   out_dir=out_dir)
    with open(os.path.join(out_dir, "summary.json")) as fh:
        summary = json.load(fh)
    summary["stability"] = row
    write_summary(os.path.join(out_dir, "summary.json"), summary)
    return summary


def run_cases(names, a) -> list:
    """The cases as one sweep on ``a.workers`` local workers: their rows (a case that failed: its error)."""
    from morphsim.sweep.engine import run_sweep
    from morphsim.sweep.spec import parse_sweep

    os.environ[MEASURE_ENV] = "0" if a.no_measure else "1"
    os.environ[NICE_ENV] = str(a.nice)
    raw = {"name": "stability", "base": os.path.join(CASE_DIR, names[0] + ".yaml"),
           "vary": {"base": [os.path.join(CASE_DIR, n + ".yaml") for n in names]},
           "collect": ["summary.stability"], "timeout_s": a.timeout,
           "runner": os.path.abspath(__file__) + ":sweep_case"}
    spec = parse_sweep(raw, os.path.join(CASE_DIR, "stability_sweep.yaml"))
    res = run_sweep(spec, a.out, workers=a.workers, resume=a.resume,
                    log=lambda m: print(f"morphsim: {m}", file=sys.stderr, flush=True))
    rows = []
    for r in res.rows:
        name = os.path.splitext(os.path.basename(r["base"]))[0]
        cell = r.get("summary.stability")
        row = json.loads(cell) if isinstance(cell, str) and cell else None
        if row is None:
            row = {"case": name, "error": r["error"] or "the run wrote no row"}
        rows.append(row)
        print(f"{name:20s} {r['run_s'] or 0:6.1f} s  " + json.dumps(
            {k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()
             if k in ("triangles", "min_angle", "converged", "reason", "steps", "solve_s", "strain_p95_outside",
                      "strain_p95_all", "vtu_finite", "ratio_s0", "ratio_s1", "error", "message")}), flush=True)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--large", action="store_true", help="also run the ~200k-triangle case")
    p.add_argument("--cases", nargs="+", help="case names (file names in scenes/stability without .yaml)")
    p.add_argument("--out", default=os.path.join(ROOT, "out", "stability"))
    p.add_argument("--md", default=os.path.join(ROOT, "docs", "stability.md"))
    p.add_argument("--json", default=os.path.join(ROOT, "out", "stability", "rows.json"))
    p.add_argument("--no-measure", action="store_true", help="skip the measured stability limits")
    p.add_argument("--timeout", type=float, default=900)
    p.add_argument("--nice", type=int, default=10)
    p.add_argument("--workers", type=int, default=1, help="cases at a time (default 1: the wall times are the table's)")
    p.add_argument("--resume", action="store_true", help="keep the cases complete in --out (morphsim sweep --resume)")
    p.add_argument("--notes", help="a Markdown file whose text replaces the notes placeholder")
    p.add_argument("--table-only", action="store_true", help="rewrite the Markdown from --json")
    a = p.parse_args()
    if a.table_only:
        rows = json.load(open(a.json))
    else:
        names = a.cases or [c for c in ORDER if c != "large" or a.large]
        extra = sorted(os.path.splitext(os.path.basename(f))[0] for f in glob.glob(os.path.join(CASE_DIR, "*.yaml")))
        if not a.cases:
            names += [c for c in extra if c not in ORDER]
        old = {r["case"]: r for r in json.load(open(a.json))} if os.path.isfile(a.json) else {}
        for row in run_cases(names, a):
            old[row["case"]] = row
        os.makedirs(os.path.dirname(a.json), exist_ok=True)
        order = {n: i for i, n in enumerate(ORDER)}
        rows = sorted(old.values(), key=lambda r: (order.get(r["case"], 99), r["case"]))
        json.dump(rows, open(a.json, "w"), indent=1)
    write_markdown(rows, a.md)
    if a.notes and os.path.isfile(a.notes):
        text = open(a.md, encoding="utf-8").read().replace(NOTES_PLACEHOLDER, open(a.notes, encoding="utf-8").read())
        open(a.md, "w", encoding="utf-8").write(text)
    bad = [r["case"] for r in rows if verdict(r).startswith("PROBLEM")]
    print(f"wrote {a.md}" + (f"; problems: {', '.join(bad)}" if bad else "; no problems"))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
