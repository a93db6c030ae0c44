"""Taichi kernels of the triangle-edge springs (NumPy definition: ``morphsim/sim/terms/springs.py``).

``E_t = sum_k c / 2 (l_k / L_k(s) - 1)^2``, edge ``k`` from ``T[t, k]`` to ``T[t, k + 1]``.  Interface:
``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi import lerp_rest, rest_fields

NAME = "springs"
ELEMENT = "triangle"


@ti.data_oriented
class Term:
    def __init__(self, model, fp, np_fp, x, elements, out):
        self.x, self.T, self.tri_f = x, elements, out
        self.rest0, self.rest1 = rest_fields(model, fp, np_fp)
        self.spring_c = ti.field(fp, shape=model.n_triangles)
        self.spring_c.from_numpy(model.spring_c.astype(np_fp))

    @ti.func
    def corners(self, t, s, want_energy: ti.template()):
        L = lerp_rest(self.rest0, self.rest1, t, s)
        c = self.spring_c[t]
        i = self.T[t]
        xa, xb, xc = self.x[i[0]], self.x[i[1]], self.x[i[2]]
        e0, e1, e2 = xb - xa, xc - xb, xa - xc
        l0, l1, l2 = e0.norm(), e1.norm(), e2.norm()
        r0, r1, r2 = l0 / L[0] - 1.0, l1 / L[1] - 1.0, l2 / L[2] - 1.0
        energy = 0.0
        if ti.static(want_energy):
            energy = 0.5 * c * (r0 * r0 + r1 * r1 + r2 * r2)
        else:
            # fe_k = dE/dl_k e_k / l_k is the gradient at the edge's end: corner k gets fe_k - fe_{k-1}
            g0 = (c * r0 / (L[0] * l0)) * e0
            g1 = (c * r1 / (L[1] * l1)) * e1
            g2 = (c * r2 / (L[2] * l2)) * e2
            self.tri_f[3 * t + 0] = g0 - g2
            self.tri_f[3 * t + 1] = g1 - g0
            self.tri_f[3 * t + 2] = g2 - g1
        return energy
