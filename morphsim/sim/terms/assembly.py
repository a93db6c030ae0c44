"""Sums of the energy terms over a model: total energy, gradient (n, 3) and the sparse Hessian.

The Hessian's sparsity pattern is fixed by the mesh, so :class:`HessianPattern` computes once where each
element entry lands in the CSR data array; assembling is then one ``bincount`` per term (per
``SCATTER_CHUNK`` elements on large meshes), or the compiled kernels of :mod:`.compiled`.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
import scipy.sparse as sp

from morphsim.sim.terms import REGISTRY, active

__all__ = ["energy", "element_energies", "per_triangle_energies", "gradient", "HessianPattern", "SCATTER_CHUNK"]

#: elements whose NumPy element Hessians are scattered into the CSR values at once: their int64 slots take 81
#: entries a triangle (a million triangles at once: 0.65 GB, and as much again while they are made); every mesh
#: up to this size is one chunk, the single ``bincount`` it always was
SCATTER_CHUNK = 131_072


def _name(term) -> str:
    return term.__name__.rsplit(".", 1)[-1]


def element_energies(model, x, s):
    """``{term name: per-element energies}`` for the terms the model uses."""
    return {_name(t): t.energy(model, x, s) for t in active(model)}


def per_triangle_energies(model, x, s):
    """``(stretch (m,), bend (m,))`` per triangle: the membrane terms' own per-triangle energies, and each
    hinge's bending energy split half to each of its two triangles (``model.hinge_tris``)."""
    stretch = np.zeros(model.n_triangles)
    bend = np.zeros(model.n_triangles)
    for name, e in element_energies(model, x, s).items():
        if REGISTRY[name].ROLE == "bend":
            bend += np.bincount(model.hinge_tris.reshape(-1), weights=np.repeat(0.5 * e, 2),
                                minlength=model.n_triangles)
        else:
            stretch += e
    return stretch, bend


def energy(model, x, s) -> float:
    return float(sum(np.sum(e) for e in element_energies(model, x, s).values()))


def gradient(model, x, s, role=None) -> np.ndarray:
    """(n, 3) ``dE/dx`` (the force is its negative) of the model's terms (of ``role``, "stretch" or
    "bend", when given)."""
    g = np.zeros((model.n_vertices, 3))
    for t in active(model):
        if role is not None and t.ROLE != role:
            continue
        el = t.elements(model)
        gr = t.gradient(model, x, s)
        for d in range(3):
            g[:, d] += np.bincount(el.reshape(-1), weights=gr[..., d].reshape(-1), minlength=model.n_vertices)
    return g


class HessianPattern:
    """The CSR pattern of the assembled Hessian (3n x 3n, dof ``3 i + d``) of ``model``'s terms.

    Where each element entry lands is stored per element block: ``block[offsets[term] + (k c + a) c + b]``
    is the CSR position of entry ``(d, e) = (0, 0)`` of block ``(a, b)`` (corners) of element ``k``, and entry
    ``(d, e)`` lands ``d row_len[v_a] + e`` further (``row_len[v]``: the entries of each of vertex ``v``'s
    three rows).  :meth:`slots` expands a term's entries."""

    def __init__(self, model):
        self.model = model
        self.terms = active(model)
        n = model.n_vertices
        n3 = 3 * n
        # vertex pairs of every element entry block, then the unique blocks (9 dof entries each)
        els = [t.elements(model).astype(np.int64) for t in self.terms]
        pairs = [(el[:, :, None] * n + el[:, None, :]).reshape(-1) for el in els]      # (k c c) in (a, b) order
        key = np.concatenate(pairs)
        ublocks, bslot = np.unique(key, return_inverse=True)
        del key, pairs
        bi, bj = ublocks // n, ublocks % n
        nb = len(ublocks)
        if 9 * nb >= 2 ** 31:
            raise ValueError(f"mesh: {model.n_triangles} triangles: the Hessian's {9 * nb} entries exceed the "
                             f"2^31 this solver indexes; use a coarser mesh.edge")
        # CSR over dofs: row 3 bi + d holds blocks of row bi, sorted by bj, three entries per block
        counts = np.bincount(bi, minlength=n)                     # blocks per vertex row
        bptr = np.concatenate([[0], np.cumsum(counts)])
        pos_in_row = np.arange(nb) - bptr[bi]                     # block rank inside its row (bj sorted)
        row_len = 3 * counts
        self.row_len = row_len.astype(np.int32)
        self.indptr = np.concatenate([[0], np.cumsum(np.repeat(row_len, 3))]).astype(np.int32)
        # slot of entry (block b, d, e): row 3 bi + d, column 3 bj + e
        d = np.arange(3)[None, :, None]
        e = np.arange(3)[None, None, :]
        entry = (self.indptr[3 * bi[:, None, None] + d] + 3 * pos_in_row[:, None, None] + e).reshape(-1)
        self.indices = np.empty(9 * nb, np.int32)
        self.indices[entry] = (3 * bj[:, None, None] + e + 0 * d).reshape(-1)
        del entry, pos_in_row
        # element blocks -> the CSR position of their (0, 0) entry: the start of row 3 v_a plus 3 times the rank
        # of block (v_a, v_b) in its block row.  Per block, not per entry: a ninth of the int32 (at a million
        # triangles 0.13 GB instead of 1.2)
        self.block = np.empty(len(bslot), np.int32)
        self.offsets = {}                                         # term name -> start of its blocks in block
        off = 0
        for t, el in zip(self.terms, els):
            k, c = el.shape
            self.offsets[_name(t)] = off
            rank = bslot[off:off + k * c * c].reshape(k, c, c) - bptr[el][:, :, None]
            self.block[off:off + k * c * c] = (self.indptr[3 * el][:, :, None] + 3 * rank).reshape(-1)
            off += k * c * c
            del rank
        del bslot
        self.diag = self._diag(bi, bj, bptr)                      # slot of dof (3 i + d, 3 i + d)
        self.n3 = n3
        self._kernels = None

    def slots(self, term, lo: int = 0, hi: Optional[int] = None) -> np.ndarray:
        """The CSR positions of ``term``'s element entries, ``(k, a, d, b, e)`` order flattened (intp); of its
        elements ``lo:hi`` where given."""
        el = term.elements(self.model)[lo:hi]
        k, c = el.shape
        a = self.offsets[_name(term)] + lo * c * c
        blk = self.block[a:a + k * c * c].reshape(k, c, 1, c, 1).astype(np.intp)
        return (blk + self.row_len[el][:, :, None, None, None] * np.arange(3)[:, None, None]
                + np.arange(3)).reshape(-1)

    def _diag(self, bi, bj, bptr):
        sel = np.nonzero(bi == bj)[0]                             # one diagonal block per vertex, rows in order
        i = bi[sel]
        dd = np.arange(3)
        return (self.indptr[3 * i[:, None] + dd] + 3 * (sel - bptr[i])[:, None] + dd).reshape(-1)

    def data(self, x, s, project=True, compiled=False, convex=False) -> np.ndarray:
        """CSR values of the summed element Hessians at ``x`` (projected per element to positive semi-definite
        when asked).  ``convex``: a positive semi-definite modification of the exact Hessian, the membrane
        terms' element Hessians projected and the bending terms' Gauss-Newton part only (the modified Newton
        steps of large meshes).  ``compiled``: the springs, hinge and membrane (neo-Hookean, StVK) Hessians from the Warp
        kernels of :mod:`.compiled` (same formulas; ``convex`` too, except the membranes'), the other terms from
        NumPy."""
        from morphsim.sim.terms import compiled as cmp
        out = np.zeros(len(self.indices))
        for t in self.terms:
            name = _name(t)
            if compiled and not project and cmp.available(name, convex):
                if self._kernels is None:
                    self._kernels = cmp.HessianKernels(self.model, self.block, self.row_len, self.offsets)
                self._kernels.add(name, x, s, out, project=convex)
            else:
                if convex and t.ROLE == "bend":
                    vals = t.hessian(self.model, x, s, gauss_newton=True)
                else:
                    vals = t.hessian(self.model, x, s, project=project or convex)
                self._scatter(t, vals, out)
        return out

    def _scatter(self, term, vals, out) -> None:
        """Add ``term``'s element Hessians ``vals`` (one row of entries per element) into the CSR values ``out``,
        ``SCATTER_CHUNK`` elements at a time (one chunk: the single ``bincount`` of all entries in order)."""
        k = len(term.elements(self.model))
        vals = np.asarray(vals).reshape(k, -1)
        for lo in range(0, k, SCATTER_CHUNK):
            hi = min(k, lo + SCATTER_CHUNK)
            out += np.bincount(self.slots(term, lo, hi), weights=vals[lo:hi].reshape(-1), minlength=len(self.indices))

    def entry_rows(self) -> np.ndarray:
        """The CSR row (dof) of each stored entry (int32, like ``indices``)."""
        return np.repeat(np.arange(self.n3, dtype=np.int32), np.diff(self.indptr))

    def release_kernels(self) -> None:
        """Drop the compiled-Hessian arrays (made again at the next compiled :meth:`data`)."""
        self._kernels = None

    def add_triangle_blocks(self, out: np.ndarray, blocks: np.ndarray):
        """Add per-triangle blocks (m, 3, 3, 3, 3) in (corner a, d, corner b, e) order, on the model's
        triangles, into the CSR values ``out`` (the stretch term's slots: its elements are the triangles)."""
        t = next(t for t in self.terms if t.ROLE == "stretch")
        self._scatter(t, blocks, out)

    def matrix(self, data) -> sp.csr_matrix:
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n3, self.n3))
