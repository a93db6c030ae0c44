"""The discrete shell as plain arrays (no framework imports): masses, springs/triangles, hinges, stiffnesses.

Energy (the one definition every backend and ``morphsim/sim/reference.py`` implement), at actuation ``s`` in
[0, 1], for current positions ``x`` (n, 3):

* Rest lengths ``L(s) = (1 - s) rest0 + s rest1`` per triangle-edge, ``(m, 3)``.  Local edge ``k`` of
  triangle ``t`` joins ``T[t, k]`` to ``T[t, (k + 1) % 3]``.
* Stretching, ``stretch == "springs"``:
  ``E_s = sum_t sum_k spring_c[t] / 2 * (l_tk / L_tk(s) - 1)^2`` with ``l_tk`` the current edge length and
  ``spring_c = SPRING_C * mu * h * area_ref`` (``SPRING_C = 4`` matches the small-strain areal energy of
  the incompressible neo-Hookean membrane under an isotropic stretch: ``6 mu h eps^2`` per unit area).
* Stretching, ``stretch == "neo_hookean"`` (supplement section 2):
  ``E_s = sum_t mu h area_ref[t] / 2 * (tr(g abar^-1) + 1 / det(g abar^-1) - 3)`` where
  ``g = F^T F``, ``F = [x1 - x0, x2 - x0] @ Dinv[t]`` (3 x 2) and ``abar(s)`` is the metric of the
  triangle's rest lengths: ``(abar11, abar12, abar22) = len2metric[t] @ L(s)^2``.
* Bending, hinges on interior edges, rest angle ``s theta1_e`` (0 unless a programmed curvature is given,
  :mod:`morphsim.sim.rest_angles`): ``E_b = sum_e w_e(s) * (theta_e - s theta1_e)^2`` with ``w_e(s) = (1 - s) hinge_w0 + s hinge_w1`` and ``theta_e`` the
  signed dihedral angle (see ``hinge_angle`` in ``morphsim/sim/reference.py``).  ``hinge_w = HINGE_C * mu *
  h_A^3 * |e|^2 / (A_1 + A_2)`` with rest (actuated) edge length ``|e|``, rest areas ``A_i`` and the
  actuated thickness ``h_A = h * area_ref / area_rest`` (volume conserved; a gel's ``h_A = lambda h``,
  ``build_model(thickness_ratio=...)``), so that a cylinder of
  curvature kappa has the plate energy ``mu h^3 kappa^2 / 6`` per unit area (D = mu h^3 / 3 for an
  incompressible sheet) -- calibrated in ``tests/test_model.py``.

Hinge ``e = (v0, v1, v2, v3)``: the edge ``v0 -> v1``; ``v2`` is the third vertex of the triangle
``(v0, v1, v2)`` (anticlockwise in the reference plane) and ``v3`` of the triangle ``(v1, v0, v3)``.

Gather maps (per-corner buffers summed per vertex, no atomics): the triangle corner buffer has
``3 m`` entries (index ``3 t + k`` is vertex ``T[t, k]``), the hinge corner buffer ``4 H`` entries
(index ``4 e + j`` is vertex ``hinges[e, j]``).  ``tri_ptr``/``tri_idx`` and ``hinge_ptr``/``hinge_idx``
are CSR lists of those entries per vertex.

Units: lengths in the scene unit, shear modulus ``mu`` and density ``rho`` default to 1.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from morphsim.base.term_names import names_of_role

__all__ = ["Model", "build_model", "SPRING_C", "HINGE_C", "triangle_areas_from_lengths",
           "metric_from_lengths_map"]

SPRING_C = 4.0
HINGE_C = 0.1455          # calibrated: cylinder bending energy = plate energy (tests/test_model.py)


@dataclass
class Model:
    X: np.ndarray            # (n, 2) reference positions
    T: np.ndarray            # (m, 3) int32 triangles, anticlockwise in the reference plane
    rest0: np.ndarray        # (m, 3) reference edge lengths
    rest1: np.ndarray        # (m, 3) programmed (actuated) edge lengths
    area_ref: np.ndarray     # (m,) reference areas
    Dinv: np.ndarray         # (m, 2, 2) inverse of [X1 - X0, X2 - X0]
    len2metric: np.ndarray   # (m, 3, 3) squared lengths -> (a11, a12, a22)
    hinges: np.ndarray       # (H, 4) int32
    hinge_w0: np.ndarray     # (H,) bending weight at s = 0
    hinge_w1: np.ndarray     # (H,) bending weight at s = 1
    spring_c: np.ndarray     # (m,) spring coefficient per triangle
    hinge_tris: np.ndarray   # (H, 2) the triangles (v0, v1, v2) and (v1, v0, v3) of each hinge
    hinge_k0: np.ndarray     # (H,) local index of the hinge edge in its first triangle
    mass: np.ndarray         # (n,) lumped masses
    tri_ptr: np.ndarray      # (n + 1,) int32
    tri_idx: np.ndarray      # (3 m,) int32
    hinge_ptr: np.ndarray    # (n + 1,) int32
    hinge_idx: np.ndarray    # (4 H,) int32
    thickness: float         # the sheet's reference thickness (scales, blunted zones; per triangle: tri_thickness)
    mu: float = 1.0          # the sheet's shear modulus (per triangle: tri_mu)
    density: float = 1.0
    stretch: str = "springs"
    edges: Optional[np.ndarray] = None   # (E, 2) unique edges (for analysis/plots)
    #: (H,) rest angle of each hinge at s = 1 (radians; the programmed curvature, :mod:`.rest_angles`);
    #: None: flat (every rest angle 0)
    hinge_theta1: Optional[np.ndarray] = None
    #: (m,) reference thickness and shear modulus of each triangle where regions differ (a pattern's own
    #: ``material.thickness`` / ``material.mu``), or None: the sheet's ``thickness`` and ``mu`` everywhere
    tri_thickness: Optional[np.ndarray] = None
    tri_mu: Optional[np.ndarray] = None
    #: (n, 3) a constant external force per vertex (gravity, point forces; force units mu x length^2), or None
    f_ext: Optional[np.ndarray] = None
    #: (n, 3) 1.0 for a free degree of freedom, 0.0 for a constrained one (clamps), or None: all free
    free: Optional[np.ndarray] = None
    #: a uniform pressure (mu units) pushing the sheet along its normal n (anticlockwise triangles: +z in the
    #: reference plane); potential ``-pressure V``, V the enclosed volume (:meth:`pressure_energy`); 0: none
    pressure: float = 0.0

    #: a rigid table z = table_z below the sheet: penalty ``table_k / 3 max(0, table_z - z)^3`` per vertex
    #: (force ``table_k d^2`` upwards at penetration d); table_k 0: no table.  Two slides are this table (the
    #: lower slide) and an upper plane at ``slide_z(s)`` with ``slide_k / 3 max(0, z - slide_z(s))^3``
    table_z: float = 0.0
    table_k: float = 0.0
    #: the upper slide (its face, seen by the mid-surface) at ``(1 - s) slide_z0 + s slide_z1`` for s in [0, 1]
    #: (it moves down with the actuation to its gap); slide_k 0: no upper slide
    slide_z0: float = 0.0
    slide_z1: float = 0.0
    slide_k: float = 0.0
    #: the contact's stated maximum penetration (a length; 0: none stated): the finish stiffens the penalties
    #: until no vertex is deeper (:func:`morphsim.solvers.relax.contact_rounds`)
    contact_depth: float = 0.0

    def table_penetration(self, x: np.ndarray) -> np.ndarray:
        """(n,) each vertex's depth below the table, ``max(0, table_z - z)`` (zeros without a table)."""
        if not self.table_k:
            return np.zeros(len(self.X))
        return np.maximum(self.table_z - np.asarray(x)[:, 2], 0.0)

    def slide_z(self, s: float) -> float:
        """The upper slide's height at actuation ``s`` (held at its ends outside [0, 1])."""
        t = min(max(float(s), 0.0), 1.0)
        return (1.0 - t) * self.slide_z0 + t * self.slide_z1

    def slide_penetration(self, x: np.ndarray, s: float) -> np.ndarray:
        """(n,) each vertex's height above the upper slide, ``max(0, z - slide_z(s))`` (zeros without one)."""
        if not self.slide_k:
            return np.zeros(len(self.X))
        return np.maximum(np.asarray(x)[:, 2] - self.slide_z(s), 0.0)

    def contact_energy(self, x: np.ndarray, s: float) -> float:
        """The planes' penalty energy ``k/3 sum d^3`` (table and upper slide; 0 without contact)."""
        e = 0.0
        if self.table_k:
            e += self.table_k / 3.0 * float(np.sum(self.table_penetration(x) ** 3))
        if self.slide_k:
            e += self.slide_k / 3.0 * float(np.sum(self.slide_penetration(x, s) ** 3))
        return e

    def contact_force_z(self, x: np.ndarray, s: float) -> np.ndarray:
        """(n,) the planes' force on each vertex along z, ``table_k d_lo^2 - slide_k d_up^2``."""
        return (self.table_k * self.table_penetration(x) ** 2
                - self.slide_k * self.slide_penetration(x, s) ** 2)

    def contact_stiffness_z(self, x: np.ndarray, s: float) -> np.ndarray:
        """(n,) the penalty energy's second derivative in z per vertex, ``2 k d`` summed over the planes."""
        return 2.0 * (self.table_k * self.table_penetration(x) + self.slide_k * self.slide_penetration(x, s))

    def slide_forces(self, x: np.ndarray, s: float) -> tuple:
        """``(lower, upper)``: the vertical force of the lower plane (the table or lower slide; upwards,
        ``table_k sum d^2``) and of the upper slide (downwards, ``-slide_k sum d^2``) on the sheet."""
        return (self.table_k * float(np.sum(self.table_penetration(x) ** 2)),
                -self.slide_k * float(np.sum(self.slide_penetration(x, s) ** 2)))

    def deepest_penetration(self, x: np.ndarray, s: float) -> float:
        """The largest penetration of any vertex into either plane (0 without contact)."""
        return float(max(np.max(self.table_penetration(x)), np.max(self.slide_penetration(x, s))))

    @property
    def has_contact(self) -> bool:
        return bool(self.table_k) or bool(self.slide_k)

    def thickened(self, factor: float) -> "Model":
        """The same sheet with its elastic thickness ``factor`` times this one's (every triangle's): springs,
        membrane and mass scale with ``h``, the hinges with ``h^3``; the programmed metric and curvature, the
        loads, clamps and contact are this model's.  ``factor`` 1 returns this model.  Used by the multilevel
        start (:mod:`morphsim.pipeline.coarse`): a coarse mesh cannot bend on a scale below its edge, so its
        sheet is made as thick as a tenth of its edge."""
        f = float(factor)
        if f == 1.0:
            return self
        if not f > 0.0:
            raise ValueError(f"thickness factor = {factor!r}: must be > 0")
        return replace(self, thickness=self.thickness * f, spring_c=self.spring_c * f, mass=self.mass * f,
                       hinge_w0=self.hinge_w0 * f ** 3, hinge_w1=self.hinge_w1 * f ** 3,
                       tri_thickness=None if self.tri_thickness is None else self.tri_thickness * f)

    def membrane_modulus(self) -> np.ndarray:
        """(m,) ``mu h`` of each triangle (force / length): the membrane terms' coefficient per reference area."""
        h = self.thickness if self.tri_thickness is None else self.tri_thickness
        mu = self.mu if self.tri_mu is None else self.tri_mu
        return np.broadcast_to(np.asarray(mu * h, dtype=np.float64), (len(self.T),))

    def membrane_stiffness(self) -> np.ndarray:
        """(m,) ``k_t = mu h area_ref[t]`` (force x length): each triangle's membrane coefficient, the ``k`` of the
        neo-Hookean and StVK energies (``mu V_t``) and of their kernels."""
        return self.membrane_modulus() * self.area_ref

    def enclosed_volume(self, x: np.ndarray) -> float:
        """``V = sum_t x_0 . (x_1 x x_2) / 6``: the signed volume of the cones from the origin to the
        triangles (positive below a sheet whose normal n points up, away from the origin's side)."""
        x = np.asarray(x)
        a, b, c = x[self.T[:, 0]], x[self.T[:, 1]], x[self.T[:, 2]]
        return float(np.sum(np.einsum("ti,ti->t", a, np.cross(b, c)))) / 6.0

    def pressure_energy(self, x: np.ndarray) -> float:
        """The pressure's potential ``-p V`` (:meth:`enclosed_volume`).  Its force on a vertex whose triangles
        close around it is the follower load ``p/3 sum A_t n_t`` whatever the origin; on a boundary vertex it
        adds ``p/6 x_i x (x_a - x_b)`` (its two boundary neighbours), along z for a boundary in the plane z = 0:
        a rim held in z (a blister, a pouch) takes it; a free rim does not (``assembly_warnings`` says so)."""
        return -self.pressure * self.enclosed_volume(x) if self.pressure else 0.0

    def pressure_gradient(self, x: np.ndarray) -> np.ndarray:
        """(n, 3) ``d(-p V)/dx``: ``-p/6`` times ``x_1 x x_2`` at corner 0 (and cyclically)."""
        x = np.asarray(x)
        g = np.zeros((len(self.X), 3))
        if not self.pressure:
            return g
        for k in range(3):
            c = np.cross(x[self.T[:, (k + 1) % 3]], x[self.T[:, (k + 2) % 3]])
            for d in range(3):
                g[:, d] += np.bincount(self.T[:, k], weights=c[:, d], minlength=len(self.X))
        return -self.pressure / 6.0 * g

    def pressure_follower(self, x: np.ndarray) -> np.ndarray:
        """(n, 3) the pressure on the sheet itself, ``p/3 sum_t A_t n_t`` per vertex (``A_t n_t`` the triangle's
        area vector): the force where :meth:`pressure_gradient` is exact (interior vertices), and what a held
        rim carries (the reaction)."""
        x = np.asarray(x)
        an = 0.5 * np.cross(x[self.T[:, 1]] - x[self.T[:, 0]], x[self.T[:, 2]] - x[self.T[:, 0]])
        f = np.zeros((len(self.X), 3))
        for d in range(3):
            f[:, d] = np.bincount(self.T.reshape(-1), weights=np.repeat(an[:, d], 3), minlength=len(self.X))
        return self.pressure / 3.0 * f

    def pressure_hessian_blocks(self, x: np.ndarray) -> np.ndarray:
        """(m, 3, 3, 3, 3) ``d^2(-p V) / dx_a[d] dx_b[e]`` per triangle, in (corner a, d, corner b, e) order:
        ``d/dx_b (x_b' x x_b'')`` is ``-[x_b'']_x`` for ``b = a + 1`` and ``[x_b']_x`` for ``b = a + 2``
        (``[v]_x w = v x w``), so the block (a, b) is ``-p/6`` times ``-[x_c]_x`` (b = a + 1, c = a + 2) or
        ``[x_c]_x`` (b = a + 2, c = a + 1); zero on the diagonal."""
        x = np.asarray(x)
        m = len(self.T)
        H = np.zeros((m, 3, 3, 3, 3))

        def skew(v):
            z = np.zeros(len(v))
            return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
                             np.stack([-v[:, 1], v[:, 0], z], -1)], -2)

        for a in range(3):
            b1, b2 = (a + 1) % 3, (a + 2) % 3
            # d(x_b1 x x_b2)/dx_b1 = -[x_b2]_x ; d(x_b1 x x_b2)/dx_b2 = [x_b1]_x
            H[:, a, :, b1, :] = -skew(x[self.T[:, b2]])
            H[:, a, :, b2, :] = skew(x[self.T[:, b1]])
        return -self.pressure / 6.0 * H

    def external_forces(self) -> np.ndarray:
        """(n, 3) the constant external forces (zeros without loads)."""
        return np.zeros((len(self.X), 3)) if self.f_ext is None else self.f_ext

    def free_dofs(self) -> np.ndarray:
        """(n, 3) 1.0 where a coordinate moves, 0.0 where a constraint holds it (ones without constraints)."""
        return np.ones((len(self.X), 3)) if self.free is None else self.free

    @property
    def n_vertices(self) -> int:
        return len(self.X)

    @property
    def n_triangles(self) -> int:
        return len(self.T)

    def rest_lengths(self, s: float) -> np.ndarray:
        return (1.0 - s) * self.rest0 + s * self.rest1

    def hinge_weights(self, s: float) -> np.ndarray:
        return (1.0 - s) * self.hinge_w0 + s * self.hinge_w1

    def hinge_rest_angles(self, s: float) -> np.ndarray:
        """(H,) the hinges' rest angles at actuation ``s``, ``s hinge_theta1`` (zeros for a flat sheet)."""
        if self.hinge_theta1 is None:
            return np.zeros(len(self.hinges))
        return s * self.hinge_theta1

    def programmed_metric(self, s: float = 1.0) -> np.ndarray:
        """Each triangle's programmed metric at actuation ``s`` (m, 2, 2), from its rest lengths (reference
        coordinates, dimensionless)."""
        c = np.einsum("mij,mj->mi", self.len2metric, self.rest_lengths(s) ** 2)
        return np.stack([np.stack([c[:, 0], c[:, 1]], -1), np.stack([c[:, 1], c[:, 2]], -1)], -2)


def triangle_areas_from_lengths(L: np.ndarray) -> np.ndarray:
    """Heron's formula, ``L`` (m, 3) -> (m,); a violated triangle inequality gives 0."""
    a, b, c = L[:, 0], L[:, 1], L[:, 2]
    q = (a + b + c) * (-a + b + c) * (a - b + c) * (a + b - c)
    return 0.25 * np.sqrt(np.maximum(q, 0.0))


def metric_from_lengths_map(X: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Per triangle the 3x3 matrix M with ``(a11, a12, a22) = M @ (L0^2, L1^2, L2^2)``: the constant metric
    (in reference coordinates) that gives the three edges ``e_k = X[T[k+1]] - X[T[k]]`` the lengths L_k."""
    e = X[np.roll(T, -1, axis=1)] - X[T]                       # (m, 3, 2)
    A = np.stack([e[..., 0] ** 2, 2 * e[..., 0] * e[..., 1], e[..., 1] ** 2], axis=-1)  # (m, 3, 3)
    return np.linalg.inv(A)


def _csr(values: np.ndarray, n: int):
    order = np.argsort(values, kind="stable")
    counts = np.bincount(values, minlength=n)
    ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    return ptr, order.astype(np.int32)


def _hinges(T: np.ndarray):
    m = len(T)
    a = T.reshape(-1)
    b = np.roll(T, -1, axis=1).reshape(-1)
    c = np.roll(T, -2, axis=1).reshape(-1)          # opposite vertex of local edge k
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo.astype(np.int64) * (int(T.max()) + 1) + hi
    order = np.argsort(key, kind="stable")
    ks = key[order]
    same = np.nonzero(ks[1:] == ks[:-1])[0]
    i1, i2 = order[same], order[same + 1]
    hinges = np.stack([a[i1], b[i1], c[i1], c[i2]], axis=1).astype(np.int32)
    tris = np.stack([i1 // 3, i2 // 3], axis=1)
    uniq = np.unique(np.stack([lo, hi], 1), axis=0)
    return hinges, tris, uniq


def build_model(X: np.ndarray, T: np.ndarray, rest1: np.ndarray, thickness: float, mu: float = 1.0,
                density: float = 1.0, stretch: str = "springs", thickness_ratio: Optional[np.ndarray] = None,
                regions: Optional[dict] = None) -> Model:
    """Assemble the model from a reference mesh and programmed edge lengths ``rest1`` (m, 3).

    ``thickness_ratio`` (m,): the actuated over the reference thickness of each triangle (a gel's
    ``lambda``); NaN entries, or None, conserve volume (``h_A = h * area_ref / area_rest``).
    ``regions``: per-triangle ``{"thickness", "mu", "density"}`` arrays (m,) where the regions differ (each
    key optional; the scalars are the sheet's).  A triangle's springs and membrane scale with its ``mu h``,
    its mass with its ``density h``; a hinge's weight is ``HINGE_C mu_e h_e^3 |e|^2 / (A_1 + A_2)`` with
    ``mu_e`` and ``h_e`` the means of its two triangles' (actuated) values, so a hinge on the border of two
    thicknesses bends as a plate of the mean thickness."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    T = np.ascontiguousarray(T, dtype=np.int32)
    rest1 = np.ascontiguousarray(rest1, dtype=np.float64)
    allowed = names_of_role("stretch")                   # the term files of morphsim/sim/terms
    if stretch not in allowed:
        raise ValueError(f"stretch = {stretch!r}: allowed {', '.join(allowed)}")
    n, m = len(X), len(T)
    e = X[np.roll(T, -1, axis=1)] - X[T]
    rest0 = np.linalg.norm(e, axis=-1)
    D = np.stack([X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]], axis=-1)   # columns
    area_ref = 0.5 * (D[:, 0, 0] * D[:, 1, 1] - D[:, 0, 1] * D[:, 1, 0])
    if np.any(area_ref <= 0):
        raise ValueError("mesh: triangles must be anticlockwise with positive area")
    Dinv = np.linalg.inv(D)
    hinges, htris, edges = _hinges(T)
    regions = regions or {}
    tri_h = regions.get("thickness")
    tri_mu = regions.get("mu")
    h = float(thickness) if tri_h is None else np.asarray(tri_h, dtype=np.float64)
    mu_t = float(mu) if tri_mu is None else np.asarray(tri_mu, dtype=np.float64)
    rho = float(density) if regions.get("density") is None else np.asarray(regions["density"], dtype=np.float64)
    mu_e = mu_t if tri_mu is None else 0.5 * (mu_t[htris[:, 0]] + mu_t[htris[:, 1]])

    t0 = htris[:, 0]
    # the hinge edge is local edge k0 of its first triangle
    k0 = np.argmax((T[t0] == hinges[:, 0:1]) & (np.roll(T[t0], -1, axis=1) == hinges[:, 1:2]), axis=1)

    def weights(L, ratio=None):
        A = triangle_areas_from_lengths(L)
        hA = h * area_ref / np.maximum(A, 1e-300)
        if ratio is not None:
            hA = np.where(np.isnan(ratio), hA, h * ratio)
        elen = L[t0, k0]
        hAe = 0.5 * (hA[htris[:, 0]] + hA[htris[:, 1]])
        return HINGE_C * mu_e * hAe ** 3 * elen ** 2 / (A[htris[:, 0]] + A[htris[:, 1]])

    mass = np.bincount(T.reshape(-1), weights=np.repeat(rho * h * area_ref / 3.0, 3), minlength=n)
    tri_ptr, tri_idx = _csr(T.reshape(-1), n)
    hinge_ptr, hinge_idx = _csr(hinges.reshape(-1), n)
    return Model(X=X, T=T, rest0=rest0, rest1=rest1, area_ref=area_ref, Dinv=Dinv,
                 len2metric=metric_from_lengths_map(X, T), hinges=hinges,
                 hinge_w0=weights(rest0), hinge_w1=weights(rest1, None if thickness_ratio is None else
                                                           np.asarray(thickness_ratio, dtype=np.float64)),
                 spring_c=SPRING_C * mu_t * h * area_ref, hinge_tris=htris.astype(np.int32),
                 hinge_k0=k0.astype(np.int32), mass=mass,
                 tri_ptr=tri_ptr, tri_idx=tri_idx, hinge_ptr=hinge_ptr, hinge_idx=hinge_idx,
                 thickness=float(thickness), mu=float(mu), density=float(density), stretch=stretch, edges=edges,
                 tri_thickness=None if tri_h is None else h, tri_mu=None if tri_mu is None else mu_t)
