"""Lazy re-exports for a package's ``__init__``: ``name -> module`` resolved on first use, so that importing
a package costs nothing until one of its names is asked for (no ODE tracing, mesher, rerun or kernel
framework unless a caller uses it).  Imports nothing of morphsim."""
from __future__ import annotations

from importlib import import_module
from typing import Callable, Dict, Tuple

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: Dict[str, str], namespace: dict) -> Tuple[Callable, Callable]:
    """``(__getattr__, __dir__)`` for ``package``: ``exports`` maps a public name to the module (relative to
    ``package``, e.g. ``"parse"``, or absolute, ``"morphsim.theory.patterns"``) that defines it; a resolved name is cached in ``namespace``."""

    def __getattr__(name):
        mod = exports.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(mod if mod.startswith("morphsim.") else f"{package}.{mod}"), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(exports) | {k for k in namespace if not k.startswith("_")})

    return __getattr__, __dir__
