"""Taichi kernels of the incompressible neo-Hookean membrane (NumPy definition:
``morphsim/sim/terms/neo_hookean.py``).

``E = mu h A / 2 (tr(g abar^-1) + det(abar) / det(g) - 3)``, ``g = F^T F``, ``F = [x1 - x0, x2 - x0] Dinv``.
Interface: ``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi._membrane import Membrane

NAME = "neo_hookean"
ELEMENT = "triangle"


@ti.data_oriented
class Term(Membrane):
    @ti.func
    def corners(self, t, s, want_energy: ti.template()):
        a = self.metric(t, s)                      # (abar11, abar12, abar22)
        deta = a[0] * a[2] - a[1] * a[1]
        B = ti.Matrix([[a[2], -a[1]], [-a[1], a[0]]]) / deta          # abar^-1
        Fm = self.deformation(t)                                        # 3 x 2
        g = Fm.transpose() @ Fm
        detg = g[0, 0] * g[1, 1] - g[0, 1] * g[1, 0]
        k = self.k[t]
        energy = 0.0
        if ti.static(want_energy):
            tr = B[0, 0] * g[0, 0] + 2.0 * B[0, 1] * g[0, 1] + B[1, 1] * g[1, 1]
            energy = 0.5 * k * (tr + deta / detg - 3.0)
        else:
            ginv = ti.Matrix([[g[1, 1], -g[0, 1]], [-g[1, 0], g[0, 0]]]) / detg
            S = B - (deta / detg) * ginv                                 # dPsi/dg
            self.scatter(t, k * (Fm @ S))
        return energy
