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

In closed form, with ``G = g^-1``, ``W = F G`` and ``Q = F G F^T`` (from ``tr(g^-1 dg) = 2 <W, dF>``,
``g^-1 dg g^-1 = (dF G)^T W + W^T dF G``, ``F (dF G)^T W = W dF^T W``):

    dP = dF S + 2 phi <W, dF> W + phi W dF^T W + phi Q dF G,
    d2E / dF_ip dF_jq = k (delta_ij S_pq + 2 phi W_ip W_jq + phi W_iq W_jp + phi Q_ij G_pq),

and at the corners (``dF_ip / dx_aj = C_pa delta_ij``, ``V_ai = sum_p C_pa W_ip``):

    d2E / dx_ai dx_bj = k (delta_ij (C^T S C)_ab + 2 phi V_ai V_bj + phi V_bi V_aj + phi Q_ij (C^T G C)_ab).

:func:`hessian` (unprojected) uses it, through :func:`._membrane.corner_blocks` (the form StVK shares);
:func:`hessian_F`, which differentiates ``dE/dF`` direction by direction, is its independent check (``tests/test_terms.py``) and the projected path.

Stiffness: ``phi`` grows as the triangle is compressed below its rest area (``phi ~ 1 / J^2`` for an
area ratio ``J``), so a bound at the rest state does not hold under strong contraction;
``state_stiffness_rows`` is the Gershgorin bound of the Hessian at the current positions.
"""
import numpy as np

from morphsim.sim.terms import _membrane
from morphsim.sim.terms._membrane import abar, deformation_gradient as _F, inv2 as _inv2

NAME = "neo_hookean"
ROLE = "stretch"

__all__ = ["applies", "elements", "energy", "gradient", "hessian", "stiffness_rows", "state_stiffness_rows"]


def applies(model) -> bool:
    return model.stretch == "neo_hookean"


def elements(model):
    return model.T








def _parts(model, F, s):
    a11, a12, a22 = abar(model, s)
    A = np.stack([np.stack([a11, a12], -1), np.stack([a12, a22], -1)], -2)
    B, deta = _inv2(A)
    g = np.swapaxes(F, 1, 2) @ F
    ginv, detg = _inv2(g)
    return B, deta, g, ginv, detg


def _k(model):
    return model.membrane_stiffness()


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


def hessian(model, x, s, project=False):
    """(m, 9, 9) corner Hessians at ``x``: the closed form of the module docstring; ``project``: from
    :func:`hessian_F`, its 6 x 6 eigenvalues clamped."""
    if project:
        return _membrane.corner_hessian(hessian_F, model, x, s, project)
    F = _F(model, x)
    B, deta, g, ginv, detg = _parts(model, F, s)
    phi = deta / detg
    k = _k(model)
    S = k[:, None, None] * (B - phi[:, None, None] * ginv)
    return _membrane.corner_blocks(model, F, S, ginv, k * phi)


def stiffness_rows(model, L, w):
    """Gershgorin rows of the Hessian at the rest state of ``L`` (``g = abar``)."""
    return _membrane.rest_stiffness_rows(hessian_F, model, L)


def state_stiffness_rows(model, x, s):
    """Gershgorin rows of the Hessian at the current positions ``x``."""
    return _membrane.state_stiffness_rows(hessian_F, model, x, s)
