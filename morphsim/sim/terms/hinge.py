"""Hinge bending on interior edges: ``E_e = w_e(s) (theta_e - thetabar_e(s))^2``, the rest angle
``thetabar_e(s) = s model.hinge_theta1[e]`` (``model.hinge_rest_angles``: 0 for a flat sheet; a programmed
curvature, :mod:`morphsim.sim.rest_angles`).

Hinge ``(v0, v1, v2, v3)``: edge ``v0 -> v1``, wings ``v2`` (triangle ``(v0, v1, v2)``) and ``v3``
(triangle ``(v1, v0, v3)``).  With ``e = x1 - x0``, ``N1 = e x (x2 - x0)``, ``N2 = (x0 - x1) x (x3 - x1)``:
``theta = atan2((N1 x N2) . e / |e|, N1 . N2)`` (sign convention: ``morphsim/sim/reference.py``).

Gradient (Bridson et al. 2003; Tamstorf & Grinspun 2013), ``a_j = (x_j - x0) . e / |e|^2``::

    g2 = -|e| N1 / |N1|^2,   g3 = -|e| N2 / |N2|^2,
    g0 = -(1 - a2) g2 - (1 - a3) g3,   g1 = -a2 g2 - a3 g3.

Hessian of theta: the Jacobian of those four vectors, term by term (``dN1``, ``dN2`` are cross-product
matrices of the edge vectors; ``d(N / |N|^2) = (I - 2 n n^T) dN / |N|^2``; ``d|e| = e/|e| . de``;
``d a_j`` from the quotient rule), symmetrised.  Energy gradient ``2 w (theta - thetabar) grad theta``,
Hessian ``2 w (grad theta grad theta^T + (theta - thetabar) Hess theta)``; ``project=True`` clamps each
12 x 12 element's negative eigenvalues to zero.

Stiffness bound: ``2 w |grad theta|^2`` with ``|grad theta|`` from the rest heights of the wings
(``stiffness_rows``); it holds while the wings keep heights of the order of their rest heights.
"""
import numpy as np

from morphsim.sim.terms._util import dot, project_psd, skew

NAME = "hinge"
ROLE = "bend"

__all__ = ["applies", "elements", "angle", "angle_gradient", "angle_hessian", "energy", "gradient",
           "hessian", "stiffness_rows"]


def applies(model) -> bool:
    return len(model.hinges) > 0


def elements(model):
    return model.hinges


def _corners(x, hinges):
    x = np.asarray(x, dtype=np.float64)
    return tuple(x[hinges[:, j]] for j in range(4))


def angle(x, hinges):
    """Signed dihedral angle per hinge (H,), in (-pi, pi]."""
    x0, x1, x2, x3 = _corners(x, hinges)
    e = x1 - x0
    N1 = np.cross(e, x2 - x0)
    N2 = np.cross(x0 - x1, x3 - x1)
    ehat = e / np.linalg.norm(e, axis=-1, keepdims=True)
    return np.arctan2(dot(np.cross(N1, N2), ehat), dot(N1, N2))


def _geometry(x, hinges):
    x0, x1, x2, x3 = _corners(x, hinges)
    e = x1 - x0
    le2 = dot(e, e)
    le = np.sqrt(le2)
    a, b, c = x2 - x0, x3 - x1, x3 - x0
    N1 = np.cross(e, a)
    N2 = np.cross(x0 - x1, b)
    theta = np.arctan2(dot(np.cross(N1, N2), e / le[:, None]), dot(N1, N2))
    n1sq, n2sq = dot(N1, N1), dot(N2, N2)
    g2 = -(le / n1sq)[:, None] * N1
    g3 = -(le / n2sq)[:, None] * N2
    a2 = dot(a, e) / le2
    a3 = dot(c, e) / le2
    return dict(e=e, le=le, le2=le2, a=a, b=b, c=c, N1=N1, N2=N2, n1sq=n1sq, n2sq=n2sq, g2=g2, g3=g3,
                a2=a2, a3=a3, theta=theta)


def _grad_from(G):
    a2, a3 = G["a2"][:, None], G["a3"][:, None]
    g2, g3 = G["g2"], G["g3"]
    g0 = -(1.0 - a2) * g2 - (1.0 - a3) * g3
    g1 = -a2 * g2 - a3 * g3
    return np.stack([g0, g1, g2, g3], axis=1)


def angle_gradient(x, hinges):
    """``(theta (H,), dtheta/dx (H, 4, 3))`` in the corner order of ``hinges``."""
    G = _geometry(x, hinges)
    return G["theta"], _grad_from(G)


def angle_hessian(x, hinges):
    """``(theta (H,), dtheta/dx (H, 4, 3), d2theta/dx2 (H, 12, 12))``."""
    G = _geometry(x, hinges)
    Hn = len(hinges)
    e, le, le2, a, b, c = G["e"], G["le"], G["le2"], G["a"], G["b"], G["c"]
    a2, a3, g2, g3 = G["a2"], G["a3"], G["g2"], G["g3"]
    Se, Sa, Sb = skew(e), skew(a), skew(b)
    Z = np.zeros((Hn, 3, 3))
    # Jacobians (H, 3, 4, 3): d(vector)/d(x_corner, j)
    dN1 = np.stack([Sa - Se, -Sa, Se, Z], axis=2)
    dN2 = np.stack([-Sb, Sb + Se, Z, -Se], axis=2)
    ehat = e / le[:, None]
    zv = np.zeros((Hn, 3))
    dle = np.stack([-ehat, ehat, zv, zv], axis=1)                          # (H, 4, 3)
    I = np.eye(3)

    def d_unit_sq(N, nsq, dN):
        P = (I - 2.0 * N[:, :, None] * N[:, None, :] / nsq[:, None, None]) / nsq[:, None, None]
        return np.einsum("hij,hjck->hick", P, dN)

    du1 = d_unit_sq(G["N1"], G["n1sq"], dN1)
    du2 = d_unit_sq(G["N2"], G["n2sq"], dN2)
    u1 = G["N1"] / G["n1sq"][:, None]
    u2 = G["N2"] / G["n2sq"][:, None]
    dg2 = -u1[:, :, None, None] * dle[:, None] - le[:, None, None, None] * du1
    dg3 = -u2[:, :, None, None] * dle[:, None] - le[:, None, None, None] * du2
    inv = (1.0 / le2)[:, None]
    da2 = np.stack([(-e - a) * inv + 2 * (a2[:, None] * e) * inv, a * inv - 2 * (a2[:, None] * e) * inv,
                    e * inv, zv], axis=1)                                   # (H, 4, 3)
    da3 = np.stack([(-e - c) * inv + 2 * (a3[:, None] * e) * inv, c * inv - 2 * (a3[:, None] * e) * inv,
                    zv, e * inv], axis=1)
    outer = lambda v, d: v[:, :, None, None] * d[:, None]                  # noqa: E731
    A2 = a2[:, None, None, None]
    A3 = a3[:, None, None, None]
    dg0 = outer(g2, da2) - (1 - A2) * dg2 + outer(g3, da3) - (1 - A3) * dg3
    dg1 = -outer(g2, da2) - A2 * dg2 - outer(g3, da3) - A3 * dg3
    Hth = np.stack([dg0, dg1, dg2, dg3], axis=1).reshape(Hn, 12, 12)
    return G["theta"], _grad_from(G), 0.5 * (Hth + np.swapaxes(Hth, 1, 2))


def energy(model, x, s):
    return model.hinge_weights(s) * (angle(x, model.hinges) - model.hinge_rest_angles(s)) ** 2


def gradient(model, x, s):
    theta, g = angle_gradient(x, model.hinges)
    return (2.0 * model.hinge_weights(s) * (theta - model.hinge_rest_angles(s)))[:, None, None] * g


def hessian(model, x, s, project=False, gauss_newton=False):
    """(k, 12, 12) element Hessians ``2 w (grad theta grad theta^T + (theta - thetabar) Hess theta)``; ``project``:
    each projected to positive semi-definite (its eigenvalues clamped); ``gauss_newton``: the first part only
    (positive semi-definite, rank one: the modified Newton steps of large meshes)."""
    theta, g, Hth = angle_hessian(x, model.hinges)
    w = model.hinge_weights(s)
    gv = g.reshape(len(theta), 12)
    dth = 0.0 if gauss_newton else (theta - model.hinge_rest_angles(s))[:, None, None]
    H = (2.0 * w)[:, None, None] * (gv[:, :, None] * gv[:, None, :] + dth * Hth)
    return project_psd(H) if project else H


def stiffness_rows(model, L, w):
    from morphsim.sim.model import triangle_areas_from_lengths
    n = model.n_vertices
    row = np.zeros(n)
    if not len(model.hinges):
        return row
    H = model.hinges
    A = triangle_areas_from_lengths(L)
    t0, t1 = model.hinge_tris[:, 0], model.hinge_tris[:, 1]
    elen = L[t0, model.hinge_k0]
    h2 = 2 * A[t0] / elen          # rest heights of the opposite vertices above the hinge edge
    h3 = 2 * A[t1] / elen
    g = 1.0 / h2 + 1.0 / h3        # |grad theta| scale (Gershgorin row of 2 w grad grad^T)
    for j, wt in ((0, 4 * w * g * g), (1, 4 * w * g * g), (2, 4 * w * g / h2), (3, 4 * w * g / h3)):
        row += np.bincount(H[:, j], weights=wt, minlength=n)
    return row
