"""Taichi kernels of the Saint Venant-Kirchhoff membrane (NumPy definition and derivation:
``morphsim/sim/terms/stvk.py``).

``E = mu V (tr(M)^2 + tr(M^2))``, ``M = abar^-1 Eg``, ``Eg = (g - abar) / 2``, ``g = F^T F``,
``F = [x1 - x0, x2 - x0] Dinv``; ``dE/dDs = 2 F S Dinv^T``, ``S = mu V (tr(M) abar^-1 + abar^-1 Eg abar^-1)``.
Interface: ``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi._membrane import Membrane

NAME = "stvk"
ELEMENT = "triangle"


@ti.data_oriented
class Term(Membrane):
    @ti.func
    def corners(self, t, s, want_energy: ti.template()):
        a = self.metric(t, s)                      # (abar11, abar12, abar22)
        deta = a[0] * a[2] - a[1] * a[1]
        A = ti.Matrix([[a[0], a[1]], [a[1], a[2]]])
        B = ti.Matrix([[a[2], -a[1]], [-a[1], a[0]]]) / deta          # abar^-1
        Fm = self.deformation(t)                                        # 3 x 2
        Eg = 0.5 * (Fm.transpose() @ Fm - A)
        M = B @ Eg
        tr = M[0, 0] + M[1, 1]
        k = self.k[t]
        energy = 0.0
        if ti.static(want_energy):
            energy = k * (tr * tr + (M @ M).trace())
        else:
            self.scatter(t, 2.0 * (Fm @ (k * (tr * B + B @ Eg @ B))))   # dE/dF = 2 F S
        return energy
