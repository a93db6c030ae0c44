"""What the Warp kernels of the membrane terms (``neo_hookean``, ``stvk``) share: their per-triangle arrays
and the two kernels around a term's element functions (the programmed metric of the rest lengths at ``s``,
the corner forces from ``dE/dDs``).  Not a term module (the leading underscore keeps it out of the
registry, :func:`kernels.warp_backend.term_modules`).
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp


def arrays(model):
    """``rest0``, ``rest1``, ``Dinv``, ``len2metric`` and ``k = mu h area_ref`` per triangle."""
    return [(model.rest0, "vec3"), (model.rest1, "vec3"), (model.Dinv, "mat22"), (model.len2metric, "mat33"),
            (model.membrane_stiffness(), "scalar")]


def kernels(t, energy, grad_ds):
    """``(forces kernel, energy kernel)`` of a membrane whose ``wp.func`` ``energy(x0, x1, x2, Dinv, abar, k)``
    is the element energy and ``grad_ds(...)`` returns the two columns of ``dE/d[x1 - x0, x2 - x0]``; the
    corner forces are ``(g1 + g2, -g1, -g2)``.  A closure per term: Warp keys each by what it captures."""
    vec3, mat22, mat33, scalar, lerp3, abar_of = t.vec3, t.mat22, t.mat33, t.scalar, t.lerp3, t.abar_of

    @t.kernel
    def tri_forces(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                   rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                   Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                   k: wp.array(dtype=scalar), s: scalar, tri_f: wp.array(dtype=vec3)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        g1, g2 = grad_ds(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, k[t])
        tri_f[3 * t + 0] = g1 + g2
        tri_f[3 * t + 1] = -g1
        tri_f[3 * t + 2] = -g2

    @t.kernel
    def tri_energy(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i),
                   rest0: wp.array(dtype=vec3), rest1: wp.array(dtype=vec3),
                   Dinv: wp.array(dtype=mat22), l2m: wp.array(dtype=mat33),
                   k: wp.array(dtype=scalar), s: scalar, out: wp.array(dtype=scalar)):
        t = wp.tid()
        tri = T[t]
        abar = abar_of(l2m[t], lerp3(rest0[t], rest1[t], s))
        out[t] = energy(x[tri[0]], x[tri[1]], x[tri[2]], Dinv[t], abar, k[t])

    return tri_forces, tri_energy
