"""Programmed curvature: the hinges' rest angles from a programmed second fundamental form ``bbar``.

A sheet whose actuated state should have the metric ``abar`` and the second fundamental form ``bbar``
(both per triangle, ``(m, 2, 2)`` bilinear forms on reference-plane vectors; ``bbar`` in 1 / length, ``abar``
dimensionless) bends to the rest angle ``theta_bar`` at each hinge, ``E_e = w_e(s) (theta_e - s theta_bar_e)^2``
(:mod:`morphsim.sim.terms.hinge`), ramped with the metric.

Per hinge ``(v0, v1, v2, v3)`` (triangles ``(v0, v1, v2)`` and ``(v1, v0, v3)``, anticlockwise in the
reference plane):

1. The two triangles are unfolded flat with their programmed lengths: ``u0 = (0, 0)``, ``u1 = (l, 0)``,
   ``u2`` above and ``u3`` below the edge (the orientation of the reference triangles).
2. Each triangle's reference-to-unfolded map ``Phi`` (``Phi [X1 - X0, X2 - X0] = [u1 - u0, u2 - u0]``,
   ``Phi^T Phi = abar``, the triangle's programmed metric) carries ``bbar`` to the unfolded coordinates,
   ``B = Phi^-T bbar Phi^-1``; the hinge takes the mean of its two triangles' ``B``.
3. The four points are lifted onto the quadric ``z = (u - c)^T B (u - c) / 2`` about the edge's midpoint
   ``c``, and ``theta_bar`` is the dihedral angle of the lifted points (:func:`morphsim.sim.terms.hinge.angle`,
   the energy's own angle and sign).

For a surface with fundamental forms ``(abar, bbar)`` this is the dihedral angle of the inscribed mesh to
second order in the edge length: a mesh laid on the cylinder ``z = kappa x^2 / 2`` (``abar = I``,
``bbar = kappa e1 e1``) has the angles ``theta_bar`` up to O((kappa edge)^3) (``tests/test_curvature_rest.py``
checks it against the dihedral angles of vertices placed on the exact cylinder of radius ``1 / kappa``).
``bbar`` positive definite curves the sheet towards ``+z`` (the side of the reference triangles' normal).
"""
from __future__ import annotations

import numpy as np

__all__ = ["rest_angles", "unfolded_hinges"]


def _local_edge(T, t, p, q):
    """The local index ``k`` of edge ``p -> q`` in triangles ``t`` (``T[t, k] = p``, ``T[t, k + 1] = q``)."""
    return np.argmax((T[t] == p[:, None]) & (np.roll(T[t], -1, axis=1) == q[:, None]), axis=1)


def unfolded_hinges(T: np.ndarray, hinges: np.ndarray, hinge_tris: np.ndarray, rest1: np.ndarray) -> np.ndarray:
    """``(H, 4, 2)``: each hinge's corners laid flat with the programmed lengths ``rest1`` (m, 3): ``u0`` at
    the origin, ``u1`` on the positive x axis, ``u2`` above it, ``u3`` below."""
    T = np.asarray(T)
    t0, t1 = hinge_tris[:, 0], hinge_tris[:, 1]
    v0, v1 = hinges[:, 0], hinges[:, 1]
    k0 = _local_edge(T, t0, v0, v1)
    k1 = _local_edge(T, t1, v1, v0)
    l01 = rest1[t0, k0]
    l12, l20 = rest1[t0, (k0 + 1) % 3], rest1[t0, (k0 + 2) % 3]
    l03, l31 = rest1[t1, (k1 + 1) % 3], rest1[t1, (k1 + 2) % 3]

    def apex(d0, d1, sign):
        # |u - u0| = d0, |u - u1| = d1 with u0 = 0, u1 = (l01, 0)
        x = (d0 ** 2 - d1 ** 2 + l01 ** 2) / (2.0 * l01)
        y = np.sqrt(np.maximum(d0 ** 2 - x ** 2, 0.0))
        return np.stack([x, sign * y], axis=-1)

    u = np.zeros((len(hinges), 4, 2))
    u[:, 1, 0] = l01
    u[:, 2] = apex(l20, l12, 1.0)
    u[:, 3] = apex(l03, l31, -1.0)
    return u


def rest_angles(X: np.ndarray, T: np.ndarray, hinges: np.ndarray, hinge_tris: np.ndarray, rest1: np.ndarray,
                bbar: np.ndarray) -> np.ndarray:
    """``theta_bar`` (H,) radians: the rest angle of every hinge for the programmed second fundamental form
    ``bbar`` (m, 2, 2) per triangle (reference coordinates, 1 / length) and the programmed lengths ``rest1``
    (m, 3); see the module docstring."""
    from morphsim.sim.terms.hinge import angle

    X = np.asarray(X, dtype=np.float64)[:, :2]
    hinges = np.asarray(hinges, dtype=np.int64)
    if not len(hinges):
        return np.zeros(0)
    u = unfolded_hinges(T, hinges, hinge_tris, rest1)
    B = np.zeros((len(hinges), 2, 2))
    for side, (a, b, c) in enumerate(((0, 1, 2), (1, 0, 3))):
        t = hinge_tris[:, side]
        Xm = np.stack([X[hinges[:, b]] - X[hinges[:, a]], X[hinges[:, c]] - X[hinges[:, a]]], axis=-1)
        Um = np.stack([u[:, b] - u[:, a], u[:, c] - u[:, a]], axis=-1)
        Phi_inv = Xm @ np.linalg.inv(Um)                      # unfolded -> reference
        B += 0.5 * np.swapaxes(Phi_inv, 1, 2) @ np.asarray(bbar)[t] @ Phi_inv
    d = u - 0.5 * (u[:, 0:1] + u[:, 1:2])
    z = 0.5 * np.einsum("hji,hik,hjk->hj", d, B, d)
    P = np.concatenate([u, z[:, :, None]], axis=-1).reshape(-1, 3)
    return angle(P, np.arange(4 * len(hinges)).reshape(-1, 4))
