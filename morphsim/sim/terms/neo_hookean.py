"""Incompressible neo-Hookean membrane (``model.stretch == "neo_hookean"``, supplement section 2).

``E_t = k_t / 2 (tr(B g) + det(abar) / det(g) - 3)`` with ``k_t = mu h area_ref[t]``, ``g = F^T F``,
``F = [x1 - x0, x2 - x0] Dinv[t]`` (3 x 2, reference coordinates to space), ``abar(s)`` the metric of
the triangle's rest lengths (``(abar11, abar12, abar22) = len2metric[t] @ L(s)^2``) and ``B = abar^-1``.

Derivatives with respect to ``F`` (``phi = det(abar) / det(g)``):

* ``dE/dF = k F S`` with ``S = B - phi g^-1``;
* in a direction ``dF``: ``d(F S) = dF S + F dS``, ``dS = phi tr(g^-1 dg) g^-1 + phi g^-1 dg g^-1`` and
  ``dg = dF^T F + F^T dF`` (from ``d phi = -phi tr(g^-1 dg)`` and ``d g^-1 = -g^-1 dg g^-1``).

The Hessian in ``F`` (6 x 6, ``vec(F)`` column by column) is mapped to the corners by the constant
``dF/dx`` (``C`` below); ``project=True`` clamps the eigenvalues of the 6 x 6 matrix, which keeps the
9 x 9 corner matrix positive semi-definite.

Stiffness: ``phi`` grows as the triangle is compressed below its rest area (``phi ~ 1 / J^2`` for an
area ratio ``J``), so a bound at the rest state does not hold under strong contraction;
``state_stiffness_rows`` is the Gershgorin bound of the Hessian at the current positions.
"""
import numpy as np

NAME = "neo_hookean"
ROLE = "stretch"

__all__ = ["applies", "elements", "energy", "gradient", "hessian", "stiffness_rows", "state_stiffness_rows",
           "abar"]


def applies(model) -> bool:
    return model.stretch == "neo_hookean"


def elements(model):
    return model.T


def abar(model, s):
    """``(a11, a12, a22)`` per triangle, the programmed metric of the rest lengths at actuation ``s``."""
    L = model.rest_lengths(s)
    a = np.einsum("tij,tj->ti", model.len2metric, L * L)
    return a[:, 0], a[:, 1], a[:, 2]


def _F(model, x):
    T = model.T
    Ds = np.stack([x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]], axis=-1)   # (m, 3, 2)
    return Ds @ model.Dinv


def _inv2(M):
    d = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
    inv = np.stack([np.stack([M[:, 1, 1], -M[:, 0, 1]], -1), np.stack([-M[:, 1, 0], M[:, 0, 0]], -1)], -2)
    return inv / d[:, None, None], d


def _parts(model, F, s):
    a11, a12, a22 = abar(model, s)
    A = np.stack([np.stack([a11, a12], -1), np.stack([a12, a22], -1)], -2)
    B, deta = _inv2(A)
    g = np.swapaxes(F, 1, 2) @ F
    ginv, detg = _inv2(g)
    return B, deta, g, ginv, detg


def _k(model):
    return model.mu * model.thickness * model.area_ref


def energy(model, x, s):
    F = _F(model, x)
    B, deta, g, ginv, detg = _parts(model, F, s)
    tr = np.einsum("tij,tji->t", B, g)
    return 0.5 * _k(model) * (tr + deta / detg - 3.0)


def gradient(model, x, s):
    F = _F(model, x)
    B, deta, g, ginv, detg = _parts(model, F, s)
    S = B - (deta / detg)[:, None, None] * ginv
    P = _k(model)[:, None, None] * (F @ S)                                   # dE/dF (m, 3, 2)
    G = P @ np.swapaxes(model.Dinv, 1, 2)                                     # dE/dDs (m, 3, 2)
    g1, g2 = G[..., 0], G[..., 1]
    return np.stack([-(g1 + g2), g1, g2], axis=1)


def _corner_map(model):
    """``C`` (m, 2, 3): ``dF[:, p] / dx_corner = C[p, corner] I``."""
    D = model.Dinv
    return np.stack([np.stack([-(D[:, 0, p] + D[:, 1, p]), D[:, 0, p], D[:, 1, p]], -1) for p in range(2)], 1)


def hessian_F(model, F, s):
    """(m, 6, 6) Hessian of ``E`` in ``vec(F)`` (index ``3 p + i`` is ``F[i, p]``)."""
    B, deta, g, ginv, detg = _parts(model, F, s)
    phi = (deta / detg)[:, None, None]
    S = B - phi * ginv
    m = len(F)
    HF = np.zeros((m, 6, 6))
    for q in range(6):
        dF = np.zeros((m, 3, 2))
        dF[:, q % 3, q // 3] = 1.0
        dg = np.swapaxes(dF, 1, 2) @ F + np.swapaxes(F, 1, 2) @ dF
        tr = np.einsum("tij,tji->t", ginv, dg)[:, None, None]
        dS = phi * tr * ginv + phi * (ginv @ dg @ ginv)
        dP = dF @ S + F @ dS                                                 # (m, 3, 2)
        HF[:, :, q] = np.swapaxes(dP, 1, 2).reshape(m, 6)                    # vec column by column
    return _k(model)[:, None, None] * 0.5 * (HF + np.swapaxes(HF, 1, 2))


def _to_corners(model, HF):
    C = _corner_map(model)
    m = len(HF)
    H5 = HF.reshape(m, 2, 3, 2, 3)
    return np.einsum("mpa,mqb,mpiqj->maibj", C, C, H5).reshape(m, 9, 9)


def hessian(model, x, s, project=False):
    HF = hessian_F(model, _F(model, x), s)
    if project:
        from morphsim.sim.terms._util import project_psd
        HF = project_psd(HF)
    return _to_corners(model, HF)


def stiffness_rows(model, L, w):
    """Gershgorin rows of the Hessian at the rest state of ``L`` (``g = abar``)."""
    from morphsim.sim.terms._util import gershgorin_rows
    a = np.einsum("tij,tj->ti", model.len2metric, L * L)
    # F = [R; 0] with R^T R = abar (R upper triangular): a state of the rest metric
    r11 = np.sqrt(a[:, 0])
    r12 = a[:, 1] / r11
    r22 = np.sqrt(np.maximum(a[:, 2] - r12 ** 2, 1e-300))
    F = np.zeros((len(L), 3, 2))
    F[:, 0, 0], F[:, 0, 1], F[:, 1, 1] = r11, r12, r22
    s_rest = _RestState(model, L)
    return gershgorin_rows(model.n_vertices, model.T, _to_corners(model, hessian_F(s_rest, F, 1.0)))


def state_stiffness_rows(model, x, s):
    """Gershgorin rows of the Hessian at the current positions ``x``."""
    from morphsim.sim.terms._util import gershgorin_rows
    return gershgorin_rows(model.n_vertices, model.T, hessian(model, x, s))


class _RestState:
    """A view of ``model`` whose rest lengths are ``L`` at every ``s`` (for ``stiffness_rows``)."""

    def __init__(self, model, L):
        self._m, self._L = model, L

    def rest_lengths(self, s):
        return self._L

    def __getattr__(self, name):
        return getattr(self._m, name)
