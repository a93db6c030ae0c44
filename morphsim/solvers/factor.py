"""The sparse Cholesky factorisation of the Newton finish (:mod:`morphsim.solvers.newton`): CHOLMOD,
supernodal, through ``cvxopt``, on the fixed CSR pattern of
:class:`~morphsim.sim.terms.assembly.HessianPattern`, with a METIS nested dissection ordering on large
patterns.  Matrices are symmetric positive definite or reported as not (``False``, never an exception)."""
from __future__ import annotations

from typing import Optional

import numpy as np

from kernels.quiet import quiet_fds

__all__ = ["Factor", "vertex_nested_dissection", "ND_DOFS"]

#: from this many unknowns on, the factorisation's ordering is a nested dissection (:func:`vertex_nested_dissection`)
#: instead of CHOLMOD's AMD.  Measured (AMD EPYC, 2 cores): the h 0.004 cone at edge 0.0063 (300,000 unknowns),
#: numeric factorisation 10.0 s with AMD, 5.1 s with the nested dissection, the factor 0.98 against 0.86 GB;
#: below it the AMD ordering of the shipped scenes' meshes (30,000 unknowns) is kept as it was
ND_DOFS = 150_000


class Factor:
    """Sparse Cholesky factorisation (CHOLMOD, supernodal, via ``cvxopt``) of symmetric positive definite
    matrices on one :class:`~morphsim.sim.terms.assembly.HessianPattern`: the symbolic analysis is done at the
    first :meth:`factor` and reused by every later one.  ``factor(data)`` returns False when the matrix is
    not positive definite.  The fill-reducing ordering is CHOLMOD's own (AMD; cvxopt's CHOLMOD has no METIS)
    below ``ND_DOFS`` unknowns, and from there on a nested dissection of the vertex graph (METIS, through
    ``pymetis``), each vertex's three coordinates kept together."""

    def __init__(self, pattern):
        from cvxopt import matrix, spmatrix

        self._matrix = matrix
        n3 = pattern.n3
        rows = pattern.entry_rows()
        # the lower triangle in CHOLMOD's storage order (compressed columns, rows ascending): a symmetric CSR row r
        # is column r, and its entries of column index c >= r, in order, are that column's rows (checked against
        # cvxopt's own ordering in tests/test_finish.py)
        self._lower = pattern.indices >= rows               # which CSR values are the lower triangle's (a byte each)
        low = np.flatnonzero(self._lower)
        self._nlow = len(low)
        self._A = spmatrix(matrix(1.0, (len(low), 1)), matrix(pattern.indices[low].astype(np.intp)),
                           matrix(rows[low].astype(np.intp)), (n3, n3))
        self._diag = np.searchsorted(low, pattern.diag)     # the diagonal entries' places among the values
        del low, rows
        self._F = None
        self._perm = vertex_nested_dissection(pattern) if n3 >= ND_DOFS else None
        self.ready = False                          # holds a numeric factorisation of a positive definite matrix

    def factor(self, data: np.ndarray, shift: Optional[np.ndarray] = None) -> bool:
        """Factorise the matrix of CSR values ``data`` on the pattern, plus ``shift`` (3n,) on its diagonal
        where given (``data`` is not modified); False where it is not positive definite."""
        self.load(data, shift)
        return self.numeric()

    def load(self, data, shift: Optional[np.ndarray] = None) -> None:
        """Copy the CSR values ``data`` (plus ``shift`` on the diagonal) into the matrix to factorise.  ``data``
        may be a list holding the values: they are taken out of it and, held nowhere else, freed before the
        copy into cvxopt."""
        values = self._matrix(0.0, (self._nlow, 1))
        V = np.asarray(memoryview(values)).reshape(-1)     # a NumPy view of the values cvxopt copies in
        arr = data.pop() if isinstance(data, list) else data
        np.compress(self._lower, arr, out=V)
        del arr
        if shift is not None:
            V[self._diag] += shift
        self._A.V = values

    def add_to_diagonal(self, delta: np.ndarray) -> None:
        """Add ``delta`` (3n,) to the diagonal of the matrix to factorise."""
        V = np.array(self._A.V, dtype=float).reshape(-1)
        V[self._diag] += delta
        self._A.V = self._matrix(V)

    def numeric(self) -> bool:
        """Factorise the loaded matrix (the symbolic analysis at the first call); False where it is not
        positive definite."""
        from cvxopt import cholmod

        opts = dict(cholmod.options)
        cholmod.options["supernodal"] = 2          # CHOLMOD_SUPERNODAL
        cholmod.options["print"] = 0
        if self._perm is not None:
            # the nested dissection only: CHOLMOD's default also orders by AMD to keep the sparser factor, which
            # here was never AMD's and cost half the analysis (a million triangles: 6.8 against 3.1 s)
            cholmod.options["nmethods"] = 1
        try:
            if self._F is None:
                self._F = (cholmod.symbolic(self._A, uplo="L") if self._perm is None else
                           cholmod.symbolic(self._A, p=self._matrix(self._perm), uplo="L"))
            with quiet_fds():                      # CHOLMOD warns on stderr before raising for an indefinite matrix
                cholmod.numeric(self._A, self._F)
            self.ready = True
            return True
        except ArithmeticError:
            self.ready = False
            return False
        finally:
            cholmod.options.clear()
            cholmod.options.update(opts)

    def solve(self, b: np.ndarray) -> np.ndarray:
        from cvxopt import cholmod

        B = self._matrix(np.array(b, dtype=float))
        cholmod.solve(self._F, B)
        return np.array(B, dtype=float).ravel()


def vertex_nested_dissection(pattern) -> np.ndarray:
    """A fill-reducing ordering of ``pattern``'s 3n unknowns (a permutation, C long): METIS's nested dissection
    of the graph of its vertex blocks (two vertices joined where a term couples them), each vertex's three
    coordinates in a row."""
    import pymetis

    n = pattern.n3 // 3
    rows = pattern.entry_rows()
    sel = (rows % 3 == 0) & (pattern.indices % 3 == 0)      # one entry per block (i, j): row 3 i, column 3 j
    i, j = rows[sel] // 3, pattern.indices[sel] // 3       # sorted by i (CSR rows)
    del rows, sel
    keep = i != j
    adj_ptr = np.concatenate([[0], np.cumsum(np.bincount(i[keep], minlength=n))]).astype(np.int32)
    perm, _ = pymetis.nested_dissection(adjacency=pymetis.CSRAdjacency(adj_ptr, j[keep].astype(np.int32)))
    perm = np.asarray(perm).astype(np.intp)          # 'l', the C long cvxopt reads (pymetis gives 'q')
    return (3 * perm[:, None] + np.arange(3, dtype=np.intp)).reshape(-1)
