"""Taichi kernels of the Saint Venant-Kirchhoff membrane (NumPy definition and derivation:
``morphsim/sim/terms/stvk.py``).

``E = mu V (tr(M)^2 + tr(M^2))``, ``M = abar^-1 Eg``, ``Eg = (g - abar) / 2``, ``g = F^T F``,
``F = [x1 - x0, x2 - x0] Dinv``; ``dE/dDs = 2 F S Dinv^T``, ``S = mu V (tr(M) abar^-1 + abar^-1 Eg abar^-1)``.
Interface: ``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi import lerp_rest, rest_fields

NAME = "stvk"
ELEMENT = "triangle"


@ti.data_oriented
class Term:
    def __init__(self, model, fp, np_fp, x, elements, out):
        m = model.n_triangles
        self.x, self.T, self.tri_f = x, elements, out
        self.rest0, self.rest1 = rest_fields(model, fp, np_fp)
        self.Dinv = ti.Matrix.field(2, 2, fp, shape=m)
        self.l2m = ti.Matrix.field(3, 3, fp, shape=m)
        self.k = ti.field(fp, shape=m)                      # mu h area_ref
        self.Dinv.from_numpy(model.Dinv.astype(np_fp))
        self.l2m.from_numpy(model.len2metric.astype(np_fp))
        self.k.from_numpy((model.mu * model.thickness * model.area_ref).astype(np_fp))

    @ti.func
    def corners(self, t, s, want_energy: ti.template()):
        L = lerp_rest(self.rest0, self.rest1, t, s)
        a = self.l2m[t] @ (L * L)                  # (abar11, abar12, abar22)
        deta = a[0] * a[2] - a[1] * a[1]
        A = ti.Matrix([[a[0], a[1]], [a[1], a[2]]])
        B = ti.Matrix([[a[2], -a[1]], [-a[1], a[0]]]) / deta          # abar^-1
        i = self.T[t]
        x0 = self.x[i[0]]
        Fm = ti.Matrix.cols([self.x[i[1]] - x0, self.x[i[2]] - x0]) @ self.Dinv[t]     # 3 x 2
        Eg = 0.5 * (Fm.transpose() @ Fm - A)
        M = B @ Eg
        tr = M[0, 0] + M[1, 1]
        k = self.k[t]
        energy = 0.0
        if ti.static(want_energy):
            energy = k * (tr * tr + (M @ M).trace())
        else:
            S = k * (tr * B + B @ Eg @ B)
            G = 2.0 * (Fm @ S) @ self.Dinv[t].transpose()               # dE/d[x1-x0, x2-x0]
            g1 = ti.Vector([G[0, 0], G[1, 0], G[2, 0]])
            g2 = ti.Vector([G[0, 1], G[1, 1], G[2, 1]])
            self.tri_f[3 * t + 0] = g1 + g2
            self.tri_f[3 * t + 1] = -g1
            self.tri_f[3 * t + 2] = -g2
        return energy
