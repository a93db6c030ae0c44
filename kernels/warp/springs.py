"""Warp kernels of the triangle-edge springs (NumPy definition: ``morphsim/sim/terms/springs.py``).

``E_t = sum_k c / 2 (l_k / L_k(s) - 1)^2``, edge ``k`` from ``T[t, k]`` to ``T[t, k + 1]``.  Interface:
``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

NAME = "springs"
ELEMENT = "triangle"


def arrays(model):
    return [(model.rest0, "vec3"), (model.rest1, "vec3"), (model.spring_c, "scalar")]


def build(t):
    scalar, vec3, lerp3 = t.scalar, t.vec3, t.lerp3

    @t.func
    def spring_energy(xa: vec3, xb: vec3, L: scalar, c: scalar) -> scalar:
        # E = c / 2 (l / L - 1)^2
        r = wp.length(xb - xa) / L - scalar(1.0)
        return scalar(0.5) * c * r * r

    @t.func
    def spring_grad_b(xa: vec3, xb: vec3, L: scalar, c: scalar) -> vec3:
        # dE/dxb = c (l / L - 1) / L * (xb - xa) / l   (= -dE/dxa)
        d = xb - xa
        l = wp.length(d)
        return (c * (l / L - scalar(1.0)) / (L * l)) * d

    @t.kernel
    def tri_forces_springs(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                           rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                           spring_c: wp.array(dtype=scalar), s: scalar, tri_f: wp.array(dtype=vec3)):
        t = wp.tid()
        tri = T[t]
        L = lerp3(rest0[t], rest1[t], s)
        c = spring_c[t]
        x0 = x[tri[0]]
        x1 = x[tri[1]]
        x2 = x[tri[2]]
        # edge k: T[k] -> T[k+1]; force = -grad
        g0 = spring_grad_b(x0, x1, L[0], c)
        g1 = spring_grad_b(x1, x2, L[1], c)
        g2 = spring_grad_b(x2, x0, L[2], c)
        tri_f[3 * t + 0] = g0 - g2
        tri_f[3 * t + 1] = g1 - g0
        tri_f[3 * t + 2] = g2 - g1

    @t.kernel
    def tri_energy_springs(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                           rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                           spring_c: wp.array(dtype=scalar), s: scalar, out: wp.array(dtype=scalar)):
        t = wp.tid()
        tri = T[t]
        L = lerp3(rest0[t], rest1[t], s)
        c = spring_c[t]
        out[t] = (spring_energy(x[tri[0]], x[tri[1]], L[0], c) + spring_energy(x[tri[1]], x[tri[2]], L[1], c)
                  + spring_energy(x[tri[2]], x[tri[0]], L[2], c))

    return tri_forces_springs, tri_energy_springs
