"""Target surfaces for the inverse design of arbitrary shapes (issue 20): a triangulated surface of disc
topology, given as points and triangles (read from a mesh file by :mod:`morphsim.design.surface`) or as a
height field ``z = f(x, y)`` over a flat domain meshed by :func:`morphsim.geometry.mesh.conforming_mesh`.

A :class:`SurfaceTarget` holds ``V`` (n, 3) and ``F`` (m, 3) (int64, consistently oriented, one boundary
loop, Euler characteristic 1), its ``boundary`` loop (vertex indices in order) and a ``text`` naming it.
Lengths are the user's (scaled and placed by :meth:`SurfaceTarget.placed`).  Errors are
:class:`~morphsim.base.errors.DesignError` naming the key (``path = value: what is wrong; allowed``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from morphsim.base.errors import DesignError
from morphsim.geometry.mesh import edge_loop

__all__ = ["SurfaceTarget", "from_triangles", "height_target", "triangle_frames", "vertex_normals"]


@dataclass(eq=False)
class SurfaceTarget:
    """A disc-topology triangulated target surface (see the module docstring)."""

    V: np.ndarray
    F: np.ndarray
    boundary: np.ndarray
    text: str

    @property
    def diameter(self) -> float:
        """The largest distance between two boundary vertices (an upper bound of the target's extent on
        a disc; the length every distance is reported against)."""
        from scipy.spatial.distance import pdist

        b = self.V[self.boundary]
        if len(b) > 2000:
            b = b[:: int(np.ceil(len(b) / 2000))]
        return float(max(pdist(b).max(), pdist(self.V[:: max(1, len(self.V) // 2000)]).max()))

    @property
    def areas(self) -> np.ndarray:
        """(m,) triangle areas."""
        e1 = self.V[self.F[:, 1]] - self.V[self.F[:, 0]]
        e2 = self.V[self.F[:, 2]] - self.V[self.F[:, 0]]
        return 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)

    def placed(self, scale: float = 1.0, offset=(0.0, 0.0, 0.0)) -> "SurfaceTarget":
        """The target scaled by ``scale`` about the origin, then moved by ``offset``."""
        return SurfaceTarget(V=self.V * float(scale) + np.asarray(offset, float), F=self.F,
                             boundary=self.boundary, text=self.text)


def _boundary_loop(F: np.ndarray, n: int, path: str) -> np.ndarray:
    a = F.reshape(-1)
    b = np.roll(F, -1, axis=1).reshape(-1)
    directed = a * n + b
    if len(np.unique(directed)) != len(directed):
        raise DesignError(f"{path}: the triangles are not consistently oriented (an edge is traversed twice in the "
                          "same direction); allowed: an orientable surface with consistently oriented triangles")
    bnd = ~np.isin(b * n + a, directed)
    if not np.any(bnd):
        raise DesignError(f"{path}: a closed surface (no boundary); allowed: a disc-topology surface (cut it open)")
    loop, pinch = edge_loop(np.stack([a[bnd], b[bnd]], 1))
    if pinch is not None:
        raise DesignError(f"{path}: the boundary touches itself at vertex {pinch}; allowed: a disc-topology "
                          "surface with one simple boundary loop")
    if len(loop) != int(np.sum(bnd)):
        raise DesignError(f"{path}: the surface has several boundary loops ({len(loop)} of {int(np.sum(bnd))} "
                          "boundary edges in the first); allowed: a disc-topology surface (one boundary, no holes)")
    return loop


def _orient(F: np.ndarray) -> np.ndarray:
    """Flip triangles so that every shared edge is traversed in opposite directions (breadth first from
    triangle 0); returns the oriented triangles (a non-orientable surface keeps a conflict, found later)."""
    from collections import deque

    F = F.copy()
    m = len(F)
    edge_tris: dict = {}
    for t in range(m):
        for k in range(3):
            u, v = int(F[t, k]), int(F[t, (k + 1) % 3])
            edge_tris.setdefault((min(u, v), max(u, v)), []).append(t)
    seen = np.zeros(m, bool)
    for root in range(m):
        if seen[root]:
            continue
        seen[root] = True
        q = deque([root])
        while q:
            t = q.popleft()
            for k in range(3):
                u, v = int(F[t, k]), int(F[t, (k + 1) % 3])
                for s in edge_tris[(min(u, v), max(u, v))]:
                    if s == t or seen[s]:
                        continue
                    ks = [int(F[s, j]) for j in range(3)]
                    same = any(ks[j] == u and ks[(j + 1) % 3] == v for j in range(3))
                    if same:
                        F[s] = F[s][[0, 2, 1]]
                    seen[s] = True
                    q.append(s)
    return F


def from_triangles(points, triangles, path: str = "target.mesh", text: Optional[str] = None,
                   merge_tol: float = 1e-9) -> SurfaceTarget:
    """A :class:`SurfaceTarget` from points (n, 2 or 3) and triangles (m, 3): duplicate points (STL files
    repeat them per facet) merged within ``merge_tol`` x the size, unused points dropped, triangles oriented
    consistently with the upward (+z mean) normal; DesignError naming ``path`` unless the result is a
    connected disc (one boundary loop, V - E + F = 1) with no degenerate triangle."""
    P = np.asarray(points, dtype=np.float64)
    T = np.asarray(triangles, dtype=np.int64)
    if P.ndim != 2 or P.shape[1] not in (2, 3) or not np.all(np.isfinite(P)):
        raise DesignError(f"{path}: expected finite (x, y, z) points")
    if P.shape[1] == 2:
        P = np.hstack([P, np.zeros((len(P), 1))])
    if T.ndim != 2 or T.shape[1] != 3 or len(T) == 0:
        raise DesignError(f"{path}: holds no triangles; allowed: a triangulated surface")
    size = float(np.max(np.ptp(P, axis=0)))
    key = np.round(P / (merge_tol * max(size, 1e-300))).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    T = inv.reshape(-1)[T]
    used, T = np.unique(T, return_inverse=True)
    T = T.reshape(-1, 3)
    P = P[first[used]]
    e1, e2 = P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]
    area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    bad = area <= 1e-12 * size * size
    if np.any(bad):
        raise DesignError(f"{path}: {int(bad.sum())} degenerate triangles (zero area, e.g. cell {int(np.argmax(bad))}); "
                          "allowed: a surface mesh without degenerate triangles")
    T = _orient(T)
    n = len(P)
    edges = np.unique(np.sort(np.stack([T.reshape(-1), np.roll(T, -1, axis=1).reshape(-1)], 1), axis=1), axis=0)
    cnt = np.unique(np.sort(np.stack([T.reshape(-1), np.roll(T, -1, axis=1).reshape(-1)], 1), axis=1), axis=0,
                    return_counts=True)[1]
    if np.any(cnt > 2):
        raise DesignError(f"{path}: an edge is shared by more than two triangles (not a surface)")
    chi = n - len(edges) + len(T)
    loop = _boundary_loop(T, n, path)
    if chi != 1:
        raise DesignError(f"{path}: Euler characteristic V - E + F = {chi}; allowed: 1 (a disc: connected, one "
                          "boundary, no handles)")
    nz = np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]])[:, 2].sum()
    if nz < 0:                                   # the upward side first: normals with +z on average
        T = T[:, [0, 2, 1]]
        loop = loop[::-1]
    return SurfaceTarget(V=P, F=T, boundary=loop, text=text or path)


def height_target(f: Callable[[np.ndarray, np.ndarray], np.ndarray], domain, edge: float, text: str,
                  path: str = "target.height") -> SurfaceTarget:
    """The height field ``z = f(x, y)`` over a flat ``domain`` (:mod:`morphsim.geometry.domain`), meshed
    at ``edge``; DesignError naming ``path`` where ``f`` is not finite."""
    from morphsim.geometry.mesh import conforming_mesh

    mesh = conforming_mesh(domain, edge)
    x, y = mesh.V[:, 0], mesh.V[:, 1]
    z = np.broadcast_to(np.asarray(f(x, y), dtype=np.float64), x.shape)
    if not np.all(np.isfinite(z)):
        i = int(np.argmax(~np.isfinite(z)))
        raise DesignError(f"{path} = {text!r}: not finite at (x, y) = ({x[i]:.4g}, {y[i]:.4g}); allowed: a height "
                          "finite on the whole domain")
    return from_triangles(np.stack([x, y, z], 1), mesh.T, path, text=f"z = {text}")


def triangle_frames(V: np.ndarray, F: np.ndarray):
    """Per triangle an orthonormal tangent frame and the edge matrix in it: ``(E (m, 2, 2), B (m, 3, 2))``
    with ``B[:, :, 0]`` along edge ``V1 - V0``, ``B[:, :, 1]`` in the plane (normal ``n = e1 x e2`` /
    |..|, ``B1 = n x B0``), and ``E = B^T [V1 - V0, V2 - V0]`` (columns: the two edges in the frame;
    ``det E = 2 area > 0``)."""
    e1 = V[F[:, 1]] - V[F[:, 0]]
    e2 = V[F[:, 2]] - V[F[:, 0]]
    n = np.cross(e1, e2)
    n /= np.linalg.norm(n, axis=1)[:, None]
    b0 = e1 / np.linalg.norm(e1, axis=1)[:, None]
    b1 = np.cross(n, b0)
    B = np.stack([b0, b1], -1)
    E = np.einsum("mki,mkj->mij", B, np.stack([e1, e2], -1))
    return E, B


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(n, 3) area-weighted unit vertex normals."""
    nt = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    out = np.zeros_like(V)
    for k in range(3):
        np.add.at(out, F[:, k], nt)
    return out / np.maximum(np.linalg.norm(out, axis=1), 1e-300)[:, None]
