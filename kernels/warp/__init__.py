"""The Warp kernels of the energy terms, one module per term (``springs``, ``neo_hookean``, ``hinge``, ...),
discovered by :func:`kernels.warp_backend.build_kernels` (``pkgutil`` over this package); the integrator
step, the gather and the statistics stay in ``kernels/warp_backend.py``.  Interface of a term module
(documented with the backends' in ``kernels/__init__.py``):

* ``NAME``: the term's name (``model.stretch`` for a membrane term), equal to the module name;
  ``ELEMENT``: ``"triangle"`` (corners ``model.T``, three per element) or ``"hinge"`` (``model.hinges``,
  four).
* ``arrays(model) -> [(array, kind), ...]``: the per-element arrays its kernels read after the element
  indices, ``kind`` one of ``"scalar"``, ``"vec3"``, ``"mat22"``, ``"mat33"`` (converted by the backend to
  the precision's types).
* ``build(t) -> (forces_kernel, energy_kernel)``: defines its ``wp.func`` / ``wp.kernel`` with the
  decorators ``t.func`` / ``t.kernel`` (one Warp module per precision) over the types ``t.scalar``,
  ``t.vec3``, ``t.mat22``, ``t.mat33``; shared helpers ``t.lerp3`` (``L(s) = (1 - s) a + s b``) and
  ``t.abar_of`` (the programmed metric of rest lengths).  Both kernels take
  ``(x, elements, *arrays, s, out)`` with one thread per element: the forces kernel writes the ``c``
  corner forces ``-dE_e/dx`` of element ``e`` to ``out[c e + k]`` (corner order of the elements), the energy
  kernel its energy to ``out[e]``.  ``s`` must be named ``s`` (recorded launches set it by name).
"""
