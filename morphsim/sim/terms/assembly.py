"""Sums of the energy terms over a model: total energy, gradient (n, 3) and the sparse Hessian.

The Hessian's sparsity pattern is fixed by the mesh, so :class:`HessianPattern` computes once where each
element entry lands in the CSR data array; assembling is then one ``bincount`` per call.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from morphsim.sim.terms import REGISTRY, active

__all__ = ["energy", "element_energies", "per_triangle_energies", "gradient", "HessianPattern"]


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


#: element slots from which the pattern stores them as int32 (about 130,000 triangles)
SLOT_INT32_ENTRIES = 30_000_000


class HessianPattern:
    """The CSR pattern of the assembled Hessian (3n x 3n, dof ``3 i + d``) of ``model``'s terms."""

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
        # CSR over dofs: row 3 bi + d holds blocks of row bi, sorted by bj, three entries per block
        counts = np.bincount(bi, minlength=n)                     # blocks per vertex row
        bptr = np.concatenate([[0], np.cumsum(counts)])
        pos_in_row = np.arange(nb) - bptr[bi]                     # block rank inside its row (bj sorted)
        row_len = 3 * counts
        self.indptr = np.concatenate([[0], np.cumsum(np.repeat(row_len, 3))]).astype(np.int32)
        # slot of entry (block b, d, e): row 3 bi + d, column 3 bj + e
        d = np.arange(3)[None, :, None]
        e = np.arange(3)[None, None, :]
        entry = (self.indptr[3 * bi[:, None, None] + d] + 3 * pos_in_row[:, None, None] + e).reshape(-1)
        self.indices = np.empty(9 * nb, np.int32)
        self.indices[entry] = (3 * bj[:, None, None] + e + 0 * d).reshape(-1)
        del entry, pos_in_row
        # element entries (k, c, 3, c, 3) -> slots, written in place: the slot of (element k, corner a, d,
        # corner b, e) is the start of row 3 v_a + d plus 3 times the rank of block (v_a, v_b) in its block
        # row, plus e.  The slots are the pattern's largest array (144 per hinge): int32 from
        # SLOT_INT32_ENTRIES on (at a million triangles 1.2 GB instead of 2.4), the native index below (NumPy's
        # bincount converts int32 first: 29 against 20 ms for 4.2M entries, AMD EPYC)
        total = sum(k * c * c * 9 for k, c in (el.shape for el in els))
        self.slot = np.empty(total, np.int32 if total >= SLOT_INT32_ENTRIES else np.intp)
        self.offsets = {}                                         # term name -> start of its entries in slot
        off = pos = 0
        for t, el in zip(self.terms, els):
            k, c = el.shape
            self.offsets[_name(t)] = pos
            rank = bslot[off:off + k * c * c].reshape(k, c, c) - bptr[el][:, :, None]
            off += k * c * c
            row0 = self.indptr[3 * el[:, :, None] + np.arange(3)]            # (k, a, d): start of row 3 v_a + d
            out = self.slot[pos:pos + k * c * c * 9].reshape(k, c, 3, c, 3)
            np.add(row0[:, :, :, None, None], 3 * rank[:, :, None, :, None], out=out, casting="unsafe")
            out += np.arange(3, dtype=out.dtype)
            pos += k * c * c * 9
            del rank, row0
        self.diag = self._diag(bi, bj, bptr)                      # slot of dof (3 i + d, 3 i + d)
        self.n3 = n3
        self._kernels = None

    def _diag(self, bi, bj, bptr):
        sel = np.nonzero(bi == bj)[0]                             # one diagonal block per vertex, rows in order
        i = bi[sel]
        dd = np.arange(3)
        return (self.indptr[3 * i[:, None] + dd] + 3 * (sel - bptr[i])[:, None] + dd).reshape(-1)

    def data(self, x, s, project=True, compiled=False) -> np.ndarray:
        """CSR values of the summed element Hessians at ``x`` (projected per element when asked).
        ``compiled``: the springs and hinge Hessians from the Warp kernels of :mod:`.compiled` (same
        formulas; exact Hessians only), the other terms from NumPy."""
        from morphsim.sim.terms import compiled as cmp
        out = np.zeros(len(self.indices))
        for t in self.terms:
            if compiled and not project and cmp.available(_name(t)):
                if self._kernels is None:
                    self._kernels = cmp.HessianKernels(self.model, self.slot, self.offsets)
                self._kernels.add(_name(t), x, s, out)
            else:
                a = self.offsets[_name(t)]
                vals = t.hessian(self.model, x, s, project=project).reshape(-1)
                out += np.bincount(self.slot[a:a + len(vals)], weights=vals, minlength=len(self.indices))
        return out

    def add_triangle_blocks(self, out: np.ndarray, blocks: np.ndarray):
        """Add per-triangle blocks (m, 3, 3, 3, 3) in (corner a, d, corner b, e) order, on the model's
        triangles, into the CSR values ``out`` (the stretch term's slots: its elements are the triangles)."""
        t = next(t for t in self.terms if t.ROLE == "stretch")
        a = self.offsets[_name(t)]
        vals = np.asarray(blocks).reshape(-1)
        out += np.bincount(self.slot[a:a + len(vals)], weights=vals, minlength=len(self.indices))

    def matrix(self, data) -> sp.csr_matrix:
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n3, self.n3))
