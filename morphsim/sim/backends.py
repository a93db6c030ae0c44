"""The backend registry: the one list of kernel backends (``solver.backend``, ``--backend``) and the loader
that imports only the chosen framework.  A backend class is built as ``Backend(model, device, precision,
threads)`` over a :class:`~morphsim.sim.model.Model` (its arrays are read by attribute; the interface and the
registry of names are in ``kernels/__init__.py``)."""
from __future__ import annotations

from importlib import import_module

from kernels import BACKENDS as _REGISTRY
from morphsim.base.errors import SceneError

__all__ = ["BACKENDS", "load_backend"]

#: the allowed backend names, from the registry in ``kernels/__init__.py``
BACKENDS = tuple(_REGISTRY)


def load_backend(name: str):
    """Return the backend class for ``name`` (one of :data:`BACKENDS`), importing only that framework."""
    if name not in _REGISTRY:
        raise SceneError(f"solver.backend = {name!r}: allowed {', '.join(BACKENDS)}")
    module, cls = _REGISTRY[name]
    return getattr(import_module(module), cls)
