"""Warp kernels of the Saint Venant-Kirchhoff membrane (NumPy definition and derivation:
``morphsim/sim/terms/stvk.py``).

``E = mu V (tr(M)^2 + tr(M^2))``, ``M = abar^-1 (g - abar) / 2``, ``g = F^T F``,
``F = [x1 - x0, x2 - x0] Dinv``, ``V = h area_ref``; ``dE/dDs = 2 F S Dinv^T`` with
``S = mu V (tr(M) abar^-1 + abar^-1 Eg abar^-1)``.  Interface: ``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

from kernels.warp import _membrane

NAME = "stvk"
ELEMENT = "triangle"


arrays = _membrane.arrays          # rest0, rest1, Dinv, len2metric, mu h area_ref per triangle


def build(t):
    scalar, vec3, mat22 = t.scalar, t.vec3, t.mat22

    @t.func
    def stvk_energy(x0: vec3, x1: vec3, x2: vec3, Dinv: mat22, abar: mat22, k: scalar) -> scalar:
        F = wp.matrix_from_cols(x1 - x0, x2 - x0) * Dinv
        M = wp.inverse(abar) * (scalar(0.5) * (wp.transpose(F) * F - abar))
        tr = wp.trace(M)
        return k * (tr * tr + wp.trace(M * M))

    @t.func
    def stvk_grad_ds(x0: vec3, x1: vec3, x2: vec3, Dinv: mat22, abar: mat22, k: scalar):
        # dE/dDs = 2 F S Dinv^T (3 x 2), S = k (tr(M) B + B Eg B)
        F = wp.matrix_from_cols(x1 - x0, x2 - x0) * Dinv
        B = wp.inverse(abar)
        Eg = scalar(0.5) * (wp.transpose(F) * F - abar)
        S = k * (wp.trace(B * Eg) * B + B * Eg * B)
        G = scalar(2.0) * (F * S) * wp.transpose(Dinv)
        return vec3(G[0, 0], G[1, 0], G[2, 0]), vec3(G[0, 1], G[1, 1], G[2, 1])

    return _membrane.kernels(t, stvk_energy, stvk_grad_ds)
