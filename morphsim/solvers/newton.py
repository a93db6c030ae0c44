"""The finish: a shifted (Levenberg-Marquardt / trust-region) Newton method on the discrete energy of
``morphsim/sim/model.py``.

Dynamic relaxation (``solver.py``) carries the sheet from flat to actuated and picks the branch; near
equilibrium it creeps along the soft, nearly isometric modes (bending costs ~h^3, so an explicit scheme
needs ~sqrt(condition number) steps).  This module finishes from there with second-order steps on the
same energy (the terms of :mod:`morphsim.sim.terms`):

* **Step.**  ``(H + lam M) d = -g`` with ``H`` the full (exact, unprojected) Hessian, the sum of the element
  Hessians on a fixed CSR pattern, ``M`` the lumped masses per dof and ``lam`` a shift in units of the
  slowest bending mode's ``omega_b^2``.  The shift removes the six rigid motions of the free sheet from the
  null space without pinning vertices (``LAM_MIN``: the rigid-motion pivots stay above round-off) and grows
  where the energy is non-convex: a shifted matrix that is not positive definite (its Cholesky factorisation
  fails) is retried with ``LAM_UP`` times the shift.  Measured on spirals.yaml (from the state the dynamic
  phase hands over): projected Newton (element Hessians clamped to PSD, the usual recipe) converged
  linearly at ~0.97 per iteration through the non-convex creep; the shifted full Hessian converges.
* **Linear solve.**  A direct sparse Cholesky factorisation of ``H + lam M`` (:class:`~morphsim.solvers.factor.Factor`: CHOLMOD,
  supernodal, from ``cvxopt``), its symbolic analysis (ordering, elimination tree) done once per mesh and
  only the numeric factorisation repeated.  Measured on spirals.yaml (30,090 dofs, Intel Xeon, 2 cores):
  numeric factorisation 0.13 s against 0.82 s for ``cholespy`` (simplicial, a new analysis each time),
  which made the PCG solver this replaced spend most of its time in 1,954 preconditioner solves (46.7 s
  against 21 s for the direct solve, same iterations).  Reusing the previous iteration's factor as a PCG
  preconditioner instead of factorising every iteration did not pay either (spirals.yaml: at most 8 PCG
  iterations before a new factor: 36 factorisations and 374 PCG iterations instead of 51 factorisations,
  an estimated 12.8 s against 10.0 s; a PCG iteration costs a tenth of a factorisation).  From ``REUSE_DOFS``
  unknowns on it does pay: CG on the last factor, to the inexact-Newton target ``forcing(residual)``, and a
  new factorisation where CG stalls; the factorisation then takes the Hessian's values over (freed, with the
  kernels' arrays, while it runs: the run's peak memory).
* **Acceptance.**  The ratio ``rho`` of the actual to the predicted (quadratic model) energy decrease:
  a full step with ``rho > ACCEPT_RHO`` is taken and the shift follows Nielsen's rule with a floor
  (``lam *= max(LAM_DEC, 1 - (2 rho - 1)^3)``).  A full step that fails is backtracked along its direction
  (``BACKTRACK``: one energy evaluation each, against one factorisation for a new shift); a shorter step
  that passes is taken and the shift grows as for ``rho = RHO_BACKTRACKED``.  Only when every length fails
  is the step rejected and the shift doubled, then quadrupled...  Measured on spirals.yaml: 76 iterations,
  25 rejected, with Nielsen's 1/3 floor and no backtracking; 44 iterations, none rejected, with both.
  Near the minimum the decrease falls below the round-off of the energy sum (``ROUNDOFF`` relative);
  there a step is taken when the gradient norm falls.
* **Step cap** (from a shape carried from a coarser mesh, ``step_cap``).  A direction that moves some vertex
  by more than ``STEP_CAP`` of its local edge (:func:`local_edge`) is scaled down to that before the line
  search, and a capped step that is taken updates the shift as a backtracked one (the quadratic model is
  trusted only that far: the shift must not fall).  A trust region in the vertices' displacement, with the
  shift as its multiplier, and a radius that grows where capped steps are predicted well (``CAP_GROW``; below
  ``REUSE_DOFS``).
* **Large meshes** (``REUSE_DOFS``): CG on the last factorisation to the inexact-Newton target
  (:func:`forcing`); where CG meets negative curvature of the shifted Hessian, a step along that direction to
  the trust region's edge (Steihaug's truncated CG; the step cap); after ``CONVEXIFY_FAILS`` failed
  factorisations at one point the factor of a positive semi-definite modification (membrane projected,
  bending Gauss-Newton) preconditions CG on the exact Hessian (its step, or its negative curvature), the
  modified Newton step only where that CG stalls.
* **Stop.**  ``residual = max_i |g_i| / (mu h edge)`` (the dynamic phase's residual) below ``tol``; or a
  stated reason: ``max_iter``, ``no_descent`` (no accepted step below ``LAM_MAX``), ``interrupted``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

import numpy as np

from morphsim.base.machine import release_free_heap
from morphsim.sim.terms import assembly
from morphsim.solvers.energies import NumpyEnergy, force_residual
from morphsim.solvers.factor import Factor

__all__ = ["NewtonResult", "newton", "forcing", "local_edge", "TOL", "MAX_ITER", "LAM_DEC", "LAM_DEC_LOCAL",
           "STEP_CAP", "cap_radius"]

TOL = 1e-8              # residual target (max vertex force / (mu h edge))
MAX_ITER = 200
LAM0 = 1.0              # initial shift, units of the slowest bending mode's omega^2 (omega_b^2)
LAM_UP = 4.0            # shift factor after a failed (not positive definite) factorisation
LAM_DEC = 0.5           # largest decrease of the shift after a good step (Nielsen's rule uses 1/3)
#: the same from a shape already near its minimum (a coarser mesh's equilibrium carried over,
#: ``solver.finish_only``): the shift can go fast.  Measured from the carried coarse shapes: cone.yaml 6 -> 5
#: iterations, spirals.yaml 9 -> 7 (0.25: 5 and 7), the same energies to 11 digits
LAM_DEC_LOCAL = 0.1
LAM_MIN = 1e-4          # units of omega_b^2: rigid-motion pivots stay above round-off (1e-8 made the full Hessian fail as "indefinite")
LAM_MAX = 1e12          # give up above this shift
ACCEPT_RHO = 1e-4       # accept a step whose actual decrease is this fraction of the predicted one
BACKTRACK = (0.5, 0.25)         # step lengths tried along a failed full step
RHO_BACKTRACKED = 0.2           # shift update of a backtracked step (as for a poor full step: lam *= 1.22)
#: the largest vertex displacement of a Newton step, in units of the vertex's local edge (:func:`local_edge`).
#: Measured (AMD EPYC, 2 cores) on the h 0.01 cone at lambda_par 0.85, edge 0.007 (161,462 triangles), Newton
#: on the scene's mesh from the shape carried from the edge-0.021 level: uncapped, the first full step (up to
#: 1.43 edges) lands where the shifted Hessian needs a shift of 6e6 omega_b^2: 17 iterations, 20 factorisations
#: (13 not positive definite), 76 s.  Capped at 0.25 / 0.5 / 1.0 edge with the shift held: 6 / 6 / 7
#: iterations, 2 factorisations, none indefinite, 22 / 26 / 31 s, the same energy (11 digits).  Capped
#: without holding the shift, the result depended on the cap (0.25: 11 iterations, 8 indefinite; 1.5: as
#: uncapped).  Only from carried shapes (``relax.finish_only``): after the dynamic ramp on the shipped scenes
#: the cap changed 19 of 37 paths, some to more iterations (spiral_circle_bisector's coarse Newton 26 -> 74)
STEP_CAP = 0.5
#: the step cap is a trust region's radius: it grows by ``CAP_GROW`` (up to ``CAP_MAX`` times ``STEP_CAP``) after a
#: capped full step whose energy decrease the quadratic model predicted to within ``CAP_GOOD_RHO`` (``|rho - 1|``),
#: and falls back by ``CAP_GROW`` (not below ``STEP_CAP``) after a backtracked step or one with ``rho`` below
#: ``CAP_POOR_RHO`` (Nocedal & Wright, algorithm 4.1, with the base cap as the smallest radius); on systems below
#: ``REUSE_DOFS`` (see the end of this note).  Measured (AMD
#: EPYC, 2 cores): the off-centre spiral at lambda_par 0.45, h 0.002, edge 0.01 (55,335 triangles, neo-Hookean),
#: Newton on the scene's mesh from the shape carried from the edge-0.03 level (its sheet 1.5 times as thick; the
#: scene's minimum lies up to 0.39 from it after the rigid motion is removed): with the fixed cap, 130 of 150
#: steps capped at about 0.003 with rho 1.0-1.2, the energy falling 6e-11 a step, not converged (140 s); with the
#: radius grown, 150 iterations got the energy to 1.97817e-7 against 1.98983e-7.  From the shape of the level at the
#: sheet's own thickness (:func:`morphsim.pipeline.coarse.auto_factors`) 38 iterations with the fixed cap, 34 with
#: the growing one.  Only below ``REUSE_DOFS``: at a million triangles (the spirals at lambda_par 0.85, h 0.004,
#: edge 0.0028) the growing radius let the shift fall faster, the reused factor then preconditioned CG worse and
#: one more factorisation followed (4 against 3, 349.7 against 294.8 s, the same 8 iterations and energy)
CAP_GROW = 2.0
CAP_MAX = 64.0
CAP_GOOD_RHO = 0.25
CAP_POOR_RHO = 0.25
ROUNDOFF = 64 * np.finfo(float).eps
#: from this many unknowns on, a factorisation is kept as the preconditioner of conjugate gradients on the next
#: iterations' shifted Hessians, and a new one is made only when CG does not reach ``REUSE_RTOL`` in
#: ``REUSE_MAX_CG`` iterations or meets negative curvature.  Below it, a factorisation costs no more than a few
#: CG iterations and every iteration factorises (measured, spirals.yaml, 30,090 unknowns: reuse took 36
#: factorisations and 374 CG iterations against 51 factorisations, an estimated 12.8 s against 10.0 s).
#: Measured (AMD EPYC, 2 cores, one process each): the h 0.004 cone at lambda_par 0.85, edge 0.0063 (199,208
#: triangles, 300,000 unknowns), Newton on the scene's mesh from the carried shape, 6 iterations either way to
#: the same energy (1.9318530881e-7): every iteration factorised, 7 factorisations, 79.9 s; with reuse, 3
#: factorisations and 4 steps by CG (86 iterations, 0.25 s each against 9 s a factorisation), 68.7 s.  The
#: shift falls tenfold an iteration from a carried shape, so the reused factor is that of a larger shift:
#: about 20 CG iterations a step
REUSE_DOFS = 150_000
REUSE_MAX_CG = 25               # CG iterations on a reused factor before a new factorisation
#: CG's tightest target, the residual of the shifted Newton system relative to the gradient (an inexact Newton
#: step: the energy's line search and rho judge it as any other)
REUSE_RTOL = 1e-5
#: CG's loosest target.  The target of a step is the forcing term ``eta = min(ETA_MAX, residual)`` of an
#: inexact Newton method (Dembo, Eisenstat & Steihaug 1982: ``eta`` of the order of the gradient keeps the
#: convergence quadratic), never below ``REUSE_RTOL``: far from the minimum the step is capped or damped by
#: the shift, and a direction solved to 1e-5 is wasted there.  Measured (AMD EPYC, 2 cores): the h 0.004 cone
#: at edge 0.0028 (1,007,932 triangles), Newton on the scene's mesh from the carried shape.  Every step to
#: 1e-5: 9 iterations, CG 6, 8, 11, 21, 19 and 25 iterations (the last failed: a new factor) at about 1 s
#: each, a factorisation 35-40 s, 254.7 s.  With the forcing term and ``REUSE_RATE_WINDOW``: 7 iterations, CG
#: 2, 4, 6, 9, 12 (given up: a new factor) and 4, 194.2 s; the same energy (2.0239964804e-7, 11 digits)
ETA_MAX = 1e-2
#: CG on a reused factor stops early when its residual's rate over the last this many iterations predicts that
#: the target is out of reach within ``REUSE_MAX_CG`` (the factorisation follows at once instead of after
#: ``REUSE_MAX_CG`` wasted iterations)
REUSE_RATE_WINDOW = 4
#: on large meshes (``REUSE_DOFS``), after this many factorisations at one point that were not positive definite, the
#: iteration's Hessian is modified to a positive semi-definite one: the membrane terms' element Hessians projected
#: (the springs' compressive transverse stiffness dropped) and the bending's Gauss-Newton part only (``2 w grad
#: theta grad theta^T``), factorised from the iteration's first shift (a modified Newton step, Nocedal & Wright
#: 3.4; the energy's line search judges it).  Measured (AMD EPYC, 2 cores): the h 0.01 cone at edge 0.0028
#: (1,007,932 triangles), Newton on the scene's mesh from the shape carried from the edge-0.0084 level (its apex
#: holds springs compressed by up to 15 %): the exact Hessian needed a shift of 2.7e8 omega_b^2, 14 failed
#: factorisations of about 20 s (the cell ran out of its 900 s); with the membrane alone projected the
#: factorisation still failed.  The modified step alone then crept (residual 0.1 to 0.3 after 8 iterations,
#: 300 s): the exact Hessian holds one negative eigenvalue, -5.9e6 omega_b^2, at the apex vertex and its first
#: ring (the apex's springs compressed to 0.68 of their length; every principal block of the vertices beyond
#: r 0.02 positive definite at a shift of 256), which the modified Hessian drops and CG on the exact one meets;
#: the steps along it found ever lower energies without converging (the springs there are unstable in the plane):
#: the neo-Hookean membrane converges (``assemble.NEO_HOOKEAN_EDGE_OVER_H``)
CONVEXIFY_FAILS = 2
#: what to try when the finish cannot go on (a crumpled or collapsed sheet, met under strong contraction)
HINT = ("try solver.finish: dynamic, a longer solver.ramp_steps, or model.stretch: neo_hookean under strong "
        "contraction")


@dataclass
class NewtonResult:
    x: np.ndarray
    iterations: int
    converged: bool
    reason: str                    # converged | max_iter | no_descent | interrupted
    residual: float
    energy: float
    wall_s: float
    history: List[dict] = field(default_factory=list)   # per iteration: residual, energy, rho, lam, alpha, step
    solver: str = "cholmod"
    message: str = ""
    factorisations: int = 0        # numeric factorisations (failed ones included)
    indefinite: int = 0            # factorisations that failed: the shifted Hessian was not positive definite
    rejected: int = 0              # directions the energy accepted at no step length
    backtracked: int = 0           # steps taken shorter than the full Newton step
    capped: int = 0                # steps scaled down to STEP_CAP of the local edge
    convexified: int = 0           # iterations whose Hessian's membrane part was projected (CONVEXIFY_FAILS)
    negative_curvature: int = 0    # steps along a direction of negative curvature met by CG (large meshes)
    cg_iterations: int = 0         # conjugate-gradient iterations on a reused factorisation (REUSE_DOFS)
    reused: int = 0                # Newton steps solved by CG on an earlier iteration's factorisation
    timings: dict = field(default_factory=dict)          # seconds: hessian, factor, solve, energy


def newton(model, x0, s: float = 1.0, tol: float = TOL, max_iter: int = MAX_ITER, lam0: Optional[float] = None,
           callback: Optional[Callable[[int, np.ndarray, float, float], None]] = None,
           compiled: bool = True, energy=None, lam_dec: float = LAM_DEC,
           step_cap: Optional[float] = None) -> NewtonResult:
    """Minimise the energy from ``x0`` (n, 3) at actuation ``s``; see the module docstring.  ``compiled``:
    springs, hinge and membrane Hessians from the Warp kernels of :mod:`morphsim.sim.terms.compiled` (else NumPy).
    ``energy``: what evaluates the energy and its gradient (:mod:`morphsim.solvers.energies`: ``NumpyEnergy``,
    the default, or ``BackendEnergy``).  ``lam_dec``: the largest decrease of the shift after a good step.
    ``step_cap``: a step's largest vertex move, in local edges (``STEP_CAP`` from a carried shape; None: no cap)."""
    from morphsim.sim.scales import bending_omega as bending_omega, scales

    t0 = time.perf_counter()
    sc = scales(model)
    pattern = assembly.HessianPattern(model)
    F = Factor(pattern)
    fixed, fixed_entries, mdof = _constrained(model, pattern)
    w2 = bending_omega(model) ** 2                     # slowest bending mode, 1 / time^2
    lam = LAM0 * w2 if lam0 is None else lam0
    lam_min, nu = LAM_MIN * w2, 2.0
    x = np.array(x0, dtype=np.float64)
    T = {"hessian": 0.0, "factor": 0.0, "solve": 0.0, "cg": 0.0, "energy": 0.0}
    reuse = pattern.n3 >= REUSE_DOFS
    ev = NumpyEnergy(model) if energy is None else energy

    def timed(key, fn, *a):
        t = time.perf_counter()
        out = fn(*a)
        T[key] += time.perf_counter() - t
        return out

    E = timed("energy", ev.energy, x, s)
    g = timed("energy", ev.gradient, x, s)
    history, reason, message = [], "max_iter", ""
    counts = {"factorisations": 0, "indefinite": 0, "rejected": 0, "backtracked": 0, "cg_iterations": 0,
              "reused": 0, "capped": 0, "convexified": 0, "negative_curvature": 0}
    cap_len = None if step_cap is None else step_cap * local_edge(model)
    radius = 1.0                     # the trust region's radius over cap_len (CAP_GROW)
    H, it, sticky = [], 0, False     # H: the iteration's Hessian values (see _step)

    r = force_residual(g, sc["force"])
    try:
        while it < max_iter:
            if r < tol:
                reason = "converged"
                break
            it += 1
            cg0, fac0, cv0 = counts["cg_iterations"], counts["factorisations"], counts["convexified"]
            status, d, lam, curv = _step(F, H, pattern, lambda c: _hessian(model, pattern, x, s, compiled, fixed,
                                         fixed_entries, c), mdof, lam, w2, g, reuse and forcing(r), counts, timed, ev,
                                         sticky)
            if status not in ("ok", "negative"):
                reason = "no_descent"
                what = ("the Hessian holds non-finite entries: a triangle or hinge has collapsed"
                        if status == "nonfinite" else
                        f"no positive definite shifted Hessian up to a shift of {LAM_MAX:g} omega_b^2")
                message = f"Newton stopped at iteration {it}: {what} (residual {r:.3g}); {HINT}"
                break
            d, capped, curv = _scaled(d, status, None if cap_len is None else radius * cap_len, model, counts,
                                      curv)
            step = _line_search(ev, x, s, E, g, d, curv, timed)
            if step is None:
                counts["rejected"] += 1
                lam *= nu
                nu *= 2.0
                if lam > LAM_MAX * w2:
                    reason = "no_descent"
                    message = (f"no energy decrease even with a shift of {lam / w2:.3g} omega_b^2 at iteration {it} "
                               f"(residual {r:.3g}); the state is the best found; {HINT}")
                    break
                continue
            alpha, rho, xt, Et, gt = step
            dE = Et - E
            x, E = xt, Et
            g = timed("energy", ev.gradient, x, s) if gt is None else gt
            r = force_residual(g, sc["force"])
            H, sticky = [], capped and counts["convexified"] > cv0
            counts["capped"] += capped
            radius = radius if reuse else cap_radius(radius, capped, alpha, rho)
            if alpha < 1.0 or capped:
                counts["backtracked"] += alpha < 1.0
                q = 1.0 - (2.0 * RHO_BACKTRACKED - 1.0) ** 3
            else:
                q = 1.0 - (2.0 * min(max(rho, 0.0), 1.0) - 1.0) ** 3 if math.isfinite(rho) else lam_dec
            lam = max(lam_min, lam * max(lam_dec, q))
            nu = 2.0
            history.append({"iteration": it, "residual": r, "energy": E, "energy_change": dE, "rho": rho,
                            "lam": lam / w2, "alpha": alpha, "capped": capped,
                            "step": alpha * float(np.max(_moves(d))),
                            "factorisations": counts["factorisations"] - fac0,
                            "cg_iterations": counts["cg_iterations"] - cg0})
            if callback is not None:
                callback(it, x, r, E)
    except KeyboardInterrupt:
        reason = "interrupted"
        message = f"interrupted at Newton iteration {it}"
    if reason == "max_iter":
        message = f"Newton stopped after {max_iter} iterations at residual {r:.3g} (target {tol:g})"
    return NewtonResult(x=x, iterations=it, converged=reason == "converged", reason=reason, residual=r, energy=E,
                        wall_s=time.perf_counter() - t0, history=history, message=message, timings=T, **counts)


def _constrained(model, pattern) -> tuple:
    """``(fixed dofs (3n,) bool or None, their CSR entries or None, the shift's masses per dof)``.  Constraints
    (clamps): their coordinates keep their values (identity rows and columns, no shift); the shift is still
    applied elsewhere (it damps the step), though the clamps, not it, remove the rigid motions."""
    mdof = np.repeat(model.mass, 3)
    if model.free is None:
        return None, None, mdof
    fixed = np.asarray(model.free).reshape(-1) == 0.0
    rows = pattern.entry_rows()
    return fixed, fixed[rows] | fixed[pattern.indices], np.where(fixed, 0.0, mdof)


def _hessian(model, pattern, x, s, compiled, fixed, fixed_entries, convex: bool = False) -> np.ndarray:
    """The CSR values of the full Hessian at ``x``: the terms', the contact planes' and the pressure's, with
    identity rows and columns on constrained coordinates (``convex``: the terms' positive semi-definite
    modification, :data:`CONVEXIFY_FAILS`)."""
    H = pattern.data(x, s, False, compiled, convex=convex)
    if model.has_contact:                    # the planes' penalty: 2 k d on the z diagonal
        H[pattern.diag[2::3]] += model.contact_stiffness_z(x, s)
    if model.pressure:                       # -p V: blocks between a triangle's corners
        pattern.add_triangle_blocks(H, model.pressure_hessian_blocks(x))
    if fixed_entries is not None:           # constrained coordinates: identity rows and columns
        H[fixed_entries] = 0.0
        H[pattern.diag[fixed]] = 1.0
    return H


def _step(F: Factor, H: list, pattern, hessian, mdof, lam: float, w2: float, g, rtol, counts: dict, timed,
          ev, sticky: bool = False) -> tuple:
    """:func:`_direction` on the iteration's Hessian (``H``: the list holding its values, filled here by
    ``hessian(convex)`` where empty; a factorisation may take them over).  On large meshes (``rtol`` given),
    after ``CONVEXIFY_FAILS`` failed factorisations of the exact Hessian (at once where ``sticky``: the last
    iteration's step was modified and capped, the shape still far from its minimum), the modified (convex)
    Hessian is factorised from the shift ``lam`` and preconditions CG on the exact one: its step where CG
    converges, a direction of negative curvature where CG meets one (``"negative"``), else the modified step."""
    release = getattr(ev, "release", None)
    if not H:
        H.append(timed("hessian", hessian, False))
    out = _direction(F, H, pattern, mdof, lam, w2, g, rtol, counts, timed, release,
                     max_fails=(0 if sticky else CONVEXIFY_FAILS) if rtol else None)
    if out[0] != "stalled":
        return out
    counts["convexified"] += 1
    H.clear()
    H.append(timed("hessian", hessian, True))
    status, lam = _factor_shifted(F, H, mdof, lam, w2, counts, timed, take=True)
    if status != "ok":
        return status, None, lam, None
    H.append(timed("hessian", hessian, False))      # the exact values again (the failed factorisations took them)
    out = _direction(F, H, pattern, mdof, lam, w2, g, rtol, counts, timed, release, max_fails=0)
    if out[0] != "stalled":
        return out
    d = timed("solve", F.solve, -g.reshape(-1))      # the modified Newton step, judged by the exact model
    k = float(d @ (pattern.matrix(H[0]) @ d))
    H.clear()
    return "ok", d, lam, _along(d, k)


def forcing(residual: float) -> float:
    """CG's target on a reused factor at a force residual ``residual`` (``ETA_MAX``, ``REUSE_RTOL``)."""
    return min(ETA_MAX, max(REUSE_RTOL, residual))


def _direction(F: Factor, H: list, pattern, mdof, lam: float, w2: float, g, rtol, counts: dict, timed,
               release=None, max_fails=None) -> tuple:
    """``(status, d, lam, curv)``: the shifted Newton step ``(H + lam M) d = -g``, by CG to ``rtol`` on the
    factor of an earlier iteration where ``rtol`` is given (large meshes) and CG converges, else by a new
    factorisation with the shift grown until positive definite (:func:`_factor_shifted`).  ``H``: a list
    holding the iteration's Hessian values.  On large meshes (``rtol`` given) the solve frees what it does not
    need: ``release()`` (the energy's kernels: ``BackendEnergy.release``), the pattern's compiled-Hessian
    arrays, and the Hessian's values once CG is done or a factorisation has taken them over (``H`` emptied).
    Measured at a million triangles (the h 0.004 cone, AMD EPYC): the run's peak 8.77 -> 7.90 GB.
    ``status``: "ok", "negative" (CG met a direction ``p`` of negative curvature of ``H + lam M`` at its iterate
    ``x``: ``d`` is ``(x, p, x.H.x, x.H.p, p.H.p)``, the step ``x + tau p`` the caller's, :func:`_scaled`; large
    meshes), "nonfinite" (the Hessian holds NaN or inf), "indefinite"
    (no positive definite shifted Hessian up to ``LAM_MAX``; ``d`` None) or "stalled" (``max_fails``
    factorisations failed; ``max_fails`` 0: none tried).  ``curv(v)``: ``v . H v`` for ``v`` along ``d``."""
    b = -g.reshape(-1)
    if rtol:                       # large meshes: what the solve does not need is freed while it runs
        if release is not None:
            release()
        pattern.release_kernels()
    if rtol and F.ready:
        Hm, negative = pattern.matrix(H[0]), []
        d = timed("cg", _reused_solve, F, Hm, lam, mdof, b, counts, rtol, negative)
        if d is not None or negative:
            if d is None:          # Steihaug: CG's iterate and the direction of negative curvature, their H-products
                xk, p = negative[0]
                Hp = Hm @ p
                d = (xk, p, float(xk @ (Hm @ xk)), float(xk @ Hp), float(p @ Hp))
                curv = None
            else:
                curv = _along(d, float(d @ (Hm @ d)))
            del Hm
            H.clear()              # (a rejected step makes the Hessian again)
            return ("ok" if curv else "negative"), d, lam, curv
        del Hm
    if not np.all(np.isfinite(H[0])):
        return "nonfinite", None, lam, None
    if max_fails == 0:
        return "stalled", None, lam, None
    status, lam = _factor_shifted(F, H, mdof, lam, w2, counts, timed, take=bool(rtol), max_fails=max_fails)
    if status != "ok":
        return status, None, lam, None
    d = timed("solve", F.solve, b)
    if H:
        Hm = pattern.matrix(H[0])
        return "ok", d, lam, lambda v: float(v @ (Hm @ v))
    # H taken over: d . H d = b . d - lam d . M d, as (H + lam M) d = b; the shift's part is not lost to
    # cancellation in the predicted decrease, which holds it again (0.5 d.H.d + lam d.M.d)
    return "ok", d, lam, _along(d, float(b @ d) - lam * float(d @ (mdof * d)))


def _along(d: np.ndarray, k: float):
    """The curvature ``v . H v`` for ``v`` along ``d``, from ``k = d . H d`` (nothing of ``H`` kept)."""
    dd = float(d @ d)
    return lambda v: k * (float(v @ d) / dd) ** 2


def _factor_shifted(F: Factor, H: list, mdof: np.ndarray, lam: float, w2: float, counts: dict, timed,
                    take: bool = False, max_fails: Optional[int] = None) -> tuple:
    """Factorise ``H[0] + lam M``, multiplying the shift by ``LAM_UP`` while the matrix is not positive
    definite (up to ``LAM_MAX omega_b^2``).  ``take``: the factor takes the values over (``H`` emptied; they
    and the heap's free pages are released before the numeric factorisation; later shifts are added to the
    factor's own copy).  Returns ``(status, lam)``: "ok", "indefinite" (none up to ``LAM_MAX``) or "stalled"
    (``max_fails`` failed)."""
    loaded, fails = None, 0
    while lam <= LAM_MAX * w2:
        if H:
            F.load(H if take else H[0], lam * mdof)
        else:
            F.add_to_diagonal((lam - loaded) * mdof)
        if take:
            release_free_heap()
        loaded = lam
        counts["factorisations"] += 1
        if timed("factor", F.numeric):
            return "ok", lam
        counts["indefinite"] += 1                  # H + lam M is not positive definite: shift more
        fails += 1
        if max_fails is not None and fails >= max_fails:
            return "stalled", lam
        lam *= LAM_UP
    return "indefinite", lam


def _reused_solve(F: Factor, Hm, lam: float, mdof: np.ndarray, b: np.ndarray, counts: dict,
                  rtol: float = REUSE_RTOL, negative: Optional[list] = None):
    """The shifted Newton system ``(H + lam M) d = b`` by conjugate gradients preconditioned with the factor ``F``
    of an earlier iteration's shifted Hessian (``REUSE_DOFS``) to a residual ``rtol |b|``; constrained
    coordinates keep identity rows (as in the factorised matrix).  Returns ``d``, or None where CG met
    negative curvature (the shifted Hessian is not positive definite: the caller factorises, growing the
    shift; CG's iterate ``x`` and the direction ``p``, with ``p . (H + lam M) p <= 0`` and ``p . r >= 0`` for CG's
    residual ``r``, are appended to ``negative`` where given: Steihaug's), or did not reach ``rtol`` in ``REUSE_MAX_CG`` iterations, or its rate over the last
    ``REUSE_RATE_WINDOW`` iterations says it will not."""
    shift = lam * mdof

    def A(v):
        return Hm @ v + shift * v

    x = np.zeros_like(b)
    r = b.copy()
    z = F.solve(r)
    p = z.copy()
    rz = float(r @ z)
    bn = float(np.linalg.norm(b))
    rel = [1.0]                                     # |r| / |b| after each iteration
    for k in range(1, REUSE_MAX_CG + 1):
        q = A(p)
        pq = float(p @ q)
        counts["cg_iterations"] += 1
        if not pq > 0.0:
            if negative is not None and np.isfinite(pq):
                negative.append((x.copy(), p.copy()))
            return None
        a = rz / pq
        x += a * p
        r -= a * q
        rel.append(float(np.linalg.norm(r)) / bn)
        if rel[-1] <= rtol:
            counts["reused"] += 1
            return x
        if k >= REUSE_RATE_WINDOW and _out_of_reach(rel, rtol):
            return None
        z = F.solve(r)
        rz, rz_old = float(r @ z), rz
        p = z + (rz / rz_old) * p
    return None


def _out_of_reach(rel: list, rtol: float) -> bool:
    """Whether CG's residuals ``rel`` (relative, one per iteration), continued at their rate over the last
    ``REUSE_RATE_WINDOW`` iterations, stay above ``rtol`` after ``REUSE_MAX_CG`` iterations.  The rate is that
    of the smallest residual so far (CG's residual norm need not fall every iteration: a single rise would
    read as a stall)."""
    k = len(rel) - 1
    low = np.minimum.accumulate(rel)
    rate = (low[-1] / low[-1 - REUSE_RATE_WINDOW]) ** (1.0 / REUSE_RATE_WINDOW)
    if not rate < 1.0:
        return True
    return k + math.log(rtol / low[-1]) / math.log(rate) > REUSE_MAX_CG


def local_edge(model) -> np.ndarray:
    """``(n,)`` each vertex's local edge: the smallest, over its triangles, of the triangle's mean edge, each
    edge the shorter of its reference and programmed lengths (model length units)."""
    per_tri = np.minimum(model.rest0, model.rest1).mean(axis=1)
    out = np.full(len(model.X), np.inf)
    np.minimum.at(out, model.T.reshape(-1), np.repeat(per_tri, 3))
    return out


def _scaled(d, status: str, cap_len, model, counts: dict, curv) -> tuple:
    """``(d, capped, curv)``: a Newton step ``d`` capped (:func:`_capped`; ``cap_len`` None: as it is), or, where
    CG met negative curvature (``status`` "negative", ``d = (x, p, x.H.x, x.H.p, p.H.p)``), Steihaug's step
    ``x + tau p`` to the edge of the trust region: ``tau >= 0`` the largest at which no vertex moves more than
    its cap (``STEP_CAP`` local edges where ``cap_len`` is None; ``x`` alone scaled to it where it goes
    farther), with the curvature ``d.H.d`` of that step for the line search."""
    if status != "negative":
        return ((d, False) if cap_len is None else _capped(d, cap_len)) + (curv,)
    counts["negative_curvature"] += 1
    x, p, xHx, xHp, pHp = d
    cap = cap_len if cap_len is not None else STEP_CAP * local_edge(model)
    X, P = x.reshape(-1, 3), p.reshape(-1, 3)
    xx, pp, xp = np.sum(X * X, axis=1), np.sum(P * P, axis=1), np.sum(X * P, axis=1)
    over = float(np.max(np.sqrt(xx) / cap))
    if over >= 1.0:
        d, k = x / over, xHx / over ** 2
    else:
        m = pp > 0.0
        tau = float(np.min((-xp[m] + np.sqrt(xp[m] ** 2 + pp[m] * (cap[m] ** 2 - xx[m]))) / pp[m]))
        d, k = x + tau * p, xHx + 2.0 * tau * xHp + tau * tau * pHp
    return d, True, _along(d, k)


def cap_radius(radius: float, capped: bool, alpha: float, rho: float) -> float:
    """The step cap's next radius (in units of ``STEP_CAP`` local edges) after a step taken at length ``alpha``
    with the ratio ``rho`` of its actual to its predicted decrease: grown where a capped full step was
    predicted well, reduced where the step was backtracked or poorly predicted (:data:`CAP_GROW`)."""
    if alpha < 1.0 or not rho >= CAP_POOR_RHO:
        return max(1.0, radius / CAP_GROW)
    if capped and abs(rho - 1.0) <= CAP_GOOD_RHO:
        return min(CAP_MAX, radius * CAP_GROW)
    return radius


def _moves(d: np.ndarray) -> np.ndarray:
    """``(n,)`` each vertex's displacement length in the step ``d`` (3n,)."""
    return np.sqrt(np.sum(d.reshape(-1, 3) ** 2, axis=1))


def _capped(d: np.ndarray, cap_len: np.ndarray) -> tuple:
    """``(d, capped)``: the step ``d`` (3n,) scaled so that no vertex moves more than ``cap_len`` (n,)
    (``STEP_CAP`` of its local edge), and whether it was."""
    ratio = float(np.max(_moves(d) / cap_len))
    if not ratio > 1.0:                       # (a NaN step is left to the line search, which rejects it)
        return d, False
    return d / ratio, True


def _line_search(ev, x, s, E, g, d, curv, timed) -> Optional[tuple]:
    """The full step ``d`` and its backtracked lengths (``BACKTRACK``) judged by ``rho``, the actual over the
    quadratic model's predicted decrease; near the minimum (a change below ``ROUNDOFF``) by the gradient
    norm.  ``curv(d)``: the curvature ``d . H d``.  Returns ``(alpha, rho, x_new, E_new, g_new or None)`` of
    the first accepted length, or None."""
    gv = g.reshape(-1)
    gd, dHd = float(gv @ d), curv(d)
    for alpha in (1.0,) + BACKTRACK:
        pred = -(alpha * gd + 0.5 * alpha * alpha * dHd)
        xt = x + alpha * d.reshape(-1, 3)
        Et = timed("energy", ev.energy, xt, s)
        rho = (E - Et) / pred if pred > 0 else -math.inf
        gt = None
        accepted = math.isfinite(Et) and rho > ACCEPT_RHO
        if not accepted and alpha == 1.0 and math.isfinite(Et) and abs(Et - E) <= ROUNDOFF * max(abs(E), 1e-300):
            gt = timed("energy", ev.gradient, xt, s)   # decrease below round-off: judge by the gradient
            accepted = np.linalg.norm(gt) < np.linalg.norm(g)
        if accepted:
            return alpha, rho, xt, Et, gt
    return None
