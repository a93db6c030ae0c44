"""The discrete shell energy, one term per module (NumPy), each with its energy, gradient, Hessian and
stiffness bound side by side.

A term module exposes, for a :class:`morphsim.sim.model.Model` ``model``, positions ``x`` (n, 3) float64 and
actuation ``s`` in [0, 1]:

* ``elements(model) -> (k, c) int array``: the vertices of each element (corner order of the arrays
  below); ``applies(model) -> bool``: whether the model uses the term.
* ``energy(model, x, s) -> (k,)``: per-element energies.
* ``gradient(model, x, s) -> (k, c, 3)``: ``dE_e/dx`` per element corner.
* ``hessian(model, x, s, project=False) -> (k, 3c, 3c)``: per-element Hessian, rows and columns ordered
  ``(corner 0 xyz, corner 1 xyz, ...)``; ``project=True`` returns the nearest positive semi-definite
  matrix of each element (negative eigenvalues clamped to zero; springs clamp their transverse
  coefficient analytically), so that the assembled matrix is positive semi-definite.
* ``stiffness_rows(model, L, w) -> (n,)``: Gershgorin row sums of the term's stiffness at rest
  lengths ``L`` (m, 3) and hinge weights ``w`` (H,), for the stable explicit step; terms whose stiffness
  depends on the state more than their rest bound allows also give ``state_stiffness_rows(model, x, s)``.

``ACTIVE(model)`` lists the term modules a model uses; :mod:`morphsim.sim.terms.assembly` sums them.
"""
from morphsim.sim.terms import hinge, neo_hookean, springs

__all__ = ["springs", "neo_hookean", "hinge", "ALL", "active"]

ALL = (springs, neo_hookean, hinge)


def active(model):
    """The term modules ``model`` uses (the stretch term it names, and the hinges)."""
    return tuple(t for t in ALL if t.applies(model))
