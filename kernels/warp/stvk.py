"""Warp kernels of the Saint Venant-Kirchhoff membrane (NumPy definition and derivation:
``morphsim/sim/terms/stvk.py``).

``E = mu V (tr(M)^2 + tr(M^2))``, ``M = abar^-1 (g - abar) / 2``, ``g = F^T F``,
``F = [x1 - x0, x2 - x0] Dinv``, ``V = h area_ref``; ``dE/dDs = 2 F S Dinv^T`` with
``S = mu V (tr(M) abar^-1 + abar^-1 Eg abar^-1)``.  Interface: ``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

NAME = "stvk"
ELEMENT = "triangle"


def arrays(model):
    return [(model.rest0, "vec3"), (model.rest1, "vec3"), (model.Dinv, "mat22"), (model.len2metric, "mat33"),
            (model.mu * model.thickness * model.area_ref, "scalar")]


def build(t):
    scalar, vec3, mat22, mat33, lerp3, abar_of = t.scalar, t.vec3, t.mat22, t.mat33, t.lerp3, t.abar_of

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

    @t.kernel
    def tri_forces_stvk(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                        rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                        Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                        k: wp.array(dtype=scalar), s: scalar, tri_f: wp.array(dtype=vec3)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        g1, g2 = stvk_grad_ds(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, k[t])
        tri_f[3 * t + 0] = g1 + g2
        tri_f[3 * t + 1] = -g1
        tri_f[3 * t + 2] = -g2

    @t.kernel
    def tri_energy_stvk(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                        rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                        Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                        k: wp.array(dtype=scalar), s: scalar, out: wp.array(dtype=scalar)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        out[t] = stvk_energy(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, k[t])

    return tri_forces_stvk, tri_energy_stvk
