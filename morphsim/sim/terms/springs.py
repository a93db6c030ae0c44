"""Springs on each triangle's edges (``model.stretch == "springs"``).

``E_t = sum_k spring_c[t] / 2 (l_tk / L_tk(s) - 1)^2``: edge ``k`` of triangle ``t`` joins corner ``k``
to corner ``k + 1``, ``l`` is its current length, ``L(s)`` its rest length (``Model.rest_lengths``).

Per edge, with ``u = e / l`` the unit edge vector (``e = x_{k+1} - x_k``):

* gradient with respect to the edge's end: ``dE/dl u``, ``dE/dl = c (l / L - 1) / L``;
* Hessian of the edge vector: ``K = c / L^2 u u^T + c (l / L - 1) / (L l) (I - u u^T)``, placed as
  ``[[K, -K], [-K, K]]`` on the edge's two corners.  The transverse coefficient is negative under
  compression (``l < L``); ``project=True`` clamps it to zero, which makes each edge block positive
  semi-definite (its eigenvalues are ``2 c / L^2`` and twice the transverse coefficient).
* Stiffness bound: ``c (l / L - 1) / (L l) < c / L^2`` for every ``l``, so the axial stiffness
  ``c / L^2`` bounds each edge at every state; the Gershgorin row of a vertex is twice the sum over its
  edges.
"""
import numpy as np

NAME = "springs"
ROLE = "stretch"

__all__ = ["applies", "elements", "energy", "gradient", "hessian", "stiffness_rows"]


def applies(model) -> bool:
    return model.stretch == "springs"


def elements(model):
    return model.T


def _edges(model, x):
    T = model.T
    return x[np.roll(T, -1, axis=1)] - x[T]            # (m, 3, 3): edge k = x[T[k+1]] - x[T[k]]


def energy(model, x, s):
    L = model.rest_lengths(s)
    l = np.linalg.norm(_edges(model, x), axis=-1)
    return 0.5 * model.spring_c * np.sum((l / L - 1.0) ** 2, axis=1)


def gradient(model, x, s):
    L = model.rest_lengths(s)
    e = _edges(model, x)
    l = np.linalg.norm(e, axis=-1)
    fe = (model.spring_c[:, None] * (l / L - 1.0) / (L * l))[..., None] * e    # d E / d (end of edge k)
    # corner k is the start of edge k and the end of edge k - 1
    return np.roll(fe, 1, axis=1) - fe


def hessian(model, x, s, project=False):
    L = model.rest_lengths(s)
    e = _edges(model, x)
    l = np.linalg.norm(e, axis=-1)
    u = e / l[..., None]
    c = model.spring_c[:, None]
    axial = c / L ** 2
    trans = c * (l / L - 1.0) / (L * l)
    if project:
        trans = np.maximum(trans, 0.0)
    uu = u[..., :, None] * u[..., None, :]
    K = axial[..., None, None] * uu + trans[..., None, None] * (np.eye(3) - uu)     # (m, 3, 3, 3)
    H = np.zeros((len(model.T), 3, 3, 3, 3))          # (t, corner a, i, corner b, j)
    for k in range(3):
        a, b = k, (k + 1) % 3
        Kk = K[:, k]
        H[:, a, :, a, :] += Kk
        H[:, b, :, b, :] += Kk
        H[:, a, :, b, :] -= Kk
        H[:, b, :, a, :] -= Kk
    return H.reshape(len(model.T), 9, 9)


def stiffness_rows(model, L, w):
    k = model.spring_c[:, None] / L ** 2                    # axial stiffness of each triangle-edge spring
    T = model.T
    n = model.n_vertices
    row = np.bincount(T.reshape(-1), weights=(2 * k).reshape(-1), minlength=n)      # edge k starts at T[:, k]
    row += np.bincount(np.roll(T, -1, axis=1).reshape(-1), weights=(2 * k).reshape(-1), minlength=n)
    return row
