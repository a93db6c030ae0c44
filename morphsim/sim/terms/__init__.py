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

Each term module also declares ``NAME`` (the name a scene gives, equal to the module name) and ``ROLE``
(``"stretch"``: a membrane term, the one named by ``model.stretch``; ``"bend"``: used by every model with
hinges); a term whose stiffness grows beyond its rest bound gives ``state_stiffness_rows`` (the explicit
solver then checks its step against the state, ``morphsim/solvers/relax.py``).

The registry: the term modules are discovered in this package (``pkgutil``; private modules and
``assembly``/``compiled`` skipped), so a new term is its own file here (plus its compiled kernels in
``kernels/warp/<name>.py`` and ``kernels/taichi/<name>.py``) and no edit elsewhere.  :data:`STRETCH` lists
the stretch names (sorted), :func:`term` returns a term by name (an unknown name is a ``ValueError``
naming the allowed ones), :func:`active` the terms a model uses; :mod:`morphsim.sim.terms.assembly`
sums them.  The scene parser, a layer below, reads the same names from the files without importing them
(:mod:`morphsim.base.term_names`).
"""
import importlib
import pkgutil

from morphsim.base.term_names import SKIP

__all__ = ["REGISTRY", "STRETCH", "BEND", "term", "active"]


def _discover():
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.name.startswith("_") or info.name in SKIP or info.ispkg:
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "ROLE"):
            if mod.ROLE not in ("stretch", "bend"):
                raise ValueError(f"term {mod.NAME!r}: ROLE = {mod.ROLE!r}: allowed stretch, bend")
            found[mod.NAME] = mod
    return found


#: ``{name: term module}`` of every term of this package, in name order
REGISTRY = _discover()
#: the allowed ``model.stretch`` names
STRETCH = tuple(n for n, t in REGISTRY.items() if t.ROLE == "stretch")
#: the bending terms (every model with hinges uses them all)
BEND = tuple(n for n, t in REGISTRY.items() if t.ROLE == "bend")


def term(name: str, role=None):
    """The term module ``name`` (of ``role`` when given); ``ValueError`` naming the allowed names."""
    allowed = tuple(n for n, t in REGISTRY.items() if role is None or t.ROLE == role)
    if name not in allowed:
        what = "stretch" if role == "stretch" else "term"
        raise ValueError(f"{what} = {name!r}: allowed {', '.join(allowed)}")
    return REGISTRY[name]


def active(model):
    """The term modules ``model`` uses: its stretch term (``model.stretch``), then the bending terms that
    apply (hinges present)."""
    stretch = term(model.stretch, role="stretch")
    return (stretch,) + tuple(REGISTRY[n] for n in BEND if REGISTRY[n].applies(model))
