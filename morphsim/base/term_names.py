"""The names of the energy terms, read from the term files without importing them.

The term registry itself is :mod:`morphsim.sim.terms` (it imports the term modules and is the one place
that knows what a term *does*).  The scene parser, one layer below ``sim``, must still reject an unknown
``model.stretch`` at parse time (so ``morphsim validate`` catches it, with the scene's error format
``model.stretch = 'x': allowed ...``), and it may not import ``morphsim.sim``.  So this module reads the
source of every public module in ``morphsim/sim/terms/`` (``pkgutil.iter_modules`` over the package
folder) and takes the constants ``NAME = "..."`` and ``ROLE = "..."`` from its top level with ``ast``: no
import, no code run, nothing of ``sim`` loaded.  Chosen over moving the check to the model build because
that would let an invalid scene pass ``morphsim validate``.  ``tests/test_terms.py`` checks that these
names are exactly the imported registry's.

Conventions of a term file: module-level string constants ``NAME`` (the name a scene gives, equal to the
module name) and ``ROLE`` (``"stretch"``: a membrane term, one per model, chosen by ``model.stretch``;
``"bend"``: used by every model that has hinges).
"""
from __future__ import annotations

import ast
import os
import pkgutil
from functools import lru_cache
from typing import Dict, Tuple

__all__ = ["TERMS_DIR", "term_roles", "names_of_role", "SKIP"]

#: the folder of the term modules (``morphsim/sim/terms``)
TERMS_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "sim", "terms")
#: modules of that folder that are not terms
SKIP = frozenset({"assembly", "compiled"})


def _constants(path: str) -> Dict[str, str]:
    with open(path, encoding="utf-8") as fh:
        tree = ast.parse(fh.read(), filename=path)
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            for target in node.targets:
                if isinstance(target, ast.Name) and target.id in ("NAME", "ROLE"):
                    out[target.id] = node.value.value
    return out


@lru_cache(maxsize=None)
def term_roles() -> Dict[str, str]:
    """``{name: role}`` of every term file (public module of ``TERMS_DIR`` declaring ``NAME`` and ``ROLE``),
    in module-name order."""
    roles = {}
    for info in sorted(pkgutil.iter_modules([TERMS_DIR]), key=lambda i: i.name):
        if info.name.startswith("_") or info.name in SKIP or info.ispkg:
            continue
        c = _constants(os.path.join(TERMS_DIR, info.name + ".py"))
        if "NAME" in c and "ROLE" in c:
            roles[c["NAME"]] = c["ROLE"]
    return roles


def names_of_role(role: str) -> Tuple[str, ...]:
    """The term names of ``role`` ("stretch" or "bend"), sorted."""
    return tuple(sorted(n for n, r in term_roles().items() if r == role))
