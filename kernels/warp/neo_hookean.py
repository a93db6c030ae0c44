"""Warp kernels of the incompressible neo-Hookean membrane (NumPy definition:
``morphsim/sim/terms/neo_hookean.py``).

``E = mu h A / 2 (tr(g abar^-1) + det(abar) / det(g) - 3)``, ``g = F^T F``, ``F = [x1 - x0, x2 - x0] Dinv``.
Interface: ``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

NAME = "neo_hookean"
ELEMENT = "triangle"


def arrays(model):
    return [(model.rest0, "vec3"), (model.rest1, "vec3"), (model.Dinv, "mat22"), (model.len2metric, "mat33"),
            (model.mu * model.thickness * model.area_ref, "scalar")]


def build(t):
    scalar, vec3, mat22, mat33, lerp3, abar_of = t.scalar, t.vec3, t.mat22, t.mat33, t.lerp3, t.abar_of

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

    @t.kernel
    def tri_forces_nh(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                      rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                      Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                      nh_c: wp.array(dtype=scalar), s: scalar, tri_f: wp.array(dtype=vec3)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        g1, g2 = nh_grad_ds(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, nh_c[t])
        tri_f[3 * t + 0] = g1 + g2
        tri_f[3 * t + 1] = -g1
        tri_f[3 * t + 2] = -g2

    @t.kernel
    def tri_energy_nh(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                      rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                      Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                      nh_c: wp.array(dtype=scalar), s: scalar, out: wp.array(dtype=scalar)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        out[t] = nh_energy(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, nh_c[t])

    return tri_forces_nh, tri_energy_nh
