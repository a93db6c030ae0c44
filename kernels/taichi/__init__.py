"""The Taichi kernels of the energy terms, one module per term (``springs``, ``neo_hookean``, ``hinge``,
...), loaded by name by :class:`kernels.taichi_backend.TaichiBackend` (:func:`load`); the integrator step,
the gather and the statistics stay in ``kernels/taichi_backend.py``.  Interface of a term module
(documented with the backends' in ``kernels/__init__.py``):

* ``NAME`` (equal to the module name) and ``ELEMENT``: ``"triangle"`` (``model.T``, three corners) or
  ``"hinge"`` (``model.hinges``, four).
* ``Term(model, fp, np_fp, x, elements, out)``: a ``ti.data_oriented`` class that allocates and fills the
  fields it needs from ``model`` (precision ``fp`` / NumPy ``np_fp``), given the backend's position field
  ``x``, element field ``elements`` (its length may exceed the model's element count: padding) and corner
  force field ``out``;
* its ``@ti.func corners(self, e, s, want_energy: ti.template())``: for element ``e`` at actuation ``s``,
  returns the element's energy when ``want_energy`` (writing nothing), else writes its ``c`` corner forces
  ``-dE_e/dx`` to ``out[c e + k]`` (corner order of the elements) and returns 0.

Called inside the backend's kernels, so the term's code is inlined into the same loops as before (no
per-step overhead).
"""
import importlib
import pkgutil

import taichi as ti

__all__ = ["load", "names", "lerp_rest", "rest_fields"]


def names(element=None):
    """The term modules of this package (of ``element`` kind when given), sorted."""
    out = []
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            if element is None or importlib.import_module(f"{__name__}.{info.name}").ELEMENT == element:
                out.append(info.name)
    return tuple(out)


def load(name, element="triangle"):
    """The term module ``name`` of ``element`` kind; ``ValueError`` naming the allowed ones."""
    allowed = names(element)
    if name not in allowed:
        raise ValueError(f"stretch = {name!r}: allowed {', '.join(allowed)}")
    return importlib.import_module(f"{__name__}.{name}")


def rest_fields(model, fp, np_fp):
    """Fields ``(rest0, rest1)`` (m, 3) of the rest lengths at ``s = 0`` and ``s = 1`` (precision ``fp``)."""
    r0 = ti.Vector.field(3, fp, shape=model.n_triangles)
    r1 = ti.Vector.field(3, fp, shape=model.n_triangles)
    r0.from_numpy(model.rest0.astype(np_fp))
    r1.from_numpy(model.rest1.astype(np_fp))
    return r0, r1


@ti.func
def lerp_rest(rest0: ti.template(), rest1: ti.template(), t, s):
    # L(s) = (1 - s) rest0 + s rest1
    return (1.0 - s) * rest0[t] + s * rest1[t]
