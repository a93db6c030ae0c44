"""A bilayer's programmed fundamental forms from its two layers' programmed metrics.

A sheet of (actuated) thickness ``h`` whose upper half (``0 < z < h/2``, the +z side) has the programmed
in-plane metric ``a_top`` and whose lower half has ``a_bottom`` (each ``(..., 2, 2)``, reference coordinates).
A deformed sheet with fundamental forms ``(a, b)`` (normal towards +z) has at height ``z`` the metric
``a - 2 z b + O(z^2)`` (the parallel surface).  With one isotropic elastic norm ``|.|`` through the thickness
(both layers of one modulus), the stretching energy ``int |a - 2 z b - abar(z)|^2 dz`` is smallest at the
least-squares projection of ``abar(z)`` onto ``{a - 2 z b}``:

``abar = (1/h) int abar(z) dz``,   ``bbar = -(1 / (2 int z^2 dz)) int z abar(z) dz = -(6 / h^3) int z abar(z) dz``

(``z`` and ``1`` are orthogonal on the symmetric interval).  For the two halves,
``int z abar(z) dz = (a_top - a_bottom) h^2 / 8``, so

``abar = (a_top + a_bottom) / 2``,   ``bbar = 3 (a_bottom - a_top) / (4 h)``.

Check (``tests/test_bilayer.py``): Timoshenko's bimetal strip (J. Opt. Soc. Am. 11, 233, 1925), with equal
thicknesses and moduli (``m = n = 1``) and a mismatch strain ``eps`` (the top shorter),
``kappa = 6 eps (1 + m)^2 / (h (3 (1 + m)^2 + (1 + m n) (m^2 + 1 / (m n)))) = 3 eps / (2 h)``; here
``a_top = (1 - eps)^2``, ``a_bottom = 1`` along the strip, ``kappa = bbar11 / abar11 = 3 (2 eps - eps^2) /
(4 h (1 - eps + eps^2 / 2))``, the same to first order in ``eps``.  The layer that contracts more is on the
concave side: ``bbar`` positive bends towards +z, the convention of ``patterns.<P>.curvature``.  Units:
``bbar`` in 1 / length (``h``'s unit).
"""
from __future__ import annotations

import numpy as np

__all__ = ["bilayer_forms"]


def bilayer_forms(a_top: np.ndarray, a_bottom: np.ndarray, h: float) -> tuple:
    """``(abar, bbar)`` of a bilayer of two equal halves of thickness ``h / 2`` and one modulus, the top
    (+z) half with the programmed metric ``a_top``, the bottom with ``a_bottom`` (see the module docstring)."""
    a_top, a_bottom = np.asarray(a_top, dtype=float), np.asarray(a_bottom, dtype=float)
    return 0.5 * (a_top + a_bottom), 0.75 * (a_bottom - a_top) / float(h)
