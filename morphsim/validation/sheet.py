"""What the comparisons of a simulated sheet share: its vertices outside the blunted zones, vertex regions,
the junctions of interfaces, and the thresholds that define them."""
from __future__ import annotations
from typing import List
import numpy as np


#: blunted zones: this many thicknesses around centres and interfaces (the strain mask's factor)
BLUNT_FACTOR = 10.0


#: a predicted crease curvature whose rms over the used bins is below this (rad / length) counts as zero:
#: the error is then an absolute rms, not relative
ZERO_GC = 0.05


# ----------------------------------------------------------------------------------------------
# vertices, regions, junctions
# ----------------------------------------------------------------------------------------------
def outside_vertices(asm, tri_mask=None) -> np.ndarray:
    """``(n,)`` bool: vertices of the triangles in ``tri_mask`` (default: outside the blunted zones,
    :meth:`Assembly.outside_blunted`)."""
    m = asm.outside_blunted() if tri_mask is None else np.asarray(tri_mask, bool)
    v = np.zeros(asm.model.n_vertices, bool)
    v[np.unique(asm.model.T[m])] = True
    return v


def vertex_regions(asm) -> np.ndarray:
    """``(n,)`` region index of each vertex (that of one triangle containing it; either side on an
    interface)."""
    reg = np.full(asm.model.n_vertices, -1, np.int64)
    for k in range(3):
        reg[asm.model.T[:, k]] = asm.mesh.region
    return reg


def junctions(asm, tol: float = 1e-6) -> List[np.ndarray]:
    """Points inside the domain where two or more open interfaces end together (e.g. the common point of
    the rays of a multi-region pattern): they carry their own concentrated curvature, like a tip."""
    ends = [(i, np.asarray(itf.points[k], float)) for i, itf in enumerate(asm.interfaces)
            if not getattr(itf, "closed", False) for k in (0, -1)]
    out = []
    for a in range(len(ends)):
        for b in range(a + 1, len(ends)):
            if ends[a][0] != ends[b][0] and np.linalg.norm(ends[a][1] - ends[b][1]) < tol:
                p = ends[a][1]
                if not any(np.linalg.norm(p - q) < tol for q in out) and asm.domain.level(p[None])[0] > tol:
                    out.append(p)
    return out
