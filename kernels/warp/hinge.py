"""Warp kernels of the hinge bending ``E_b = w(s) (theta - s theta1)^2`` (NumPy definition and the angle's sign and
gradient: ``morphsim/sim/terms/hinge.py``).  Interface: ``kernels/warp/__init__.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import warp as wp

NAME = "hinge"
ELEMENT = "hinge"


def arrays(model):
    return [(model.hinge_w0, "scalar"), (model.hinge_w1, "scalar"), (model.hinge_rest_angles(1.0), "scalar")]


def build(t):
    scalar, vec3 = t.scalar, t.vec3

    @t.func
    def hinge_theta(x0: vec3, x1: vec3, x2: vec3, x3: vec3) -> scalar:
        # theta = atan2((n1 x n2) . e_hat, n1 . n2), n1 of (v0, v1, v2), n2 of (v1, v0, v3)
        e = x1 - x0
        n1 = wp.cross(e, x2 - x0)
        n2 = wp.cross(x0 - x1, x3 - x1)
        return wp.atan2(wp.dot(wp.cross(n1, n2), e) / wp.length(e), wp.dot(n1, n2))

    @t.kernel
    def hinge_forces(x: wp.array(dtype=vec3), hinges: wp.array(dtype=wp.vec4i),
                     w0: wp.array(dtype=scalar), w1: wp.array(dtype=scalar), theta1: wp.array(dtype=scalar),
                     s: scalar, hinge_f: wp.array(dtype=vec3)):
        # force_j = -2 w (theta - s theta1) dtheta/dx_j
        e = wp.tid()
        h = hinges[e]
        x0 = x[h[0]]
        x1 = x[h[1]]
        x2 = x[h[2]]
        x3 = x[h[3]]
        ev = x1 - x0
        le2 = wp.dot(ev, ev)
        le = wp.sqrt(le2)
        n1 = wp.cross(ev, x2 - x0)
        n2 = wp.cross(x0 - x1, x3 - x1)
        theta = wp.atan2(wp.dot(wp.cross(n1, n2), ev) / le, wp.dot(n1, n2))
        d2 = -(le / wp.dot(n1, n1)) * n1
        d3 = -(le / wp.dot(n2, n2)) * n2
        a2 = wp.dot(x2 - x0, ev) / le2
        a3 = wp.dot(x3 - x0, ev) / le2
        d0 = -(scalar(1.0) - a2) * d2 - (scalar(1.0) - a3) * d3
        d1 = -a2 * d2 - a3 * d3
        c = scalar(-2.0) * ((scalar(1.0) - s) * w0[e] + s * w1[e]) * (theta - s * theta1[e])
        hinge_f[4 * e + 0] = c * d0
        hinge_f[4 * e + 1] = c * d1
        hinge_f[4 * e + 2] = c * d2
        hinge_f[4 * e + 3] = c * d3

    @t.kernel
    def hinge_energy(x: wp.array(dtype=vec3), hinges: wp.array(dtype=wp.vec4i),
                     w0: wp.array(dtype=scalar), w1: wp.array(dtype=scalar), theta1: wp.array(dtype=scalar),
                     s: scalar, out: wp.array(dtype=scalar)):
        e = wp.tid()
        h = hinges[e]
        d = hinge_theta(x[h[0]], x[h[1]], x[h[2]], x[h[3]]) - s * theta1[e]
        out[e] = ((scalar(1.0) - s) * w0[e] + s * w1[e]) * d * d

    return hinge_forces, hinge_energy
