"""The backend registry: the one list of kernel backends (``solver.backend``, ``--backend``) and the loader
that imports only the chosen framework.  A backend class is built as ``Backend(model, device, precision,
threads)`` over a :class:`~morphsim.sim.model.Model` (its arrays are read by attribute; the interface is in
``kernels/__init__.py``)."""
from __future__ import annotations

from importlib import import_module

from morphsim.base.errors import SceneError

__all__ = ["BACKENDS", "load_backend"]

#: name -> (module, class): the kernels of each backend (``kernels/`` is a leaf library)
_REGISTRY = {
    "warp": ("kernels.warp_backend", "WarpBackend"),
    "taichi": ("kernels.taichi_backend", "TaichiBackend"),
}
#: the allowed backend names, in the order the command line and the messages list them
BACKENDS = tuple(sorted(_REGISTRY))


def load_backend(name: str):
    """Return the backend class for ``name`` (one of :data:`BACKENDS`), importing only that framework."""
    if name not in _REGISTRY:
        raise SceneError(f"solver.backend = {name!r}: allowed {', '.join(BACKENDS)}")
    module, cls = _REGISTRY[name]
    return getattr(import_module(module), cls)
