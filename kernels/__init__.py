"""Force-and-step kernels, one framework per module, behind one small interface: a leaf library that imports
nothing from ``morphsim`` (the backend registry, :mod:`morphsim.sim.backends`, picks and imports one).  Each backend is a class constructed as
``Backend(model, device="cpu", precision="f64", threads=None)`` (``model``: :class:`morphsim.sim.model.Model`;
``device``: "cpu" or "cuda"; ``precision``: "f64" or "f32"; ``threads``: CPU threads, None = all) with:

* ``set_state(x, v)``: positions and velocities, (n, 3) float64 arrays.
* ``get_state() -> (x, v)``: copies as (n, 3) float64 arrays.
* ``forces(s) -> (n, 3)``: total force ``-dE/dx`` at actuation ``s`` for the current positions.
* ``energies(s) -> (stretch, bend)``: the energy terms of ``morphsim/sim/model.py`` at the current positions.
* ``step(s, dt, gamma) -> stats``: one damped drift-kick (symplectic Euler) step
  ``x <- x + dt v``, ``f <- f(x, s)``, ``v <- (v + dt f / m) / (1 + gamma dt)``, so that the force and
  velocity left behind belong to the same positions (FIRE mixes them; mixing a stale force stalls FIRE,
  measured); returns a float64 numpy array
  ``[kinetic, power, fnorm2, vnorm2, fmax]`` after the step: ``kinetic = sum m |v|^2 / 2``,
  ``power = sum f . v`` (f the force of this step, at the new positions), ``fnorm2 = sum |f|^2``,
  ``vnorm2 = sum |v|^2`` and ``fmax = max_i |f_i|``.
* ``mix(alpha, beta)``: ``v <- (1 - alpha) v + beta f`` with the force of the last step (FIRE mixing).
* ``zero_velocity()``.
* ``name``, ``device``, ``precision`` attributes.

Forces are gathered: each element writes its per-corner contributions to its own buffer, then one
pass per vertex sums its corners through the model's CSR maps (no float atomics).

Energy terms: the physics of each term is its own module per framework, ``kernels/warp/<name>.py`` and
``kernels/taichi/<name>.py`` (``name``: ``model.stretch`` for the membrane term, ``hinge`` for bending), the
twins of ``morphsim/sim/terms/<name>.py`` (the NumPy definition).  The backends find them by name and keep
the step, the gather and the statistics once; an unknown ``model.stretch`` raises ``ValueError`` naming the
allowed ones.  Both per-framework interfaces declare ``NAME`` and ``ELEMENT`` (``"triangle"``: corners
``model.T``, buffer index ``3 t + k``; ``"hinge"``: ``model.hinges``, ``4 e + j``) and compute, per
element, its corner forces ``-dE_e/dx`` into the corner buffer and its energy:

* Warp (``kernels/warp/__init__.py``): ``arrays(model) -> [(array, kind)]`` and ``build(t) -> (forces
  kernel, energy kernel)``, the kernels taking ``(x, elements, *arrays, s, out)``, defined by
  :func:`kernels.warp_backend.build_kernels` into the precision's one Warp module and recorded once.
* Taichi (``kernels/taichi/__init__.py``): a ``ti.data_oriented`` ``Term(model, fp, np_fp, x, elements,
  out)`` with ``@ti.func corners(e, s, want_energy)``, inlined into the backend's loops.
"""

#: the backend registry: name -> (module, class).  The one list of backend names: the scene's
#: ``solver.backend``, the command line's ``--backend`` and every message read it; the loader is
#: :func:`morphsim.sim.backends.load_backend` (it imports only the chosen framework).
BACKENDS = {
    "taichi": ("kernels.taichi_backend", "TaichiBackend"),
    "warp": ("kernels.warp_backend", "WarpBackend"),
}
