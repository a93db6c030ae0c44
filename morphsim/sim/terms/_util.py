"""Small vectorised helpers shared by the term modules."""
import numpy as np


def dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def skew(a):
    """(..., 3) -> (..., 3, 3) with ``skew(a) @ b == cross(a, b)``."""
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


def project_psd(H):
    """Each symmetric matrix of ``H`` (k, d, d) with its negative eigenvalues set to zero."""
    H = 0.5 * (H + np.swapaxes(H, -1, -2))
    lam, Q = np.linalg.eigh(H)
    if np.all(lam >= 0.0):
        return H
    return np.einsum("kij,kj,klj->kil", Q, np.maximum(lam, 0.0), Q)


def gershgorin_rows(n, elements, Hs):
    """Row sums of ``|K|`` per vertex for element Hessians ``Hs`` (k, 3c, 3c) on ``elements`` (k, c): an
    upper bound of each vertex's largest stiffness (the max over its three rows, block by block)."""
    k, c = elements.shape
    A = np.abs(Hs).reshape(k, c, 3, c, 3).sum(axis=(3, 4)).max(axis=2)     # (k, c): max row sum per corner
    return np.bincount(elements.reshape(-1), weights=A.reshape(-1), minlength=n)
