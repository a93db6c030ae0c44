"""The bottom layer: what every other layer may use and that imports nothing of morphsim.

* ``errors``: :class:`MorphsimError` and its kinds (one hierarchy, one exit status on the command line).
* ``checks``: argument checks (points, positive numbers, arrays).
* ``files``: JSON written atomically and cleaned of NumPy values; YAML read with one error format.
* ``machine``: the CPU's name and a ``morphsim scene`` job timed in a fresh process (for ``tools/``).
* ``lazy``: lazy re-exports for the packages' ``__init__``.

May import: the standard library, NumPy, PyYAML.  Nothing of morphsim or kernels.
"""
