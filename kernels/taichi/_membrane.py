"""What the Taichi kernels of the membrane terms (``neo_hookean``, ``stvk``) share: the per-triangle fields
(rest lengths, ``Dinv``, ``len2metric``, ``k = mu h area_ref``), the programmed metric at ``s``, the
deformation gradient and the corner forces from ``dE/d[x1 - x0, x2 - x0]``.  Not a term module (the
leading underscore keeps it out of :func:`kernels.taichi.names`); a term's ``Term`` subclasses
:class:`Membrane` and writes its ``corners``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import taichi as ti

from kernels.taichi import lerp_rest, rest_fields


@ti.data_oriented
class Membrane:
    def __init__(self, model, fp, np_fp, x, elements, out):
        m = model.n_triangles
        self.x, self.T, self.tri_f = x, elements, out
        self.rest0, self.rest1 = rest_fields(model, fp, np_fp)
        self.Dinv = ti.Matrix.field(2, 2, fp, shape=m)
        self.l2m = ti.Matrix.field(3, 3, fp, shape=m)
        self.k = ti.field(fp, shape=m)                      # mu h area_ref
        self.Dinv.from_numpy(model.Dinv.astype(np_fp))
        self.l2m.from_numpy(model.len2metric.astype(np_fp))
        self.k.from_numpy(model.membrane_stiffness().astype(np_fp))

    @ti.func
    def metric(self, t, s):
        """``(abar11, abar12, abar22)`` of triangle ``t``'s rest lengths at ``s``."""
        L = lerp_rest(self.rest0, self.rest1, t, s)
        return self.l2m[t] @ (L * L)

    @ti.func
    def deformation(self, t):
        """``F = [x1 - x0, x2 - x0] Dinv`` (3 x 2)."""
        i = self.T[t]
        x0 = self.x[i[0]]
        return ti.Matrix.cols([self.x[i[1]] - x0, self.x[i[2]] - x0]) @ self.Dinv[t]

    @ti.func
    def scatter(self, t, P):
        """The corner forces of ``dE/dF = P`` (3 x 2): ``G = P Dinv^T`` is ``dE/d[x1 - x0, x2 - x0]``."""
        G = P @ self.Dinv[t].transpose()
        g1 = ti.Vector([G[0, 0], G[1, 0], G[2, 0]])
        g2 = ti.Vector([G[0, 1], G[1, 1], G[2, 1]])
        self.tri_f[3 * t + 0] = g1 + g2
        self.tri_f[3 * t + 1] = -g1
        self.tri_f[3 * t + 2] = -g2
