"""What the Newton finish (:mod:`morphsim.solvers.newton`) evaluates: the energy and its gradient, from the
NumPy terms (:class:`NumpyEnergy`) or from a kernel backend (:class:`BackendEnergy`), plus the loads'
potential; and the residual both the finish and the dynamic phase report."""
from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from morphsim.sim.terms import assembly

__all__ = ["force_residual", "load_energy", "NumpyEnergy", "BackendEnergy"]


def force_residual(g: np.ndarray, force_scale: float) -> float:
    """The residual of the solver and the finish: the largest vertex force ``|g_i|`` of an (n, 3) gradient or
    force array, over ``force_scale`` (``mu h edge``, ``solver.scales(model)["force"]``)."""
    return float(np.sqrt(np.max(np.sum(g * g, axis=1)))) / force_scale


def load_energy(model, x, s: float = 1.0) -> float:
    """The potential of the constant external forces, ``-sum f_ext . x``, plus the contact planes' penalty
    (``Model.contact_energy``: the table's and the upper slide's ``k/3 sum d^3``) and the pressure's ``-p V``
    (``Model.pressure_energy``); 0 without loads and contact."""
    e = 0.0 if model.f_ext is None else -float(np.sum(model.f_ext * x))
    if model.has_contact:
        e += model.contact_energy(x, s)
    if model.pressure:
        e += model.pressure_energy(x)
    return e


class NumpyEnergy:
    """Energy and gradient from the NumPy terms (:mod:`morphsim.sim.terms.assembly`) plus the external
    loads' potential; the gradient is zero on constrained coordinates (``model.free_dofs()``), as the
    kernels' forces are."""

    def __init__(self, model):
        self.model = model

    def energy(self, x, s) -> float:
        return assembly.energy(self.model, x, s) + load_energy(self.model, x, s)

    def gradient(self, x, s) -> np.ndarray:
        g = assembly.gradient(self.model, x, s)
        if self.model.f_ext is not None:
            g = g - self.model.f_ext
        if self.model.has_contact:
            g = g.copy()
            g[:, 2] -= self.model.contact_force_z(x, s)
        if self.model.pressure:
            g = g + self.model.pressure_gradient(x)
        return g if self.model.free is None else g * self.model.free

    def parts(self, x, s):
        """``(stretch, bend)`` energies."""
        e = assembly.element_energies(self.model, x, s)
        bend = float(np.sum(e.pop("hinge", 0.0)))
        return float(sum(np.sum(v) for v in e.values())), bend


class BackendEnergy:
    """Energy and gradient from a kernel backend (``kernels/``: the run's own forces and energies, the
    same discrete energy; use a float64 backend, the acceptance test compares energies to ~1e-14).
    ``remake``: a function making the backend (then ``backend`` may be None): :meth:`release` drops it, and
    the next evaluation makes it again."""

    def __init__(self, backend=None, remake: Optional[Callable] = None):
        self._backend = backend if backend is not None else remake()
        self._remake = remake
        self._x = None

    @property
    def backend(self):
        if self._backend is None:
            self._backend = self._remake()
        return self._backend

    def release(self) -> None:
        """Drop the backend where it can be made again (``remake``; its arrays are freed while Newton
        factorises: at a million triangles 0.55 GB)."""
        if self._remake is not None:
            self._backend = self._x = None

    def _at(self, x):
        if x is not self._x or self._backend is None:
            self.backend.set_state(x, np.zeros_like(x))
            self._x = x

    def energy(self, x, s) -> float:
        self._at(x)
        return float(sum(self.backend.energies(s))) + load_energy(self.backend.model, x, s)

    def gradient(self, x, s) -> np.ndarray:
        self._at(x)
        return -self.backend.forces(s)          # the kernels add the loads and mask the constraints

    def parts(self, x, s):
        """``(stretch, bend)`` energies."""
        self._at(x)
        return self.backend.energies(s)
