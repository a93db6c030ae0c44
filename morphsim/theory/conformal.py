"""Conformal flattening of a disc-topology target surface and the gel swelling that makes it (issue 20).

Conventions (derived in ``docs/design_surface.md``, tested in ``tests/test_design_surface.py``):

* The flat sheet has reference coordinates ``X`` (n, 2); the target ``Y`` (n, 3) shares its triangles.  The
  map flat -> target has, per triangle, the Jacobian ``J = E D^-1`` (``E``: the target edges in the
  triangle's tangent frame, ``D``: the flat edges), and the target's metric pulled back onto the flat
  sheet is ``a = J^T J`` (dimensionless).  A gel programmes ``a = s^2 I``: the swelling ``s`` is the
  in-plane linear stretch.  A map is conformal when ``a = s^2 I``; then ``s^2 = det(a)^(1/2)`` = the
  area ratio target / flat.
* **Cotan Laplacian** ``L`` (n, n), positive semi-definite: ``L_ij = -(cot alpha_ij + cot beta_ij) / 2``
  (the angles opposite edge ij), ``L_ii = -sum_j L_ij``; ``(L f)_i = int grad f . grad phi_i``.
* **Minimal-distortion flattening** (:func:`flatten`, method ``"dirichlet"``, the default): the flat
  metric is ``e^(2u) g`` (``g`` the target's, ``u = -ln s``), flat iff ``Delta_g u = K``.  The weak form with
  the integrated curvature ``Omega_i = 2 pi - sum of the angles at interior vertex i`` is ``L_II u_I =
  -Omega_I`` with ``u = 0`` on the boundary: among all ``u`` with ``Delta_g u = K`` that is the one of least
  ``int |grad u|^2`` (up to a constant), unique and as symmetric as the target.  The boundary then keeps its
  lengths and turns by ``k~_i = k_i + (L u)_i`` (``k_i = pi - sum of the angles at boundary vertex i``; the
  discrete ``k~ ds~ = (k + du/dn) ds``, and ``sum k~ = 2 pi`` exactly by discrete Gauss-Bonnet); the
  boundary polygon is closed with the least change of its lengths and the interior is the harmonic
  (cotan) extension of its two coordinates (harmonic functions are conformally invariant, so the exact
  conformal map's coordinates are harmonic on the target).  This is boundary-first flattening
  (Sawhney & Crane 2017) with both coordinates extended harmonically.
* **LSCM** (method ``"lscm"``, free boundary): minimise ``sum_t A_t |grad v - R90 grad u|^2`` (the
  Cauchy-Riemann residual of ``u + i v``) with two boundary vertices pinned; its result depends on the pins
  (a discrete choice among conformal maps), so it is offered for comparison.

Lengths in the target's unit; angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["SPDFactor", "cotan_laplacian", "corner_angles", "angle_defects", "flatten", "Flattening",
           "pullback_metric", "conformal_factor", "lscm", "dirichlet_flattening", "scale_to_range"]


class SPDFactor:
    """Sparse Cholesky factor of a symmetric positive definite SciPy matrix (CHOLMOD through ``cvxopt``, the
    factorisation :class:`morphsim.solvers.newton.Factor` uses); :meth:`solve` takes (n,) or (n, k)."""

    def __init__(self, A):
        import scipy.sparse as sp
        from cvxopt import cholmod, spmatrix

        A = sp.tril(sp.csc_matrix(A)).tocoo()
        self.n = A.shape[0]
        M = spmatrix(A.data.tolist(), A.row.tolist(), A.col.tolist(), A.shape)
        opts = dict(cholmod.options)
        cholmod.options["print"] = 0
        try:
            self._F = cholmod.symbolic(M, uplo="L")
            cholmod.numeric(M, self._F)
        except ArithmeticError as exc:
            raise ValueError(f"the matrix is not positive definite ({exc})") from None
        finally:
            cholmod.options.update(opts)

    def solve(self, b: np.ndarray) -> np.ndarray:
        from cvxopt import cholmod, matrix

        b = np.asarray(b, dtype=np.float64)
        B = matrix(b.reshape(self.n, -1).copy())
        cholmod.solve(self._F, B)
        return np.array(B, dtype=np.float64).reshape(b.shape)


def corner_angles(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m, 3) the interior angle of each triangle at each of its corners (radians)."""
    out = np.empty(F.shape)
    for k in range(3):
        a = V[F[:, (k + 1) % 3]] - V[F[:, k]]
        b = V[F[:, (k + 2) % 3]] - V[F[:, k]]
        cr = np.linalg.norm(np.cross(a, b), axis=1) if V.shape[1] == 3 else np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        out[:, k] = np.arctan2(cr, np.sum(a * b, 1))
    return out


def cotan_laplacian(V: np.ndarray, F: np.ndarray):
    """The cotan Laplacian (module docstring), a SciPy CSR matrix (n, n)."""
    import scipy.sparse as sp

    n = len(V)
    ang = corner_angles(V, F)
    rows, cols, vals = [], [], []
    for k in range(3):                       # edge (k+1, k+2) is opposite corner k
        i, j = F[:, (k + 1) % 3], F[:, (k + 2) % 3]
        w = 0.5 / np.tan(ang[:, k])
        rows += [i, j, i, j]
        cols += [j, i, i, j]
        vals += [-w, -w, w, w]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def angle_defects(V: np.ndarray, F: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """(n,) ``2 pi - sum of corner angles`` at interior vertices (integrated Gaussian curvature) and
    ``pi - sum`` at boundary vertices (the boundary's turning angle, integrated geodesic curvature)."""
    s = np.bincount(F.reshape(-1), weights=corner_angles(V, F).reshape(-1), minlength=len(V))
    out = 2 * np.pi - s
    out[boundary] = np.pi - s[boundary]
    return out


def pullback_metric(X: np.ndarray, Y: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m, 2, 2) the target ``Y``'s metric pulled back onto the flat sheet ``X``: ``a = J^T J``, ``J = E D^-1``
    (module docstring); equal to ``D^-T (E^T E) D^-1`` with ``E^T E`` the target edges' Gram matrix."""
    e = np.stack([Y[F[:, 1]] - Y[F[:, 0]], Y[F[:, 2]] - Y[F[:, 0]]], -1)          # (m, 3, 2)
    D = np.stack([X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]], -1)          # (m, 2, 2)
    Di = np.linalg.inv(D)
    G = np.einsum("mki,mkj->mij", e, e)
    return np.einsum("mki,mkl,mlj->mij", Di, G, Di)


def conformal_factor(a: np.ndarray):
    """``(s (m,), error (m,))`` of pulled-back metrics ``a`` (m, 2, 2): ``s = det(a)^(1/4)`` and the relative
    metric error of the isotropic fit, ``|a - s^2 I|_F / s^2`` (0 for a conformal triangle)."""
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] ** 2
    s2 = np.sqrt(det)
    err = np.linalg.norm((a - s2[:, None, None] * np.eye(2)).reshape(len(a), -1), axis=1) / s2
    return np.sqrt(s2), err


@dataclass(eq=False)
class Flattening:
    """A flat sheet ``X`` (n, 2) for a target (``F`` shared), its per-triangle swelling ``s`` (m,) and metric
    error (m,) (:func:`conformal_factor` of :func:`pullback_metric`), the method and the log conformal factor
    ``u`` per vertex (method ``dirichlet``; None for LSCM)."""

    X: np.ndarray
    s: np.ndarray
    error: np.ndarray
    method: str
    u: Optional[np.ndarray] = None


def dirichlet_flattening(V, F, boundary):
    """``(X (n, 2), u (n,))``: the minimal-distortion flattening of the module docstring."""
    n = len(V)
    L = cotan_laplacian(V, F).tocsr()
    om = angle_defects(V, F, boundary)
    inner = np.setdiff1d(np.arange(n), boundary)
    u = np.zeros(n)
    LII = L[inner][:, inner]
    fac = SPDFactor(LII)
    u[inner] = fac.solve(-om[inner])
    k = om[boundary] + (L @ u)[boundary]                 # turning angles of the flat boundary, sum 2 pi
    b, b1 = boundary, np.roll(boundary, -1)
    ell = np.linalg.norm(V[b1] - V[b], axis=1) * np.exp(0.5 * (u[b] + u[b1]))
    phi = np.concatenate([[0.0], np.cumsum(k[1:])])      # tangent angle of edge j (v_j -> v_j+1)
    Th = np.stack([np.cos(phi), np.sin(phi)])            # (2, B)
    N = np.diag(ell)                                     # least change of sum (l - l~)^2 / l~ closing the polygon
    ell = ell - N @ Th.T @ np.linalg.solve(Th @ N @ Th.T, Th @ ell)
    XB = np.concatenate([[[0.0, 0.0]], np.cumsum((ell * Th).T, axis=0)[:-1]])
    X = np.zeros((n, 2))
    X[b] = XB
    X[inner] = fac.solve(-(L[inner][:, b] @ XB))
    return X, u


def lscm(V, F, boundary, pins=None):
    """(n, 2) the least-squares conformal map (module docstring), ``pins`` two vertex indices (default:
    the two boundary vertices farthest apart) at ``(0, 0)`` and ``(|Y_p1 - Y_p0|, 0)``."""
    import scipy.sparse as sp

    from morphsim.theory.surface_targets import triangle_frames

    n, m = len(V), len(F)
    if pins is None:
        from scipy.spatial.distance import cdist

        B = V[boundary]
        d = cdist(B, B)
        i, j = np.unravel_index(np.argmax(d), d.shape)
        pins = (int(boundary[i]), int(boundary[j]))
    E, _ = triangle_frames(V, F)
    p = np.stack([np.zeros((m, 2)), E[:, :, 0], E[:, :, 1]], 1)         # (m, 3, 2) local corners
    A = 0.5 * (E[:, 0, 0] * E[:, 1, 1] - E[:, 0, 1] * E[:, 1, 0])
    rows, cols, vals = [], [], []
    for j in range(3):
        d = p[:, (j + 2) % 3] - p[:, (j + 1) % 3]
        g = np.stack([-d[:, 1], d[:, 0]], -1) / (2 * A)[:, None]          # grad phi_j = R90 (p_j+2 - p_j+1) / 2A
        rg = np.stack([-g[:, 1], g[:, 0]], -1)                           # R90 grad phi_j
        w = np.sqrt(A)
        for c in range(2):                                               # residual sqrt(A) (grad v - R90 grad u)
            r = 2 * np.arange(m) + c
            rows += [r, r]
            cols += [F[:, j] + n, F[:, j]]
            vals += [w * g[:, c], -w * rg[:, c]]
    M = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * m, 2 * n))
    fixed = np.array([pins[0], pins[1], pins[0] + n, pins[1] + n])
    xf = np.array([0.0, np.linalg.norm(V[pins[1]] - V[pins[0]]), 0.0, 0.0])
    free = np.setdiff1d(np.arange(2 * n), fixed)
    Mf, Mp = M[:, free], M[:, fixed]
    z = np.zeros(2 * n)
    z[fixed] = xf
    z[free] = SPDFactor((Mf.T @ Mf).tocsc()).solve(-(Mf.T @ (Mp @ xf)))
    return np.stack([z[:n], z[n:]], 1)


def flatten(target, method: str = "dirichlet") -> Flattening:
    """The conformal flattening of a :class:`~morphsim.theory.surface_targets.SurfaceTarget` (module
    docstring), centred on the origin, with its swelling and metric error per triangle."""
    V, F, b = target.V, target.F, target.boundary
    if method == "dirichlet":
        X, u = dirichlet_flattening(V, F, b)
    elif method == "lscm":
        X, u = lscm(V, F, b), None
    else:
        raise ValueError(f"method = {method!r}: allowed dirichlet, lscm")
    D = np.stack([X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]], -1)
    if np.median(np.linalg.det(D)) < 0:                  # an orientation-reversing result: mirror it
        X[:, 1] *= -1
    w = np.abs(np.linalg.det(np.stack([X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]]], -1)))
    X = X - (w[:, None] * X[F].mean(axis=1)).sum(0) / w.sum()
    s, err = conformal_factor(pullback_metric(X, V, F))
    return Flattening(X=X, s=s, error=err, method=method, u=u)


def scale_to_range(fl: Flattening, areas_flat: np.ndarray, lo: Optional[float] = None, hi: Optional[float] = None):
    """``(c, note)``: the factor multiplying the swelling (and dividing the flat coordinates) -- the conformal
    factor is fixed up to scale.  Without a range: ``c`` makes the area-weighted mean of ``ln s`` zero
    (``s = 1`` on average).  With ``[lo, hi]``: ``c`` centres ``s`` in the range in the logarithm (``c^2
    s_min s_max = lo hi``), which fits it inside when ``s_max / s_min <= hi / lo``."""
    s = fl.s
    if lo is None or hi is None:
        return float(np.exp(-np.sum(areas_flat * np.log(s)) / np.sum(areas_flat))), "mean of ln s = 0"
    return float(np.sqrt(lo * hi / (s.min() * s.max()))), f"centred in [{lo:g}, {hi:g}] (log)"
