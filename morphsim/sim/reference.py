"""NumPy reference of the shell energy of ``morphsim/sim/model.py``, its analytic forces and the step.

Readable and vectorised, no speed tricks: every backend is tested against these functions.  The energy
terms themselves (energy, gradient, Hessian) live one per module in ``morphsim/sim/terms``, composed once
in :mod:`morphsim.sim.terms.assembly`; this module exposes that composition through the backends'
interface (forces, energies, step, mix).

Positions ``x`` are ``(n, 3)`` float64 arrays, ``s`` the actuation in [0, 1].

Hinge angle sign convention (``hinge_angle``): for hinge ``(v0, v1, v2, v3)`` let
``n1 = (x1 - x0) x (x2 - x0)`` (normal of triangle (v0, v1, v2)), ``n2 = (x0 - x1) x (x3 - x1)`` (normal
of triangle (v1, v0, v3)) and ``e = (x1 - x0) / |x1 - x0|``.  Then
``theta = atan2((n1 x n2) . e, n1 . n2)`` is the angle of the rotation about ``e`` (right hand) that
takes ``n1`` to ``n2``; both normals are +z in the flat reference so ``theta = 0`` there.
``theta > 0`` when the sheet folds *away from* ``+n1`` (the wing ``v3`` goes to the ``-n1`` side: the
hinge is a ridge, convex toward ``+n1``); ``theta < 0`` when it folds *toward* ``+n1`` (``v3`` on the
``+n1`` side, a valley seen from ``+n1``).  Equivalently ``sign(theta) = -sign((x3 - x0) . n1)`` for
``0 < |theta| < pi``.  The energy only uses ``theta^2``.

Hinge gradient (discrete shells, Bridson et al. 2003 / Tamstorf & Grinspun 2013, in the form of the
rotation of each triangle about the hinge): with ``|e|`` the edge length, ``N1, N2`` the unnormalised
normals above and ``a_j = (x_j - x0) . (x1 - x0) / |e|^2`` the position of the foot of wing ``j`` on
the edge,

    dtheta/dx2 = -|e| N1 / |N1|^2,        dtheta/dx3 = -|e| N2 / |N2|^2,
    dtheta/dx0 = -(1 - a2) dtheta/dx2 - (1 - a3) dtheta/dx3,
    dtheta/dx1 = -a2 dtheta/dx2 - a3 dtheta/dx3.

Neo-Hookean membrane: ``Psi = tr(B g) + det(abar) / det(g) - 3`` with ``B = abar^-1``, ``g = F^T F``,
``F = Ds Dinv``; ``dPsi/dg = B - det(abar)/det(g) g^-1 =: S`` and ``dE/dF = mu h A F S``,
``dE/dDs = dE/dF Dinv^T``.
"""
from __future__ import annotations

import numpy as np

from morphsim.sim import terms
from morphsim.sim.terms import assembly
from morphsim.sim.terms import hinge as _hinge

__all__ = ["hinge_angle", "hinge_angle_gradient", "stretch_energy", "bend_energy", "energy",
           "element_energies", "bend_energy_per_triangle", "hinge_triangles", "stretch_forces",
           "bend_forces", "forces", "step", "mix", "step_stats"]


# ----------------------------------------------------------------------------------------- hinges
def hinge_angle(x: np.ndarray, hinges: np.ndarray) -> np.ndarray:
    """Signed dihedral angle per hinge, (H,), in (-pi, pi]; sign convention in the module docstring."""
    return _hinge.angle(x, hinges)


def hinge_angle_gradient(x: np.ndarray, hinges: np.ndarray):
    """``(theta (H,), dtheta/dx (H, 4, 3))`` with the corner order of ``hinges``."""
    return _hinge.angle_gradient(x, hinges)


def hinge_triangles(model) -> np.ndarray:
    """``(H, 2)`` the triangles ``(v0, v1, v2)`` and ``(v1, v0, v3)`` of each hinge (``model.hinge_tris``
    when the model has it, else found from the directed edges of ``T``)."""
    ht = getattr(model, "hinge_tris", None)
    if ht is not None:
        return np.asarray(ht)
    T = model.T.astype(np.int64)
    n = int(model.n_vertices)
    a = T.reshape(-1)
    b = np.roll(T, -1, axis=1).reshape(-1)
    key = a * n + b                                  # directed edge a -> b, owned by one triangle
    order = np.argsort(key)
    ks = key[order]
    h = model.hinges.astype(np.int64)

    def owner(p, q):
        k = p * n + q
        i = np.searchsorted(ks, k)
        assert np.all(ks[np.minimum(i, len(ks) - 1)] == k), "hinge edge not found in T"
        return order[i] // 3

    return np.stack([owner(h[:, 0], h[:, 1]), owner(h[:, 1], h[:, 0])], axis=1)


# ------------------------------------------------------------------------- energies and forces
# One composition of the terms: morphsim.sim.terms.assembly (also the Newton finish's and the outputs').
def _x(x):
    return np.asarray(x, dtype=np.float64)


def _role_energies(model, x, s, role):
    """Per-element energies of the model's terms of ``role``, concatenated."""
    parts = [e for name, e in assembly.element_energies(model, _x(x), s).items() if terms.term(name).ROLE == role]
    return np.concatenate(parts) if parts else np.zeros(0)


def stretch_energy(model, x, s) -> float:
    return float(np.sum(_role_energies(model, x, s, "stretch")))


def bend_energy(model, x, s) -> float:
    return float(np.sum(_role_energies(model, x, s, "bend")))


def energy(model, x, s) -> float:
    return stretch_energy(model, x, s) + bend_energy(model, x, s)


def element_energies(model, x, s):
    """``(stretch per triangle (m,), bend per hinge (H,))``."""
    return _role_energies(model, x, s, "stretch"), _role_energies(model, x, s, "bend")


def bend_energy_per_triangle(model, x, s) -> np.ndarray:
    """(m,) each hinge's bending energy split half to each of its two triangles."""
    eb = _role_energies(model, x, s, "bend")
    ht = hinge_triangles(model)
    return np.bincount(ht.reshape(-1), weights=np.repeat(0.5 * eb, 2), minlength=model.n_triangles)


def stretch_forces(model, x, s) -> np.ndarray:
    return -assembly.gradient(model, _x(x), s, role="stretch")


def bend_forces(model, x, s) -> np.ndarray:
    return -assembly.gradient(model, _x(x), s, role="bend")


def forces(model, x, s) -> np.ndarray:
    """(n, 3) total force ``-dE/dx``."""
    return -assembly.gradient(model, _x(x), s)


# ------------------------------------------------------------------------------------------ step
def step_stats(model, v, f) -> np.ndarray:
    """``[kinetic, power, fnorm2, vnorm2, fmax]`` as in ``kernels/__init__.py``."""
    v2 = np.sum(v * v, axis=1)
    f2 = np.sum(f * f, axis=1)
    return np.array([0.5 * np.sum(model.mass * v2), float(np.sum(f * v)), float(np.sum(f2)),
                     float(np.sum(v2)), float(np.sqrt(np.max(f2)))])


def step(model, x, v, f, s, dt, gamma):
    """One damped drift-kick (symplectic Euler) step, mirroring ``Backend.step``.

    ``x_new = x + dt v``, ``f = forces(x_new, s)``, ``v_new = (v + dt f / m) / (1 + gamma dt)``; returns
    ``(x_new, v_new, f, stats)`` with ``stats = [kinetic, power, fnorm2, vnorm2, fmax]`` of ``v_new, f``:
    force and velocity belong to the same positions, as FIRE's mixing needs.  (``f`` is ignored; it is
    kept in the signature for callers that pass the previous force.)
    """
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    x_new = x + dt * v
    f = forces(model, x_new, s)
    v_new = (v + dt * f / model.mass[:, None]) / (1.0 + gamma * dt)
    return x_new, v_new, f, step_stats(model, v_new, f)


def mix(v, f, alpha, beta):
    """FIRE mixing ``(1 - alpha) v + beta f``, mirroring ``Backend.mix``."""
    return (1.0 - alpha) * np.asarray(v) + beta * np.asarray(f)
