"""Saint Venant-Kirchhoff membrane (``model.stretch == "stvk"``), libshell's ``StVKMaterial`` stretching
energy (evouga/libshell, ``src/StVKMaterial.cpp``) in morphsim's conventions.

Per triangle, with ``F = [x1 - x0, x2 - x0] Dinv[t]`` (3 x 2, reference coordinates to space), the current
metric ``g = F^T F``, the programmed metric ``abar(s)`` (``(abar11, abar12, abar22) = len2metric[t] @
L(s)^2``, as in :mod:`.neo_hookean`), ``B = abar^-1``, the Green strain ``Eg = (g - abar) / 2`` and the
mixed strain ``M = B Eg``:

``E_t = V_t (lambda / 2 tr(M)^2 + mu tr(M^2))``,  ``V_t = h area_ref[t]`` (the triangle's volume, which
the programmed thickness conserves: ``h area_ref = h_A area_rest``; libshell's ``thickness * dA`` with
``dA = sqrt(det abar) / 2``).  libshell writes ``thickness / 4 * dA * (alpha / 2 tr(Mh)^2 + beta
tr(Mh^2))`` with ``Mh = abar^-1 (g - abar) = 2 M``: the same.  Lame constants of plane stress, libshell's
``alpha = Y nu / (1 - nu^2)``, ``beta = Y / (2 (1 + nu))``; morphsim's sheet is incompressible (``mu`` the
shear modulus, ``nu = 1/2``, ``Y = 3 mu``), so ``lambda = 2 mu`` and ``beta = mu``:

``E_t = mu V_t (tr(M)^2 + tr(M^2))``.

Small strains: the neo-Hookean ``mu V / 2 (tr(C) + 1 / det C - 3)`` with ``C = B g = I + 2 M`` expands to
``mu V (tr(M)^2 + tr(M^2)) + O(M^3)``, this energy (checked in ``tests/test_stvk.py``).  Units: energy in
``mu`` x length^3 (``x``, ``h`` lengths, ``mu`` a modulus).

Derivatives (``S = dE/dg``, symmetric 2 x 2):

* ``S = mu V (tr(M) B + B Eg B)``; ``dE/dF = 2 F S``; ``dE/dDs = dE/dF Dinv^T``;
* in a direction ``dF``: ``d(dE/dF) = 2 dF S + 2 F dS``, ``dS = mu V (tr(B dEg) B + B dEg B)``,
  ``dEg = (dF^T F + F^T dF) / 2``.

The Hessian in ``F`` (6 x 6, ``vec(F)`` column by column) maps to the corners by the constant ``dF/dx``
(as in :mod:`.neo_hookean`); ``project=True`` clamps the eigenvalues of the 6 x 6 matrix.

In closed form, with ``k = mu V``, ``W = F B`` and ``Q = F B F^T``: ``tr(B dEg) = <W, dF>`` (``B``, ``Eg``
symmetric) and ``(F B dEg B)_ip = (Q dF B)_ip / 2 + W_ir W_kp dF_kr / 2``, so

    d2E / dF_ip dF_jq = 2 delta_ij S_pq + k (2 W_ip W_jq + W_iq W_jp + Q_ij B_pq),

the neo-Hookean's form with ``2 S`` for ``k S``, ``B`` for ``g^-1`` and ``k`` for ``k phi``
(:func:`._membrane.corner_blocks`, which maps it to the corners).  :func:`hessian` (unprojected) uses it;
:func:`hessian_F`, direction by direction, is its independent check (``tests/test_stvk.py``) and the projected
path.

Stiffness: quadratic in ``g``, the stiffness grows under extension (``~ |F|^2``), so the rest bound
``stiffness_rows`` (Hessian at ``g = abar``) does not bound stretched states; ``state_stiffness_rows`` is
the Gershgorin bound of the Hessian at the current positions (the explicit solver checks its step
against it).  Under compression StVK softens (its well-known inversion weakness); the membrane's strains
here are small.
"""
import numpy as np

from morphsim.sim.terms import _membrane
from morphsim.sim.terms._membrane import abar, deformation_gradient, inv2 as _inv2

_F = deformation_gradient

NAME = "stvk"
ROLE = "stretch"

__all__ = ["applies", "elements", "energy", "gradient", "hessian", "hessian_F", "stiffness_rows",
           "state_stiffness_rows"]


def applies(model) -> bool:
    return model.stretch == NAME


def elements(model):
    return model.T












def _k(model):
    return model.membrane_stiffness()                                  # mu V_t


def _parts(model, F, s):
    """``(B, Eg, M, g)`` per triangle."""
    a11, a12, a22 = abar(model, s)
    A = np.stack([np.stack([a11, a12], -1), np.stack([a12, a22], -1)], -2)
    B, _ = _inv2(A)
    g = np.swapaxes(F, 1, 2) @ F
    Eg = 0.5 * (g - A)
    return B, Eg, B @ Eg, g


def _S(model, B, Eg, M):
    tr = np.trace(M, axis1=1, axis2=2)[:, None, None]
    return _k(model)[:, None, None] * (tr * B + B @ Eg @ B)


def energy(model, x, s):
    B, Eg, M, g = _parts(model, _F(model, x), s)
    tr = np.trace(M, axis1=1, axis2=2)
    return _k(model) * (tr * tr + np.einsum("tij,tji->t", M, M))


def gradient(model, x, s):
    F = _F(model, x)
    B, Eg, M, g = _parts(model, F, s)
    P = 2.0 * F @ _S(model, B, Eg, M)                                         # dE/dF (m, 3, 2)
    G = P @ np.swapaxes(model.Dinv, 1, 2)                                     # dE/dDs (m, 3, 2)
    g1, g2 = G[..., 0], G[..., 1]
    return np.stack([-(g1 + g2), g1, g2], axis=1)


def hessian_F(model, F, s):
    """(m, 6, 6) Hessian of ``E`` in ``vec(F)`` (index ``3 p + i`` is ``F[i, p]``)."""
    B, Eg, M, g = _parts(model, F, s)
    S = _S(model, B, Eg, M)
    k = _k(model)[:, None, None]
    m = len(F)
    HF = np.zeros((m, 6, 6))
    for q in range(6):
        dF = np.zeros((m, 3, 2))
        dF[:, q % 3, q // 3] = 1.0
        dEg = 0.5 * (np.swapaxes(dF, 1, 2) @ F + np.swapaxes(F, 1, 2) @ dF)
        tr = np.einsum("tij,tji->t", B, dEg)[:, None, None]
        dS = k * (tr * B + B @ dEg @ B)
        dP = 2.0 * (dF @ S + F @ dS)                                         # (m, 3, 2)
        HF[:, :, q] = np.swapaxes(dP, 1, 2).reshape(m, 6)                    # vec column by column
    return 0.5 * (HF + np.swapaxes(HF, 1, 2))


def hessian(model, x, s, project=False):
    """(m, 9, 9) corner Hessians at ``x``: the closed form of the module docstring; ``project``: from
    :func:`hessian_F`, its 6 x 6 eigenvalues clamped."""
    if project:
        return _membrane.corner_hessian(hessian_F, model, x, s, project)
    F = _F(model, x)
    B, Eg, M, g = _parts(model, F, s)
    return _membrane.corner_blocks(model, F, 2.0 * _S(model, B, Eg, M), B, _k(model))


def stiffness_rows(model, L, w):
    """Gershgorin rows of the Hessian at the rest state of ``L`` (``g = abar``)."""
    return _membrane.rest_stiffness_rows(hessian_F, model, L)


def state_stiffness_rows(model, x, s):
    """Gershgorin rows of the Hessian at the current positions ``x``."""
    return _membrane.state_stiffness_rows(hessian_F, model, x, s)
