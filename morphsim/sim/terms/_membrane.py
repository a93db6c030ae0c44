"""What the membrane terms share (neo-Hookean, StVK, any per-triangle law of ``F``): the deformation gradient,
2 x 2 inverses, the programmed metric of the rest lengths, the map of a Hessian in ``F`` to the triangle's
corners, and the Gershgorin bounds of a term given its Hessian in ``F``.  A private module of the terms
package (not a term: it declares no ``NAME``).

Conventions: ``F = [x1 - x0, x2 - x0] Dinv[t]`` (m, 3, 2), reference coordinates to space; ``vec(F)``
column by column (index ``3 p + i`` is ``F[i, p]``); corner Hessians (m, 9, 9) ordered (corner 0 xyz,
corner 1 xyz, corner 2 xyz).
"""
import numpy as np

from morphsim.sim.terms._util import gershgorin_rows, project_psd

__all__ = ["abar", "deformation_gradient", "inv2", "corner_map", "to_corners", "corner_hessian", "corner_blocks",
           "rest_stiffness_rows", "state_stiffness_rows"]


def abar(model, s):
    """``(a11, a12, a22)`` per triangle, the programmed metric of the rest lengths at actuation ``s``."""
    L = model.rest_lengths(s)
    a = np.einsum("tij,tj->ti", model.len2metric, L * L)
    return a[:, 0], a[:, 1], a[:, 2]


def deformation_gradient(model, x):
    """``F`` (m, 3, 2): ``[x1 - x0, x2 - x0] Dinv[t]`` per triangle."""
    T = model.T
    Ds = np.stack([x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]], axis=-1)   # (m, 3, 2)
    return Ds @ model.Dinv


def inv2(M):
    """``(M^-1, det M)`` of (m, 2, 2) matrices, in closed form."""
    d = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
    inv = np.stack([np.stack([M[:, 1, 1], -M[:, 0, 1]], -1), np.stack([-M[:, 1, 0], M[:, 0, 0]], -1)], -2)
    return inv / d[:, None, None], d


def corner_map(model):
    """``C`` (m, 2, 3): ``dF[:, p] / dx_corner = C[p, corner] I``."""
    D = model.Dinv
    return np.stack([np.stack([-(D[:, 0, p] + D[:, 1, p]), D[:, 0, p], D[:, 1, p]], -1) for p in range(2)], 1)


def to_corners(model, HF):
    """(m, 9, 9) corner Hessians from the (m, 6, 6) ones in ``vec(F)`` (``dF/dx`` is constant)."""
    C = corner_map(model)
    m = len(HF)
    H5 = HF.reshape(m, 2, 3, 2, 3)
    return np.einsum("mpa,mqb,mpiqj->maibj", C, C, H5).reshape(m, 9, 9)


def corner_hessian(hessian_F, model, x, s, project=False):
    """The term's (m, 9, 9) corner Hessians at ``x``, from its ``hessian_F(model, F, s)``; ``project`` clamps
    the eigenvalues of each 6 x 6 matrix in ``F`` (the corner matrix is then positive semi-definite)."""
    HF = hessian_F(model, deformation_gradient(model, x), s)
    if project:
        HF = project_psd(HF)
    return to_corners(model, HF)


def corner_blocks(model, F, S, G, c):
    """(m, 9, 9) corner Hessians of a membrane law whose Hessian in ``F`` has the form
    ``d2E / dF_ip dF_jq = delta_ij S_pq + c (2 W_ip W_jq + W_iq W_jp + Q_ij G_pq)`` with ``W = F G`` and
    ``Q = F G F^T`` (``S``, ``G`` (m, 2, 2) symmetric, ``c`` (m,)): the neo-Hookean (``S = k (B - phi g^-1)``,
    ``G = g^-1``, ``c = k phi``) and StVK (``S = 2 S_stvk``, ``G = B``, ``c = k``) laws, derived in their modules.
    At the corners (``dF_ip / dx_aj = C_pa delta_ij``, ``V_ai = sum_p C_pa W_ip``):
    ``d2E / dx_ai dx_bj = delta_ij (C^T S C)_ab + c (2 V_ai V_bj + V_bi V_aj + Q_ij (C^T G C)_ab)``."""
    W = F @ G                                                              # (m, 3, 2)
    Q = W @ np.swapaxes(F, 1, 2)
    Q = 0.5 * (Q + np.swapaxes(Q, 1, 2))                                   # (m, 3, 3), symmetric
    C = corner_map(model)                                                  # (m, 2, 3)
    Ct = np.swapaxes(C, 1, 2)
    CSC, CGC = Ct @ S @ C, Ct @ G @ C                                      # (m, 3, 3): corners a, b
    V = Ct @ np.swapaxes(W, 1, 2)                                          # V[a, i] (m, 3, 3)
    c, eye = np.asarray(c)[:, None, None], np.eye(3)
    H = np.empty((len(F), 9, 9))
    for a in range(3):                     # the corner blocks (a, b), each (m, 3, 3); (b, a) its transpose
        for b in range(a, 3):
            Va, Vb = V[:, a, :, None], V[:, b, None, :]
            blk = CSC[:, a, b, None, None] * eye + c * (2.0 * Va * Vb + np.swapaxes(Va * Vb, 1, 2)
                                                        + CGC[:, a, b, None, None] * Q)
            H[:, 3 * a:3 * a + 3, 3 * b:3 * b + 3] = blk
            if b != a:
                H[:, 3 * b:3 * b + 3, 3 * a:3 * a + 3] = np.swapaxes(blk, 1, 2)
    return H


class _RestState:
    """A view of ``model`` whose rest lengths are ``L`` at every ``s`` (for :func:`rest_stiffness_rows`)."""

    def __init__(self, model, L):
        self._m, self._L = model, L

    def rest_lengths(self, s):
        return self._L

    def __getattr__(self, name):
        return getattr(self._m, name)


def rest_stiffness_rows(hessian_F, model, L):
    """Gershgorin rows of the term's Hessian at the rest state of the rest lengths ``L`` (``g = abar``):
    ``F = [R; 0]`` with ``R^T R = abar`` (``R`` upper triangular)."""
    a = np.einsum("tij,tj->ti", model.len2metric, L * L)
    r11 = np.sqrt(a[:, 0])
    r12 = a[:, 1] / r11
    r22 = np.sqrt(np.maximum(a[:, 2] - r12 ** 2, 1e-300))
    F = np.zeros((len(L), 3, 2))
    F[:, 0, 0], F[:, 0, 1], F[:, 1, 1] = r11, r12, r22
    return gershgorin_rows(model.n_vertices, model.T, to_corners(model, hessian_F(_RestState(model, L), F, 1.0)))


def state_stiffness_rows(hessian_F, model, x, s):
    """Gershgorin rows of the term's Hessian at the current positions ``x``."""
    return gershgorin_rows(model.n_vertices, model.T, corner_hessian(hessian_F, model, x, s))
