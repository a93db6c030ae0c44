"""The flat sheet and director field of an LCE at fixed stretches that make a target surface (issue 20): a
local/global fit in the manner of Aharoni et al., PNAS 115 (2018) 7206 and of ARAP parametrisation.

Conventions (derivation in ``docs/design_surface.md``):

* Per triangle ``t`` of the target, ``E_t`` (2, 2): its edges in its tangent frame
  (:func:`morphsim.theory.surface_targets.triangle_frames`); the flat sheet ``X`` (n, 2) gives the flat edges
  ``D_t``.  ``K_t = D_t E_t^-1`` maps target tangent vectors to flat ones (flat from target), ``J_t = K_t^-1``.
* An LCE programmes ``a = l_par^2 n n^T + l_perp^2 n_perp n_perp^T`` on the flat sheet: the target's pulled-back
  metric ``J^T J`` equals it iff ``J`` has singular values ``(l_par, l_perp)`` with ``n`` the right singular
  vector of ``l_par``; equivalently ``K`` has singular values ``(1/l_par, 1/l_perp)`` with ``n`` the *left*
  singular vector of ``1/l_par``.
* **Energy** ``W(X, {R_t}) = sum_t A_t |K_t(X) - R_t|_F^2`` over maps ``R_t`` with those singular values
  (``A_t`` the target area).  **Local step** (``X`` fixed): the nearest such ``R_t`` to ``K_t = P S Q^T``
  (SVD, ``det(P Q^T) = +1`` enforced by flipping the last pair, orientation kept) is ``P diag(sigma) Q^T``
  with the prescribed values sorted as ``S``: the Frobenius distance ``|P S Q^T - P' S' Q'^T|^2 =
  |S|^2 + |S'|^2 - 2 tr(...)`` is minimal when the singular vectors coincide and the largest values pair
  (von Neumann's trace inequality).  **Global step** (``R`` fixed): ``W`` is quadratic in ``X`` with the
  target's cotan Laplacian as its matrix (``K_t = sum_j X_j grad phi_j^T``, ``sum_t A_t grad phi_i .
  grad phi_j = L_ij``), so ``L X = b(R)`` -- one factorisation for every iteration (one vertex pinned: the
  translation).  Each step lowers ``W``; iterate until its relative decrease is below ``tol``.
* The director angle per triangle is the angle of ``n`` from the x axis of the flat sheet, in
  ``(-pi/2, pi/2]``.  The residual per triangle: ``|J^T J - a(n)|_F / |a(n)|_F`` (relative metric error);
  the singular values of ``J`` outside ``[min, max](l_par, l_perp)`` mark where the target is not reachable.

Lengths in the target's unit, angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

RAMP = (0.1, 0.2, 0.4, 0.7, 1.0)   # anisotropy continuation (fit_lce)
ANDERSON = 5                        # Anderson acceleration window (fit_lce)
SMOOTH_BETA = 1e-4                  # director smoothness weight of smooth_fit

__all__ = ["LCEFit", "fit_lce", "smooth_fit", "metric_mismatch", "lce_metric", "gradient_operator", "nearest_stretch"]


@dataclass(eq=False)
class LCEFit:
    """The fit's flat sheet ``X`` (n, 2), director ``angle`` (m,) (radians, flat sheet's x axis),
    ``error`` (m,) (relative metric error), ``sigma`` (m, 2) (singular values of ``J``, largest first),
    ``energy`` per iteration (``W / sum A``), ``iterations``."""

    X: np.ndarray
    angle: np.ndarray
    error: np.ndarray
    sigma: np.ndarray
    energy: list
    iterations: int
    lambda_par: float
    lambda_perp: float


def lce_metric(angle: np.ndarray, lp: float, lq: float) -> np.ndarray:
    """(m, 2, 2) ``l_par^2 n n^T + l_perp^2 n_perp n_perp^T`` with ``n = (cos angle, sin angle)``."""
    c, s = np.cos(angle), np.sin(angle)
    a11 = lp ** 2 * c * c + lq ** 2 * s * s
    a12 = (lp ** 2 - lq ** 2) * c * s
    a22 = lp ** 2 * s * s + lq ** 2 * c * c
    return np.stack([np.stack([a11, a12], -1), np.stack([a12, a22], -1)], -2)


def gradient_operator(E: np.ndarray, F: np.ndarray, n: int):
    """``(G, A)``: the sparse (2 m, n) operator with ``(G f)[2 t + c]`` = component ``c`` (tangent frame) of
    the gradient on target triangle ``t`` of the piecewise-linear ``f`` (n,), and the areas ``A`` (m,)."""
    import scipy.sparse as sp

    m = len(F)
    A = 0.5 * (E[:, 0, 0] * E[:, 1, 1] - E[:, 0, 1] * E[:, 1, 0])
    Ei = np.linalg.inv(E)                    # rows of E^-1: grad phi_1, grad phi_2; grad phi_0 = -their sum
    g = np.stack([-(Ei[:, 0] + Ei[:, 1]), Ei[:, 0], Ei[:, 1]], 1)        # (m, 3, 2)
    rows = np.repeat((2 * np.arange(m))[:, None, None] + np.arange(2)[None, None, :], 3, axis=1)
    cols = np.repeat(F[:, :, None], 2, axis=2)
    G = sp.csr_matrix((g.reshape(-1), (rows.reshape(-1), cols.reshape(-1))), shape=(2 * m, n))
    return G, A


def nearest_stretch(K: np.ndarray, big: float, small: float):
    """``(R (m, 2, 2), P (m, 2, 2))``: per matrix of ``K`` the nearest orientation-preserving matrix with
    singular values ``(big, small)`` (module docstring) and its left singular vectors (columns, ``big``'s
    first)."""
    P, S, Qt = np.linalg.svd(K)
    flip = np.linalg.det(P) * np.linalg.det(Qt) < 0
    P[flip, :, 1] *= -1
    R = np.einsum("mij,j,mjk->mik", P, np.array([big, small]), Qt)
    return R, P


def _anderson(step, x, max_iter, tol, hist, window=ANDERSON):
    """Iterate the local/global map ``x -> step(x)[0]`` with Anderson acceleration (the last ``window``
    differences), safeguarded: a candidate whose energy exceeds the current one is replaced by the plain
    step (which never raises it) and the history is cleared.  Returns ``(x, iterations)``."""
    g, e = step(x)
    hist.append(e)
    dF, dG = [], []
    for it in range(1, max_iter + 1):
        f = g - x
        cand = g
        if dF:
            Fm, Gm = np.stack(dF, 1), np.stack(dG, 1)
            gamma = np.linalg.lstsq(Fm, f, rcond=None)[0]
            cand = g - Gm @ gamma
        g_c, e_c = step(cand)
        if e_c > e and dF:                                  # rejected: the plain step
            dF, dG = [], []
            cand = g
            g_c, e_c = step(cand)
        dF.append((g_c - cand) - f)
        dG.append(g_c - g)
        dF, dG = dF[-window:], dG[-window:]
        done = e - e_c <= tol * max(e, 1e-300)
        x, g, e = cand, g_c, e_c
        hist.append(e)
        if done:
            return x, it
    return x, max_iter


def fit_lce(target, lambda_par: float, lambda_perp: float, X0: np.ndarray, max_iter: int = 400,
            tol: float = 1e-9, ramp=RAMP) -> LCEFit:
    """The local/global fit (module docstring) from the flat sheet ``X0`` (e.g. a conformal flattening
    scaled to the area ratio ``l_par l_perp``), continued in the anisotropy: the stretches
    ``sqrt(l_par l_perp) (l_par / l_perp)^(+-f/2)`` for each fraction ``f`` of ``ramp`` in turn (up to
    ``max_iter`` iterations each; measured on the saddle z = 0.2 (x^2 - y^2), l_par 0.85: straight to
    f = 1, 3,000 iterations, rms metric error 3.2 %; through RAMP, 400 each, 2.1 %)."""
    from morphsim.theory.conformal import SPDFactor
    from morphsim.theory.surface_targets import triangle_frames

    V, F = target.V, target.F
    n = len(V)
    E, _ = triangle_frames(V, F)
    G, A = gradient_operator(E, F, n)
    W = np.repeat(A, 2)
    L = (G.T.multiply(W) @ G).tocsr()
    keep = np.arange(1, n)                                # vertex 0 pinned (the translation)
    fac = SPDFactor(L[keep][:, keep].tocsc())
    X = np.array(X0, dtype=np.float64)
    hist = []
    total = 0
    gm, ratio = np.sqrt(lambda_par * lambda_perp), np.sqrt(lambda_par / lambda_perp)
    for f in ramp:
        ip, iq = 1.0 / (gm * ratio ** f), 1.0 / (gm / ratio ** f)
        big, small = max(ip, iq), min(ip, iq)

        def step(x, big=big, small=small):
            """(the global step from x, the energy W / sum A at x after its local step)"""
            Xc = x.reshape(-1, 2)
            K = (G @ Xc).reshape(-1, 2, 2).transpose(0, 2, 1)  # K[t, j, c] = d X_j / d xi_c
            R, _ = nearest_stretch(K, big, small)
            b = G.T @ (W[:, None] * R.transpose(0, 2, 1).reshape(-1, 2))
            out = Xc.copy()
            out[keep] = fac.solve(b[keep] - L[keep][:, [0]] @ Xc[[0]])
            return out.reshape(-1), float(np.sum(A * np.sum((K - R) ** 2, axis=(1, 2))) / A.sum())

        x, used = _anderson(step, X.reshape(-1), max_iter, tol, hist)
        X = x.reshape(-1, 2)
        total += used
    it = total
    ip, iq = 1.0 / lambda_par, 1.0 / lambda_perp
    big, small = max(ip, iq), min(ip, iq)
    K = (G @ X).reshape(-1, 2, 2).transpose(0, 2, 1)
    _, P = nearest_stretch(K, big, small)
    col = 0 if ip >= iq else 1                            # n: the left singular vector of 1 / l_par
    n_vec = P[:, :, col]
    angle = np.arctan2(n_vec[:, 1], n_vec[:, 0])
    angle = np.where(angle > np.pi / 2, angle - np.pi, np.where(angle <= -np.pi / 2, angle + np.pi, angle))
    from morphsim.theory.conformal import pullback_metric

    a = pullback_metric(X, V, F)
    ap = lce_metric(angle, lambda_par, lambda_perp)
    err = np.linalg.norm((a - ap).reshape(len(F), -1), axis=1) / np.linalg.norm(ap.reshape(len(F), -1), axis=1)
    sig = 1.0 / np.linalg.svd(K, compute_uv=False)[:, ::-1]
    return LCEFit(X=X, angle=angle, error=err, sigma=sig, energy=hist, iterations=it, lambda_par=lambda_par,
                  lambda_perp=lambda_perp)


def metric_mismatch(X: np.ndarray, angle: np.ndarray, Gram: np.ndarray, A: np.ndarray, F: np.ndarray, lp: float,
                    lq: float, beta: float = 0.0, pairs: Optional[np.ndarray] = None):
    """``(Phi, dPhi/dX (n, 2), dPhi/dangle (m,))`` of ``Phi = sum_t A_t |a_t(X) - b_t|_F^2 / sum A + beta sum_pairs
    (1 - cos 2 (angle_a - angle_b)) / 2`` with ``a = M^T Gram M``, ``M = D^-1`` (the target's metric on the
    flat sheet, ``Gram``: the target edges' Gram matrices) and ``b = lce_metric(angle)``.  With
    ``dM = -M dD M``: ``dPhi_t / dD = -4 A_t a (a - b) M^T`` (``a``, ``a - b`` symmetric)."""
    D = np.stack([X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]], -1)
    M = np.linalg.inv(D)
    a = np.einsum("mki,mkl,mlj->mij", M, Gram, M)
    b = lce_metric(angle, lp, lq)
    r = a - b
    W = A / A.sum()
    phi = float(np.sum(W * np.sum(r * r, axis=(1, 2))))
    gD = -4.0 * W[:, None, None] * np.einsum("mij,mjk,mlk->mil", a, r, M)
    gX = np.zeros_like(X)
    for k in range(2):
        np.add.at(gX, F[:, k + 1], gD[:, :, k])
        np.add.at(gX, F[:, 0], -gD[:, :, k])
    d = lp ** 2 - lq ** 2
    s2, c2 = np.sin(2 * angle), np.cos(2 * angle)
    db = d * np.stack([np.stack([-s2, c2], -1), np.stack([c2, s2], -1)], -2)
    ga = -2.0 * W * np.sum(r * db, axis=(1, 2))
    if beta and pairs is not None:
        dd = angle[pairs[:, 0]] - angle[pairs[:, 1]]
        phi += beta * float(np.sum(0.5 * (1 - np.cos(2 * dd))))
        np.add.at(ga, pairs[:, 0], beta * np.sin(2 * dd))
        np.add.at(ga, pairs[:, 1], -beta * np.sin(2 * dd))
    return phi, gX, ga


def smooth_fit(target, fit: LCEFit, beta: float = SMOOTH_BETA, max_iter: int = 3000) -> LCEFit:
    """The fit made smooth: L-BFGS over the flat sheet and the director angles of :func:`metric_mismatch`
    from ``fit`` (the local/global step's director may alternate from triangle to triangle, a laminate that
    averages to the target's metric but that bending does not follow)."""
    from scipy.optimize import minimize

    from morphsim.theory.conformal import pullback_metric

    V, F = target.V, target.F
    e = np.stack([V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]], -1)
    Gram = np.einsum("mki,mkj->mij", e, e)
    A = target.areas
    a_ = F.reshape(-1)
    b_ = np.roll(F, -1, axis=1).reshape(-1)
    n = len(V)
    key = np.minimum(a_, b_).astype(np.int64) * n + np.maximum(a_, b_)
    order = np.argsort(key, kind="stable")
    same = np.nonzero(key[order][1:] == key[order][:-1])[0]
    pairs = np.stack([order[same] // 3, order[same + 1] // 3], 1)
    nx = 2 * n
    lp, lq = fit.lambda_par, fit.lambda_perp

    def fun(z):
        phi, gX, ga = metric_mismatch(z[:nx].reshape(-1, 2), z[nx:], Gram, A, F, lp, lq, beta, pairs)
        return phi, np.concatenate([gX.reshape(-1), ga])

    z0 = np.concatenate([fit.X.reshape(-1), fit.angle])
    res = minimize(fun, z0, jac=True, method="L-BFGS-B",
                   options={"maxiter": max_iter, "maxcor": 20, "ftol": 1e-15, "gtol": 1e-12})   # Phi ~ 1e-4: no absolute stop
    X, angle = res.x[:nx].reshape(-1, 2), res.x[nx:]
    angle = np.angle(np.exp(2j * angle)) / 2
    a = pullback_metric(X, V, F)
    ap = lce_metric(angle, lp, lq)
    err = np.linalg.norm((a - ap).reshape(len(F), -1), axis=1) / np.linalg.norm(ap.reshape(len(F), -1), axis=1)
    K_sig = np.linalg.svd(a, compute_uv=False) ** 0.5
    return LCEFit(X=X, angle=angle, error=err, sigma=K_sig, energy=fit.energy + [float(res.fun)],
                  iterations=fit.iterations + int(res.nit), lambda_par=lp, lambda_perp=lq)
