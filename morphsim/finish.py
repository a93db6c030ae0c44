"""The finish: a shifted (Levenberg-Marquardt / trust-region) Newton method on the discrete energy of
``morphsim/model.py``.

Dynamic relaxation (``solver.py``) carries the sheet from flat to actuated and picks the branch; near
equilibrium it creeps along the soft, nearly isometric modes (bending costs ~h^3, so an explicit scheme
needs ~sqrt(condition number) steps).  This module finishes from there with second-order steps on the
same energy (the terms of :mod:`morphsim.terms`):

* **Step.**  ``(H + lam M) d = -g`` with ``H`` the full Hessian (the sum of the element Hessians, fixed
  CSR pattern), ``M`` the lumped masses per dof and ``lam`` a shift in units of the slowest bending mode's
  ``omega_b^2``.  The shift removes the six rigid motions of the free sheet from the null space without
  pinning vertices (``LAM_MIN``: the rigid-motion pivots stay above round-off) and grows where the energy
  is non-convex.  Measured on spirals.yaml: projected Newton (element Hessians clamped to PSD, the usual
  recipe) converged linearly at a rate of ~0.97 per iteration through the non-convex creep, and the shifted
  full Hessian went from the same state to residual 2e-11 in 82 iterations.
* **Linear solves.**  Preconditioned conjugate gradients (:func:`pcg`) on the shifted full Hessian, with a
  sparse Cholesky factor of the *projected* shifted Hessian as preconditioner (positive definite, so it
  never fails), renewed when PCG needs more than ``PCG_MAX`` iterations (a factorisation costs ~60 PCG
  iterations); PCG meeting negative curvature means the shifted full Hessian is indefinite: the shift grows
  (after ``MAX_INDEFINITE`` in a row the projected Newton step is taken).  Inexact Newton: the PCG
  tolerance is ``sqrt(residual)`` between ``PCG_TOL`` and ``PCG_TOL_MAX``.
* **Acceptance.**  The ratio ``rho`` of the actual to the predicted (quadratic model) energy decrease:
  steps with ``rho > ACCEPT_RHO`` are taken and the shift follows Nielsen's rule
  (``lam *= max(1/3, 1 - (2 rho - 1)^3)``); others are rejected and the shift doubles, then quadruples...
  Near the minimum the decrease falls below the round-off of the energy sum (``ROUNDOFF`` relative); there
  a step is taken when the gradient norm falls.
* **Factor.**  ``cholespy`` (CHOLMOD inside, a wheel on PyPI), else SciPy's SuperLU (``splu``); measured
  in the README (Dependencies).
* **Stop.**  ``residual = max_i |g_i| / (mu h edge)`` (the dynamic phase's residual) below ``tol``; or a
  stated reason: ``max_iter``, ``no_descent`` (no accepted step below ``LAM_MAX``), ``interrupted``.
"""
from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

import numpy as np

from .terms import assembly

__all__ = ["NewtonResult", "newton", "Factor", "NotPositiveDefinite", "pcg", "TOL", "MAX_ITER"]

TOL = 1e-8              # residual target (max vertex force / (mu h edge))
MAX_ITER = 200
LAM_UP = 4.0
LAM0 = 1.0              # initial shift, units of the slowest bending mode's omega^2 (omega_b^2)
LAM_MAX = 1e12          # give up above this shift
ACCEPT_RHO = 1e-4       # accept a step whose actual decrease is this fraction of the predicted one
MAX_INDEFINITE = 4      # indefinite answers in a row before the projected Hessian is used
PCG_TOL = 1e-3          # tightest relative residual of the inexact solves (PCG_TOL_MAX far from the minimum:
PCG_TOL_MAX = 1e-1      # the forcing term is sqrt(residual) between the two)
PCG_MAX = 60            # PCG iterations before the factor is renewed (one iteration costs ~1/60 of a factorisation)
LAM_MIN = 1e-4          # units of omega_b^2: rigid-motion pivots stay above round-off (1e-8 made the full Hessian fail as "indefinite")
ROUNDOFF = 64 * np.finfo(float).eps


@dataclass
class NewtonResult:
    x: np.ndarray
    iterations: int
    converged: bool
    reason: str                    # converged | max_iter | line_search | interrupted
    residual: float
    energy: float
    wall_s: float
    history: List[dict] = field(default_factory=list)   # per iteration: residual, energy, step, lam, alpha
    solver: str = ""
    message: str = ""
    factorisations: int = 0
    projected: int = 0             # factorisations of the projected Hessian (the full one was indefinite)
    rejected: int = 0              # trial steps the energy did not accept
    pcg_iterations: int = 0


@contextlib.contextmanager
def _quiet_stderr():
    """Silence the C library's writes to file descriptors 1 and 2 for the duration."""
    fds = []
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
            fds.append(stream.fileno())
        except (AttributeError, ValueError, OSError):
            pass
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as null:
            for fd in fds:
                os.dup2(null.fileno(), fd)
            yield
    finally:
        for fd, sv in zip(fds, saved):
            os.dup2(sv, fd)
            os.close(sv)


class NotPositiveDefinite(ValueError):
    """The matrix given to :class:`Factor` is not positive definite."""


class Factor:
    """A sparse Cholesky factor of a symmetric positive definite matrix in the pattern's CSR layout:
    ``cholespy`` (CHOLMOD inside, a wheel on PyPI) when installed, else SciPy's SuperLU (``splu``, which
    cannot tell an indefinite matrix; positive definiteness is then checked by the caller's PCG)."""

    def __init__(self, pattern, data, backend: str = "auto"):
        self.name = backend
        if backend == "auto":
            try:
                import cholespy  # noqa: F401
                self.name = "cholespy"
            except ImportError:
                self.name = "splu"
        if self.name == "cholespy":
            from cholespy import CholeskySolverD, MatrixType
            try:
                with _quiet_stderr():           # CHOLMOD prints a warning for an indefinite matrix
                    self._S = CholeskySolverD(pattern.n3, pattern.indptr, pattern.indices,
                                              np.ascontiguousarray(data), MatrixType.CSR)
            except ValueError as err:
                raise NotPositiveDefinite(str(err)) from None
        else:
            from scipy.sparse.linalg import splu
            self._S = splu(pattern.matrix(data).tocsc(), permc_spec="MMD_AT_PLUS_A")

    def solve(self, b):
        if self.name == "cholespy":
            out = np.zeros_like(b)
            self._S.solve(np.ascontiguousarray(b), out)
            return out
        return self._S.solve(b)


def pcg(A, b, precond, tol: float, maxiter: int):
    """Preconditioned conjugate gradients for ``A d = b`` (``A`` a sparse matrix, ``precond`` a callable).
    Returns ``(d, iterations, status)``: status ``ok``, ``maxiter`` or ``indefinite`` (``p.A p <= 0``, the
    matrix is not positive definite along the search direction)."""
    d = np.zeros_like(b)
    r = b.copy()
    z = precond(r)
    p = z.copy()
    rz = float(r @ z)
    bn = float(np.linalg.norm(b))
    for k in range(1, maxiter + 1):
        Ap = A @ p
        pAp = float(p @ Ap)
        if pAp <= 0.0 or not math.isfinite(pAp):
            return d, k, "indefinite"
        a = rz / pAp
        d += a * p
        r -= a * Ap
        if np.linalg.norm(r) <= tol * bn:
            return d, k, "ok"
        z = precond(r)
        rz_new = float(r @ z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return d, maxiter, "maxiter"


def newton(model, x0, s: float = 1.0, tol: float = TOL, max_iter: int = MAX_ITER, lam0: Optional[float] = None,
           callback: Optional[Callable[[int, np.ndarray, float, float], None]] = None,
           factor_backend: str = "auto") -> NewtonResult:
    """Minimise the energy from ``x0`` (n, 3) at actuation ``s``; see the module docstring."""
    from .solver import _bending_omega, scales

    t0 = time.perf_counter()
    sc = scales(model)
    pattern = assembly.HessianPattern(model)
    mdof = np.repeat(model.mass, 3)
    w2 = _bending_omega(model) ** 2                     # slowest bending mode, 1 / time^2
    lam = LAM0 * w2 if lam0 is None else lam0
    lam_min = LAM_MIN * w2
    nu = 2.0
    x = np.array(x0, dtype=np.float64)
    E = assembly.energy(model, x, s)
    g = assembly.gradient(model, x, s)
    history: List[dict] = []
    reason, message = "max_iter", ""
    counts = {"factorisations": 0, "projected": 0, "rejected": 0, "pcg": 0}
    H = None
    name = factor_backend
    it = 0

    def resid(g):
        return float(np.sqrt(np.max(np.sum(g * g, axis=1)))) / sc["force"]

    state = {"F": None, "indefinite": 0}

    def forcing():
        """Relative PCG tolerance (inexact Newton): loose far from the minimum, tight near it."""
        return min(PCG_TOL_MAX, max(PCG_TOL, math.sqrt(r)))

    def step_direction(H, lam, x):
        """``(d, kind)`` for ``(H + lam M) d = -g``: PCG preconditioned by the last factor while it converges
        in ``PCG_MAX`` iterations, else a new factor; ``(None, "indefinite")`` when the shifted matrix is not
        positive definite.  After ``MAX_INDEFINITE`` such answers in a row the projected Hessian is used."""
        A = H.copy()
        A[pattern.diag] += lam * mdof
        b = -g.reshape(-1)
        if state["F"] is not None:
            d, k, status = pcg(pattern.matrix(A), b, state["F"].solve, forcing(), PCG_MAX)
            counts["pcg"] += k
            if status == "ok":
                state["indefinite"] = 0
                return d, "pcg"
            if status == "indefinite":
                state["indefinite"] += 1
                return None, "indefinite"
        # a new factor, of the projected Hessian (positive definite with the shift: it never fails); PCG then
        # solves with the full Hessian, so the step is the Newton step of the true energy wherever the
        # shifted full Hessian is positive definite
        P = pattern.data(x, s, project=True)
        P[pattern.diag] += lam * mdof
        counts["factorisations"] += 1
        state["F"] = Factor(pattern, P, factor_backend)
        d, k, status = pcg(pattern.matrix(A), b, state["F"].solve, forcing(), PCG_MAX)
        counts["pcg"] += k
        if status == "indefinite":
            state["indefinite"] += 1
            if state["indefinite"] < MAX_INDEFINITE:
                return None, "indefinite"
            return state["F"].solve(b), "projected"        # the projected Newton step
        state["indefinite"] = 0
        return d, "full"

    r = resid(g)
    try:
        while it < max_iter:
            if r < tol:
                reason = "converged"
                break
            it += 1
            if H is None:
                H = pattern.data(x, s, project=False)
            d, kind = None, "full"
            while d is None and lam <= LAM_MAX * w2:
                d, kind = step_direction(H, lam, x)
                if d is None:                               # H + lam M is indefinite: shift more
                    lam *= LAM_UP
            if d is None:
                reason = "no_descent"
                message = f"no positive definite shifted Hessian up to a shift of {LAM_MAX:g} omega_b^2 (residual {r:.3g})"
                break
            pred = -(float(g.reshape(-1) @ d) + 0.5 * float(d @ (pattern.matrix(H) @ d)))
            xt = x + d.reshape(-1, 3)
            Et = assembly.energy(model, xt, s)
            noise = ROUNDOFF * max(abs(E), 1e-300)
            rho = (E - Et) / pred if pred > 0 else -math.inf
            accepted = math.isfinite(Et) and rho > ACCEPT_RHO
            gt = None
            if not accepted and math.isfinite(Et) and abs(Et - E) <= noise:
                gt = assembly.gradient(model, xt, s)          # decrease below round-off: judge by the gradient
                accepted = np.linalg.norm(gt) < np.linalg.norm(g)
            if accepted:
                dE = Et - E
                x, E = xt, Et
                g = assembly.gradient(model, x, s) if gt is None else gt
                r = resid(g)
                H = None
                q = 1.0 - (2.0 * min(max(rho, 0.0), 1.0) - 1.0) ** 3 if math.isfinite(rho) else 1 / 3
                lam = max(lam_min, lam * max(1.0 / 3.0, q))
                nu = 2.0
                history.append({"iteration": it, "residual": r, "energy": E, "energy_change": dE, "rho": rho,
                                "lam": lam / w2, "direction": kind,
                                "step": float(np.sqrt(np.max(np.sum(d.reshape(-1, 3) ** 2, axis=1))))})
                if callback is not None:
                    callback(it, x, r, E)
            else:
                counts["rejected"] += 1
                lam *= nu
                nu *= 2.0
                if lam > LAM_MAX * w2:
                    reason = "no_descent"
                    message = (f"no energy decrease even with a shift of {lam / w2:.3g} omega_b^2 at iteration {it} "
                               f"(residual {r:.3g}); the state is the best found")
                    break
    except KeyboardInterrupt:
        reason = "interrupted"
        message = f"interrupted at Newton iteration {it}"
    if reason == "max_iter":
        message = f"Newton stopped after {max_iter} iterations at residual {r:.3g} (target {tol:g})"
    name = state["F"].name if state["F"] is not None else factor_backend
    return NewtonResult(x=x, iterations=it, converged=reason == "converged", reason=reason, residual=r, energy=E,
                        wall_s=time.perf_counter() - t0, history=history, solver=name, message=message,
                        factorisations=counts["factorisations"], projected=counts["projected"],
                        rejected=counts["rejected"], pcg_iterations=counts["pcg"])
