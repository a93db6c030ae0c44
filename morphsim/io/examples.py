"""The shipped example scenes (``morphsim examples``), reachable from a checkout and from an installed wheel.

The examples are the repository's ``scenes/`` folder: scene files (``*.yaml``), their data files
(``data/``), design files (``design/``), sweep files (``sweeps/``) and the stability cases (``stability/``).
``morphsim/io/example_scenes`` is a link to that folder, so the checkout reads ``scenes/`` itself and the
wheel ships a copy of it as package data (``pyproject.toml``'s ``package-data``); relative paths inside a
scene (``mesh: {file: data/circle_disc.vtu}``, a sweep's ``base: ../cone.yaml``) resolve in either.

An example's name is its path in that folder without ``.yaml``: ``spirals``, ``design/sphere``,
``sweeps/crease_vs_angle``, ``stability/thin``; a bare name that is unique among the base names also works
(``sphere``, ``crease_vs_angle``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import List, Optional

__all__ = ["EXAMPLES_DIR", "Example", "examples", "example_path", "resolve"]

#: the folder of the shipped examples (in a checkout: a link to ``scenes/``)
EXAMPLES_DIR = os.path.realpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "example_scenes"))
#: the sub-folders that hold example files (``data/`` holds data files, not examples)
_FOLDERS = ("", "design", "sweeps", "stability")


@dataclass(frozen=True)
class Example:
    name: str            # e.g. "spirals", "design/sphere"
    path: str            # the file
    summary: str         # the first line of its header comment (or of its description)


def _summary(path: str) -> str:
    """The first line of the file's leading comment block, else of its ``description`` key, else ''."""
    with open(path, encoding="utf-8") as fh:
        first = fh.readline()
        if first.startswith("#"):
            return first.lstrip("#").strip()
        for line in [first, *fh]:
            if line.startswith("description:"):
                return line.split(":", 1)[1].strip().strip("'\"")
    return ""


def examples(folder: Optional[str] = None) -> List[Example]:
    """Every example of ``folder`` (default :data:`EXAMPLES_DIR`): the scenes first, then design, sweep and
    stability files, each group sorted by name."""
    folder = folder or EXAMPLES_DIR
    out = []
    for sub in _FOLDERS:
        d = os.path.join(folder, sub)
        if not os.path.isdir(d):
            continue
        for f in sorted(os.listdir(d)):
            if f.endswith(".yaml"):
                p = os.path.join(d, f)
                out.append(Example(f"{sub}/{f[:-5]}" if sub else f[:-5], p, _summary(p)))
    return out


def example_path(name: str) -> Optional[str]:
    """The file of the example ``name`` (``spirals``, ``spirals.yaml``, ``design/sphere``, ``scenes/cone.yaml``
    or a base name unique among the examples), or None."""
    n = name.replace(os.sep, "/")
    n = n[len("scenes/"):] if n.startswith("scenes/") else n
    n = n[:-5] if n.endswith(".yaml") else n
    found = examples()
    exact = [e for e in found if e.name == n]
    if exact:
        return exact[0].path
    by_base = [e for e in found if e.name.rsplit("/", 1)[-1] == n]
    return by_base[0].path if len(by_base) == 1 else None


def resolve(name: str, what: str, error=ValueError) -> str:
    """``name`` itself when it is an existing file, else the example it names; ``error(what = 'name': ...)``
    when it is neither (``what``: ``"scene file"``, ``"design file"``, ``"sweep file"``)."""
    name = os.fspath(name)
    if os.path.isfile(name):
        return name
    p = example_path(name)
    if p is None:
        raise error(f"{what} = {name!r}: file not found; allowed: a YAML file, or the name of a shipped example "
                    "(morphsim examples lists them)")
    return p
