"""Rigid alignment of point sets (Kabsch), the one used by every comparison with a reference surface."""
from __future__ import annotations
import numpy as np


# ----------------------------------------------------------------------------------------------
# rigid alignment
# ----------------------------------------------------------------------------------------------
def rigid_align(P, Q, weights=None, allow_reflection=False):
    """Best rigid motion ``x -> R x + t`` taking points ``P`` onto ``Q`` (Kabsch), both ``(N, d)``.

    Minimises ``sum_i w_i |R P_i + t - Q_i|^2``.  ``R`` is a proper rotation (``det R = +1``) unless
    ``allow_reflection`` is True.  Returns ``(R (d, d), t (d,), rms)`` with ``rms`` the weighted root
    mean square residual distance (in the points' unit).
    """
    P = np.asarray(P, dtype=np.float64)
    Q = np.asarray(Q, dtype=np.float64)
    if P.ndim != 2 or P.shape != Q.shape or P.shape[1] not in (2, 3) or len(P) < 1:
        raise ValueError(f"P and Q: expected two (N, 3) (or (N, 2)) arrays of the same shape, got "
                         f"{np.shape(P)} and {np.shape(Q)}")
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(Q))):
        raise ValueError("P and Q: contain NaN or Inf; allowed: finite coordinates")
    if weights is None:
        w = np.ones(len(P))
    else:
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.shape != (len(P),) or np.any(~np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise ValueError(f"weights: expected {len(P)} finite weights >= 0 with a positive sum")
    W = w.sum()
    pc = (w[:, None] * P).sum(0) / W
    qc = (w[:, None] * Q).sum(0) / W
    H = ((P - pc) * w[:, None]).T @ (Q - qc)
    U, S, Vt = np.linalg.svd(H)
    d = np.ones(P.shape[1])
    if not allow_reflection and np.linalg.det(Vt.T @ U.T) < 0:
        d[-1] = -1.0
    R = Vt.T @ np.diag(d) @ U.T
    t = qc - R @ pc
    res = P @ R.T + t - Q
    rms = float(np.sqrt(np.sum(w * np.sum(res * res, axis=1)) / W))
    return R, t, rms
