"""Taichi kernels of the hinge bending ``E_b = w(s) (theta - s theta1)^2``, ``theta = atan2((N1 x N2) . e / |e|, N1 . N2)``
(NumPy definition, the angle's sign and gradient: ``morphsim/sim/terms/hinge.py``), and the branch-free
``fast_atan2`` they use.  Interface: ``kernels/taichi/__init__.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations
import numpy as np
import taichi as ti

NAME = "hinge"
ELEMENT = "hinge"

# Cephes' atan (relative error < 2.3e-16, checked against numpy.arctan2 in the tests), branch-free:
# ~15 % faster than libm's atan2 called from Taichi's CPU code, and the same code on every device
_ATAN_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
           -1.228866684490136173410e2, -6.485021904942025371773e1)
_ATAN_Q = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
           4.853903996359136964868e2, 1.945506571482613964425e2)
_PI = 3.14159265358979323846


@ti.func
def fast_atan2(y, x):
    """atan2(y, x) in (-pi, pi]: reduce to t = min/max in [0, 1] (and t -> (t - 1) / (t + 1) above 0.66,
    adding pi/4), a rational minimax approximation there, then the octant fix-ups."""
    a, b = ti.abs(y), ti.abs(x)
    swap = a > b
    lo, hi = ti.min(a, b), ti.max(a, b)
    big = lo > 0.66 * hi
    num = ti.select(big, lo - hi, lo)
    den = ti.select(big, lo + hi, hi)
    t = num / ti.select(den == 0.0, 1.0, den)
    z = t * t
    p = (((_ATAN_P[0] * z + _ATAN_P[1]) * z + _ATAN_P[2]) * z + _ATAN_P[3]) * z + _ATAN_P[4]
    q = ((((z + _ATAN_Q[0]) * z + _ATAN_Q[1]) * z + _ATAN_Q[2]) * z + _ATAN_Q[3]) * z + _ATAN_Q[4]
    r = t + t * z * p / q
    r = ti.select(big, r + 0.25 * _PI, r)
    r = ti.select(swap, 0.5 * _PI - r, r)
    r = ti.select(x < 0.0, _PI - r, r)
    return ti.select(y < 0.0, -r, r)


@ti.data_oriented
class Term:
    def __init__(self, model, fp, np_fp, x, elements, out):
        H = elements.shape[0]                      # >= 1: padded when the model has no hinges
        self.x, self.hinges, self.hinge_f = x, elements, out
        self.hinge_w0, self.hinge_w1 = ti.field(fp, shape=H), ti.field(fp, shape=H)
        self.hinge_theta1 = ti.field(fp, shape=H)
        w0, w1, th1 = np.zeros(H, np_fp), np.zeros(H, np_fp), np.zeros(H, np_fp)
        if len(model.hinges):
            w0[:], w1[:], th1[:] = model.hinge_w0, model.hinge_w1, model.hinge_rest_angles(1.0)
        self.hinge_w0.from_numpy(w0)
        self.hinge_w1.from_numpy(w1)
        self.hinge_theta1.from_numpy(th1)

    @ti.func
    def corners(self, e, s, want_energy: ti.template()):
        h = self.hinges[e]
        x0, x1, x2, x3 = self.x[h[0]], self.x[h[1]], self.x[h[2]], self.x[h[3]]
        ed = x1 - x0
        le2 = ed.dot(ed)
        le = ti.sqrt(le2)
        N1 = ed.cross(x2 - x0)
        N2 = (x0 - x1).cross(x3 - x1)
        theta = fast_atan2(N1.cross(N2).dot(ed), N1.dot(N2) * le)
        w = (1.0 - s) * self.hinge_w0[e] + s * self.hinge_w1[e]
        d = theta - s * self.hinge_theta1[e]
        energy = 0.0
        if ti.static(want_energy):
            energy = w * d * d
        else:
            # force = c dtheta/dx
            c = -2.0 * w * d
            f2 = (-c * le / N1.dot(N1)) * N1
            f3 = (-c * le / N2.dot(N2)) * N2
            inv_le2 = 1.0 / le2
            a2 = (x2 - x0).dot(ed) * inv_le2
            a3 = (x3 - x0).dot(ed) * inv_le2
            f1 = -a2 * f2 - a3 * f3
            self.hinge_f[4 * e + 0] = -(f1 + f2 + f3)        # = -(1 - a2) f2 - (1 - a3) f3
            self.hinge_f[4 * e + 1] = f1
            self.hinge_f[4 * e + 2] = f2
            self.hinge_f[4 * e + 3] = f3
        return energy
