"""Taichi kernels of the incompressible neo-Hookean membrane (NumPy definition:
``morphsim/sim/terms/neo_hookean.py``).

``E = mu h A / 2 (tr(g abar^-1) + det(abar) / det(g) - 3)``, ``g = F^T F``, ``F = [x1 - x0, x2 - x0] Dinv``.
Interface: ``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi import lerp_rest, rest_fields

NAME = "neo_hookean"
ELEMENT = "triangle"


@ti.data_oriented
class Term:
    def __init__(self, model, fp, np_fp, x, elements, out):
        m = model.n_triangles
        self.x, self.T, self.tri_f = x, elements, out
        self.rest0, self.rest1 = rest_fields(model, fp, np_fp)
        self.Dinv = ti.Matrix.field(2, 2, fp, shape=m)
        self.l2m = ti.Matrix.field(3, 3, fp, shape=m)
        self.nh_k = ti.field(fp, shape=m)                     # mu h area_ref
        self.Dinv.from_numpy(model.Dinv.astype(np_fp))
        self.l2m.from_numpy(model.len2metric.astype(np_fp))
        self.nh_k.from_numpy((model.mu * model.thickness * model.area_ref).astype(np_fp))

    @ti.func
    def corners(self, t, s, want_energy: ti.template()):
        L = lerp_rest(self.rest0, self.rest1, t, s)
        a = self.l2m[t] @ (L * L)                  # (abar11, abar12, abar22)
        deta = a[0] * a[2] - a[1] * a[1]
        B = ti.Matrix([[a[2], -a[1]], [-a[1], a[0]]]) / deta          # abar^-1
        i = self.T[t]
        x0 = self.x[i[0]]
        d1, d2 = self.x[i[1]] - x0, self.x[i[2]] - x0
        Dinv = self.Dinv[t]
        Fm = ti.Matrix.cols([d1, d2]) @ Dinv                            # 3 x 2
        g = Fm.transpose() @ Fm
        detg = g[0, 0] * g[1, 1] - g[0, 1] * g[1, 0]
        k = self.nh_k[t]
        energy = 0.0
        if ti.static(want_energy):
            tr = B[0, 0] * g[0, 0] + 2.0 * B[0, 1] * g[0, 1] + B[1, 1] * g[1, 1]
            energy = 0.5 * k * (tr + deta / detg - 3.0)
        else:
            ginv = ti.Matrix([[g[1, 1], -g[0, 1]], [-g[1, 0], g[0, 0]]]) / detg
            S = B - (deta / detg) * ginv                                 # dPsi/dg
            G = (k * (Fm @ S)) @ Dinv.transpose()                        # dE/d[x1-x0, x2-x0]
            g1 = ti.Vector([G[0, 0], G[1, 0], G[2, 0]])
            g2 = ti.Vector([G[0, 1], G[1, 1], G[2, 1]])
            self.tri_f[3 * t + 0] = g1 + g2
            self.tri_f[3 * t + 1] = -g1
            self.tri_f[3 * t + 2] = -g2
        return energy
