"""Warp kernels of the incompressible neo-Hookean membrane (NumPy definition:
``morphsim/sim/terms/neo_hookean.py``).

``E = mu h A / 2 (tr(g abar^-1) + det(abar) / det(g) - 3)``, ``g = F^T F``, ``F = [x1 - x0, x2 - x0] Dinv``.
Interface: ``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

from kernels.warp import _membrane

NAME = "neo_hookean"
ELEMENT = "triangle"


arrays = _membrane.arrays          # rest0, rest1, Dinv, len2metric, mu h area_ref per triangle


def build(t):
    scalar, vec3, mat22 = t.scalar, t.vec3, t.mat22

    @t.func
    def nh_energy(x0: vec3, x1: vec3, x2: vec3, Dinv: mat22, abar: mat22, k: scalar) -> scalar:
        F = wp.matrix_from_cols(x1 - x0, x2 - x0) * Dinv
        g = wp.transpose(F) * F
        return scalar(0.5) * k * (wp.trace(g * wp.inverse(abar))
                                  + wp.determinant(abar) / wp.determinant(g) - scalar(3.0))

    @t.func
    def nh_grad_ds(x0: vec3, x1: vec3, x2: vec3, Dinv: mat22, abar: mat22, k: scalar):
        # dE/dF = mu h A F S with S = abar^-1 - det(abar)/det(g) g^-1;  dE/dDs = dE/dF Dinv^T  (3 x 2)
        F = wp.matrix_from_cols(x1 - x0, x2 - x0) * Dinv
        g = wp.transpose(F) * F
        S = wp.inverse(abar) - (wp.determinant(abar) / wp.determinant(g)) * wp.inverse(g)
        G = k * (F * S) * wp.transpose(Dinv)
        return vec3(G[0, 0], G[1, 0], G[2, 0]), vec3(G[0, 1], G[1, 1], G[2, 1])

    return _membrane.kernels(t, nh_energy, nh_grad_ds)
