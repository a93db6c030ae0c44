"""The gradient of a shape loss through the static (Newton) equilibrium with respect to the programmed field
(issue 20): the adjoint of ``g(x, p) = dE/dx = 0``.

Derivation (``docs/design_surface.md``).  ``x*(p)`` solves ``g(x*, p) = 0``; differentiating,
``H dx*/dp = -dg/dp`` with ``H = d^2E/dx^2`` at ``x*``.  For a loss ``L(x*(p), p)``::

    dL/dp = dL/dp|_x - lam^T dg/dp,      H lam = dL/dx          (one solve with the equilibrium's Hessian)

(with the force ``f = -g`` that is ``+lam^T df/dp``).  The free sheet's ``H`` is singular on the six rigid
motions ``r``; ``dL/dx`` is orthogonal to them for a loss invariant under rigid motions (the best-alignment
loss below: envelope theorem) and so is every column of ``dg/dp`` (``g(x, p) . r(x) = 0`` for all ``p``
because ``E`` is invariant), so ``lam`` is needed only modulo ``r``: it is solved with the shifted matrix
``H + sigma M`` (``sigma`` = ``morphsim.solvers.newton.LAM_MIN`` omega_b^2, the Newton finish's own floor)
and iterative refinement ``lam <- lam + (H + sigma M)^-1 (dL/dx - H lam)``, which converges on the
complement of ``r`` by the factor ``sigma / (mu_k + sigma)`` per sweep.

``lam^T dg/dp`` is computed **analytically**: the programme enters the energy only through the rest lengths
``L = model.rest1`` (m, 3) and, through them, the hinge weights ``w`` (:func:`morphsim.sim.model.build_model`).

* springs ``E = sum c/2 (l/L - 1)^2``: ``g = sum c (l/L - 1)/L dl/dx``, so
  ``d(lam . g)/dL = -c (2 l - L) / L^3 (dl/dx . lam)`` with ``dl/dx . lam = e . (lam_b - lam_a) / l``;
* hinges ``E = sum w (theta - theta0)^2``: ``d(lam . g)/dw = 2 (theta - theta0) (dtheta/dx . lam)``; with
  ``w = C mu hA^3 |e|^2 / (A1 + A2)``, ``hA = (hA1 + hA2) / 2``, ``hA_i = h area_ref_i / A_i`` (volume
  conserved) or ``h ratio_i`` (a gel), Heron's ``A_i(L)`` with ``dA/dL_k = L_k (L_k+1^2 + L_k+2^2 -
  L_k^2) / (8 A)``: ``dw/dA_i = w (3 dhA/dA_i / hA - 1 / (A1 + A2))``, ``dw/d|e| = 2 w / |e|``.

Checked against central finite differences of the gradient (the mixed derivative) and of the loss
through the Newton solve (``tests/test_design_surface.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["mixed_rest", "mixed_reference", "LCEShapeProgramme", "hinge_weight_pullback", "cell_pairs", "solve_adjoint", "alignment_loss", "GelProgramme",
           "LCEProgramme", "model_of", "loss_and_gradient"]


def _heron(L):
    a, b, c = L[:, 0], L[:, 1], L[:, 2]
    A = 0.25 * np.sqrt(np.maximum((a + b + c) * (-a + b + c) * (a - b + c) * (a + b - c), 0.0))
    dA = np.stack([L[:, k] * (L[:, (k + 1) % 3] ** 2 + L[:, (k + 2) % 3] ** 2 - L[:, k] ** 2) for k in range(3)], 1)
    return A, dA / (8.0 * A)[:, None]


def hinge_weight_pullback(model, dW: np.ndarray, ratio: Optional[np.ndarray] = None) -> np.ndarray:
    """(m, 3) ``sum_e dW_e dw_e/dL`` for the hinge weights at actuation 1 of ``model`` (module docstring);
    ``ratio`` (m,): the gel thickness ratios the model was built with (None or NaN: volume conserved)."""
    from morphsim.sim.model import HINGE_C

    L = model.rest1
    A, dA = _heron(L)
    h = model.thickness
    ht = model.hinge_tris
    t0, t1 = ht[:, 0], ht[:, 1]
    vol = np.ones(len(L), bool) if ratio is None else np.isnan(ratio)
    hA = np.where(vol, h * model.area_ref / A, h * (np.nan_to_num(ratio) if ratio is not None else 0.0))
    dhA = np.where(vol, -hA / A, 0.0)                        # d hA_i / d A_i
    hAe = 0.5 * (hA[t0] + hA[t1])
    S = A[t0] + A[t1]
    elen = L[t0, model.hinge_k0]
    w = HINGE_C * model.mu * hAe ** 3 * elen ** 2 / S
    out = np.zeros_like(L)
    for t in (t0, t1):
        dwdA = w * (3.0 * 0.5 * dhA[t] / hAe - 1.0 / S)
        np.add.at(out, t, (dW * dwdA)[:, None] * dA[t])
    np.add.at(out, (t0, model.hinge_k0), dW * 2.0 * w / elen)
    return out


def mixed_rest(model, x: np.ndarray, lam: np.ndarray, ratio: Optional[np.ndarray] = None) -> np.ndarray:
    """(m, 3) ``d(lam . g(x))/d rest1`` at actuation 1: springs directly, hinges through their weights
    (module docstring).  Only ``model.stretch == "springs"``."""
    from morphsim.sim.reference import hinge_angle_gradient

    if model.stretch != "springs":
        raise ValueError(f"model.stretch = {model.stretch!r}: the adjoint supports springs")
    T = model.T
    L = model.rest1
    nxt = np.roll(T, -1, axis=1)
    e = x[nxt] - x[T]
    l = np.linalg.norm(e, axis=-1)
    dl = np.sum(e * (lam[nxt] - lam[T]), axis=-1) / l
    out = -model.spring_c[:, None] * (2.0 * l - L) / L ** 3 * dl
    if len(model.hinges):
        th, gth = hinge_angle_gradient(x, model.hinges)
        dth = np.sum(gth * lam[model.hinges], axis=(1, 2))
        dW = 2.0 * (th - model.hinge_rest_angles(1.0)) * dth
        out = out + hinge_weight_pullback(model, dW, ratio)
    return out


def mixed_reference(model, x: np.ndarray, lam: np.ndarray, ratio: Optional[np.ndarray] = None):
    """``(d(lam . g)/d spring_c (m,), d(lam . g)/d area_ref (m,))`` at actuation 1, the latter through the
    hinge weights' volume-conserving thickness ``hA_i = h area_ref_i / A_i`` (``dw/d area_ref_i = 3 w /
    (2 hA) h / A_i``; 0 for a gel's ratio): what a change of the flat sheet adds to :func:`mixed_rest`."""
    from morphsim.sim.model import HINGE_C
    from morphsim.sim.reference import hinge_angle_gradient

    T, L = model.T, model.rest1
    nxt = np.roll(T, -1, axis=1)
    e = x[nxt] - x[T]
    l = np.linalg.norm(e, axis=-1)
    dl = np.sum(e * (lam[nxt] - lam[T]), axis=-1) / l
    Mc = np.sum((l / L - 1.0) / L * dl, axis=1)
    Ma = np.zeros(len(T))
    if len(model.hinges):
        th, gth = hinge_angle_gradient(x, model.hinges)
        dW = 2.0 * (th - model.hinge_rest_angles(1.0)) * np.sum(gth * lam[model.hinges], axis=(1, 2))
        A, _ = _heron(L)
        h = model.thickness
        vol = np.ones(len(L), bool) if ratio is None else np.isnan(ratio)
        hA = np.where(vol, h * model.area_ref / A, h * (np.nan_to_num(ratio) if ratio is not None else 0.0))
        t0, t1 = model.hinge_tris[:, 0], model.hinge_tris[:, 1]
        hAe = 0.5 * (hA[t0] + hA[t1])
        w = HINGE_C * model.mu * hAe ** 3 * L[t0, model.hinge_k0] ** 2 / (A[t0] + A[t1])
        for t in (t0, t1):
            np.add.at(Ma, t, np.where(vol[t], dW * 1.5 * w / hAe * h / A[t], 0.0))
    return Mc, Ma


def solve_adjoint(model, x: np.ndarray, b: np.ndarray, sweeps: int = 30, rtol: float = 1e-12) -> np.ndarray:
    """(n, 3) ``lam`` with ``H lam = b`` modulo the rigid motions (module docstring); ``b`` (n, 3)."""
    from morphsim.sim.scales import bending_omega
    from morphsim.sim.terms import assembly
    from morphsim.solvers.factor import Factor
    from morphsim.solvers.newton import LAM_MIN, LAM_UP

    pat = assembly.HessianPattern(model)
    H = pat.data(x, 1.0, False, False)
    Hm = pat.matrix(H)
    F = Factor(pat)
    sigma = LAM_MIN * bending_omega(model) ** 2
    mdof = np.repeat(model.mass, 3)
    for _ in range(12):
        if F.factor(H, sigma * mdof):
            break
        sigma *= LAM_UP
    else:
        raise ValueError("the equilibrium's Hessian is not positive semi-definite (an unstable state)")
    bv = b.reshape(-1)
    lam = F.solve(bv)
    for _ in range(sweeps):
        r = bv - Hm @ lam
        if np.linalg.norm(r) <= rtol * np.linalg.norm(bv):
            break
        lam = lam + F.solve(r)
    lam = lam.reshape(-1, 3)
    return lam - _rigid_part(x, lam)


def _rigid_part(x, v):
    """The Euclidean projection of ``v`` (n, 3) onto the infinitesimal rigid motions at ``x``."""
    c = x - x.mean(0)
    B = [np.tile(np.eye(3)[k], (len(x), 1)) for k in range(3)] + [np.cross(np.eye(3)[k], c) for k in range(3)]
    B = np.stack([b.reshape(-1) for b in B], 1)
    Q, _ = np.linalg.qr(B)
    return (Q @ (Q.T @ v.reshape(-1))).reshape(-1, 3)


def alignment_loss(x: np.ndarray, Y: np.ndarray, scale: float):
    """``(L, dL/dx (n, 3), aligned x (n, 3))``: ``L = mean_i |R x_i + t - Y_i|^2 / scale^2`` after the best
    rigid motion ``(R, t)`` (Kabsch, the mirror image allowed) of the simulated ``x`` onto the target's
    corresponding points ``Y``; by the envelope theorem ``dL/dx_i = 2 R^T (R x_i + t - Y_i) / (n scale^2)``."""
    from morphsim.geometry.align import rigid_align

    R, t, _ = rigid_align(x, Y, allow_reflection=True)
    xa = x @ R.T + t
    r = xa - Y
    n = len(x)
    return float(np.sum(r * r) / (n * scale ** 2)), 2.0 * (r @ R) / (n * scale ** 2), xa


def cell_pairs(T):
    """(P, 2) the pairs of triangles sharing an edge."""
    a = T.reshape(-1)
    b = np.roll(T, -1, axis=1).reshape(-1)
    n = int(T.max()) + 1
    key = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    same = np.nonzero(ks[1:] == ks[:-1])[0]
    return np.stack([order[same] // 3, order[same + 1] // 3], 1)


@dataclass(eq=False)
class GelProgramme:
    """A gel's swelling per triangle on the flat sheet ``X`` (n, 2), ``T`` (m, 3): ``p = ln s`` (m,), the
    programmed metric ``s^2 I`` sampled per cell (``model.metric: centroid``): ``rest1 = s rest0``.
    Smoothness: ``sum over neighbour pairs (p_a - p_b)^2``."""

    X: np.ndarray
    T: np.ndarray

    def __post_init__(self):
        self.rest0 = np.linalg.norm(self.X[np.roll(self.T, -1, axis=1)] - self.X[self.T], axis=-1)
        self.pairs = cell_pairs(self.T)

    def rest(self, p):
        return np.exp(p)[:, None] * self.rest0

    def flat(self, p):
        return self.X

    def pullback(self, p, model, x, lam, ratio=None):
        """(m,) ``d(lam . g)/dp``."""
        return np.sum(mixed_rest(model, x, lam, ratio) * self.drest(p), axis=1)

    def drest(self, p):
        """(m, 3) ``d rest1[t, k] / d p[t]`` (each triangle's lengths depend on its own ``p`` only)."""
        return self.rest(p)

    def smooth(self, p):
        d = p[self.pairs[:, 0]] - p[self.pairs[:, 1]]
        g = np.zeros_like(p)
        np.add.at(g, self.pairs[:, 0], 2 * d)
        np.add.at(g, self.pairs[:, 1], -2 * d)
        return float(np.sum(d * d)), g


@dataclass(eq=False)
class LCEProgramme:
    """An LCE's director angle per triangle ``p`` (m,) (radians from the flat x axis) at fixed ``lp``,
    ``lq``: ``rest1[t, k] = sqrt(e_k . a(p_t) e_k)`` (``model.metric: centroid``), ``a`` of
    :func:`morphsim.theory.lce_fit.lce_metric`.  Smoothness: ``sum (1 - cos 2 (p_a - p_b)) / 2`` (the
    nematic order tensor's difference, blind to ``n -> -n``)."""

    X: np.ndarray
    T: np.ndarray
    lp: float
    lq: float

    def __post_init__(self):
        self.e = self.X[np.roll(self.T, -1, axis=1)] - self.X[self.T]
        self.pairs = cell_pairs(self.T)

    def _q(self, p, deriv=False):
        from morphsim.theory.lce_fit import lce_metric

        if not deriv:
            a = lce_metric(p, self.lp, self.lq)
        else:
            d = self.lp ** 2 - self.lq ** 2
            s2, c2 = np.sin(2 * p), np.cos(2 * p)
            a = d * np.stack([np.stack([-s2, c2], -1), np.stack([c2, s2], -1)], -2)
        return np.einsum("mki,mij,mkj->mk", self.e, a, self.e)

    def rest(self, p):
        return np.sqrt(self._q(p))

    def flat(self, p):
        return self.X

    def pullback(self, p, model, x, lam, ratio=None):
        """(m,) ``d(lam . g)/dp``."""
        return np.sum(mixed_rest(model, x, lam, ratio) * self.drest(p), axis=1)

    def drest(self, p):
        return self._q(p, True) / (2.0 * self.rest(p))

    def smooth(self, p):
        d = p[self.pairs[:, 0]] - p[self.pairs[:, 1]]
        g = np.zeros_like(p)
        np.add.at(g, self.pairs[:, 0], np.sin(2 * d))
        np.add.at(g, self.pairs[:, 1], -np.sin(2 * d))
        return float(np.sum(0.5 * (1 - np.cos(2 * d)))), g


@dataclass(eq=False)
class LCEShapeProgramme:
    """An LCE's director angle per triangle *and* its flat sheet: ``p = [angle (m), xi (2 n)]`` with
    ``X = X0 + sigma xi`` (``sigma``: a length, e.g. the median edge, so that ``xi`` is in edges);
    ``rest1[t, k] = sqrt(e_k(X) . a(angle_t) e_k(X))``.  Besides the rest lengths, ``X`` changes the
    springs' ``spring_c = 4 mu h area_ref`` and the hinges' ``area_ref`` (:func:`mixed_reference`).
    Smoothness on the angles only."""

    X0: np.ndarray
    T: np.ndarray
    lp: float
    lq: float
    sigma: float

    def __post_init__(self):
        self.m = len(self.T)
        self.pairs = cell_pairs(self.T)

    def split(self, p):
        return p[:self.m], self.X0 + self.sigma * p[self.m:].reshape(-1, 2)

    def flat(self, p):
        return self.split(p)[1]

    def start(self, angle):
        return np.concatenate([angle, np.zeros(2 * len(self.X0))])

    def _edges(self, X):
        return X[np.roll(self.T, -1, axis=1)] - X[self.T]

    def rest(self, p):
        from morphsim.theory.lce_fit import lce_metric

        ang, X = self.split(p)
        e = self._edges(X)
        return np.sqrt(np.einsum("mki,mij,mkj->mk", e, lce_metric(ang, self.lp, self.lq), e))

    def pullback(self, p, model, x, lam, ratio=None):
        """(m + 2 n,) ``d(lam . g)/dp``: through the rest lengths (angle and edges), ``spring_c`` and
        ``area_ref``."""
        from morphsim.theory.lce_fit import lce_metric

        ang, X = self.split(p)
        ML = mixed_rest(model, x, lam, ratio)
        Mc, Ma = mixed_reference(model, x, lam, ratio)
        e = self._edges(X)
        L = model.rest1
        d = self.lp ** 2 - self.lq ** 2
        s2, c2 = np.sin(2 * ang), np.cos(2 * ang)
        da = d * np.stack([np.stack([-s2, c2], -1), np.stack([c2, s2], -1)], -2)
        g_ang = np.sum(ML * np.einsum("mki,mij,mkj->mk", e, da, e) / (2 * L), axis=1)
        ge = (ML / L)[..., None] * np.einsum("mij,mkj->mki", lce_metric(ang, self.lp, self.lq), e)   # dL/de
        gX = np.zeros_like(X)
        for k in range(3):
            np.add.at(gX, self.T[:, (k + 1) % 3], ge[:, k])
            np.add.at(gX, self.T[:, k], -ge[:, k])
        cA = 4.0 * model.mu * model.thickness * Mc + Ma       # spring_c = SPRING_C mu h area_ref
        d1, d2 = X[self.T[:, 1]] - X[self.T[:, 0]], X[self.T[:, 2]] - X[self.T[:, 0]]
        g1 = 0.5 * np.stack([d2[:, 1], -d2[:, 0]], 1) * cA[:, None]   # d area / d X1
        g2 = 0.5 * np.stack([-d1[:, 1], d1[:, 0]], 1) * cA[:, None]   # d area / d X2
        np.add.at(gX, self.T[:, 1], g1)
        np.add.at(gX, self.T[:, 2], g2)
        np.add.at(gX, self.T[:, 0], -(g1 + g2))
        return np.concatenate([g_ang, self.sigma * gX.reshape(-1)])

    def smooth(self, p):
        ang = p[:self.m]
        dd = ang[self.pairs[:, 0]] - ang[self.pairs[:, 1]]
        g = np.zeros_like(p)
        np.add.at(g, self.pairs[:, 0], np.sin(2 * dd))
        np.add.at(g, self.pairs[:, 1], -np.sin(2 * dd))
        return float(np.sum(0.5 * (1 - np.cos(2 * dd)))), g


def model_of(prog, p, thickness: float, ratio=None, mu: float = 1.0, density: float = 1.0):
    """The spring model of programme ``prog`` at ``p`` (as :func:`morphsim.pipeline.assemble.assemble` builds
    it for the designed scene: ``model.stretch: springs``, ``model.metric: centroid``)."""
    from morphsim.sim.model import build_model

    return build_model(prog.flat(p), prog.T, prog.rest(p), thickness, mu=mu, density=density, stretch="springs",
                       thickness_ratio=ratio)


def loss_and_gradient(prog, p, x, Y, scale, thickness, ratio=None, smooth_weight: float = 0.0):
    """``(loss, dloss/dp (m,), parts)`` at the equilibrium ``x`` of ``model_of(prog, p)`` (the caller
    solves it): the alignment loss plus ``smooth_weight`` x the programme's smoothness; ``parts``: the two
    terms and the adjoint's ``lam``."""
    model = model_of(prog, p, thickness, ratio)
    Lx, dLx, _ = alignment_loss(x, Y, scale)
    lam = solve_adjoint(model, x, dLx)
    grad = -prog.pullback(p, model, x, lam, ratio)
    S, dS = prog.smooth(p)
    return Lx + smooth_weight * S, grad + smooth_weight * dS, {"shape": Lx, "smooth": S, "lam": lam}
