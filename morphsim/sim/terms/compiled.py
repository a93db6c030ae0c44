"""Compiled (NVIDIA Warp, float64, CPU) element Hessians of the springs, the hinges and the neo-Hookean and
StVK membranes, scattered straight into the CSR data of :class:`morphsim.sim.terms.assembly.HessianPattern`.

The NumPy functions in ``springs.py``, ``hinge.py``, ``neo_hookean.py`` and ``stvk.py`` are the definition
and the test oracle (checked against finite differences in ``tests/test_terms.py``); these kernels are the
same formulas, block by block, for the finisher, whose iterations they dominated (measured on spirals.yaml,
20k triangles, Intel Xeon 2 cores: the NumPy exact Hessian 0.22-0.27 s per assembly, these kernels: see
``tools/finish_benchmark.py`` / README).  ``tests/test_finish.py`` compares both assemblies entry by entry.

* Springs (per triangle edge ``k``: ``T[k] -> T[k+1]``): ``K = c / L^2 u u^T + c (l / L - 1) / (L l)
  (I - u u^T)`` placed as ``[[K, -K], [-K, K]]`` on the edge's corners.
* Hinges: ``2 w (grad theta grad theta^T + (theta - thetabar) Hess theta)``.  Pass 1 (one thread per hinge and
  corner ``c``) writes the four 3 x 3 Jacobian blocks ``d g_i / d x_c`` of the angle gradient
  (``hinge.angle_hessian``'s term-by-term derivation); pass 2 (one thread per block ``(i, c)``)
  symmetrises them, adds the Gauss-Newton part and scatters.

* Neo-Hookean and StVK membranes (one thread per triangle): ``_membrane.corner_blocks``' closed form, which both
  laws share (derived in ``neo_hookean.py`` and ``stvk.py``), corner block ``(a, b)`` =
  ``(C^T S C)_ab I + c (2 V_a V_b^T + V_b V_a^T + (C^T G C)_ab Q)``, unprojected only (the projected membrane of
  the ``convex`` modification needs the 6 x 6 eigenvalues: NumPy).  Where it replaced the NumPy
  Hessian, a million-triangle assembly no longer holds the (m, 9, 9) element matrices and their int64 slots
  (0.65 GB each, plus the temporaries).  Measured (AMD EPYC, 2 cores; docs/thin_sheets.md, "Session 12"):
  the neo-Hookean cone's whole assembly at 20k / 200k triangles 0.155 / 1.93 s with the NumPy membrane Hessian,
  0.067 / 0.74 s with this kernel; at a million triangles (h 0.01, edge 0.0028) Newton's Hessian time 125 -> 43 s
  and the run's peak 8.87 -> 8.18 GB.

Warp's CPU backend runs a kernel on one thread, so the scatter's ``atomic_add`` is a plain, ordered add
(deterministic).
"""
# no ``from __future__ import annotations``: Warp evaluates the annotations
from typing import Any

import numpy as np

__all__ = ["COMPILED", "available", "HessianKernels"]

_K = {}


#: hinges whose angle gradients and their Jacobians are held at once (4 vectors and 16 blocks of 3 x 3 float64
#: each: 43 MB; all of a million-triangle mesh's 1.5M hinges took 1.9 GB, 131,072 of them 0.16 GB; the Hessian
#: took the same time, 3.3 s)
HINGE_CHUNK = 32_768

#: the terms with a compiled Hessian here (the others assemble their NumPy Hessian)
COMPILED = ("springs", "hinge", "neo_hookean", "stvk")

#: the membrane laws of the one membrane kernel (its ``law`` argument)
MEMBRANE_LAW = {"neo_hookean": 0, "stvk": 1}

#: the terms whose compiled Hessian has no ``convex`` (positive semi-definite) form here
EXACT_ONLY = tuple(MEMBRANE_LAW)


def available(term_name: str, convex: bool = False) -> bool:
    """Whether term ``term_name`` has a compiled Hessian in this module (``convex``: its positive semi-definite
    modification, :meth:`HessianKernels.add`'s ``project``)."""
    return term_name in COMPILED and not (convex and term_name in EXACT_ONLY)


def _build():
    if _K:
        return _K
    from kernels.quiet import init_warp

    wp = init_warp()
    module = "morphsim_terms_hessian_f64"
    wp.set_module_options({"enable_backward": False}, module)
    f64 = wp.float64
    vec3 = wp.types.vector(3, f64)
    mat22 = wp.types.matrix((2, 2), f64)
    mat33 = wp.types.matrix((3, 3), f64)
    func = wp.func(module=module)
    kernel = wp.kernel(module=module)

    @func
    def add_block(data: wp.array(dtype=f64), block: wp.array(dtype=wp.int32), row_len: wp.array(dtype=wp.int32),
                  b: int, va: int, B: mat33, sign: f64):
        # entry (d, e) of element block b (whose rows are vertex va's) sits at block[b] + d row_len[va] + e
        s0 = block[b]
        rl = row_len[va]
        for d in range(3):
            for e in range(3):
                wp.atomic_add(data, s0 + d * rl + e, sign * B[d, e])

    @kernel
    def springs_hessian(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i), L: wp.array2d(dtype=f64),
                        spring_c: wp.array(dtype=f64), block: wp.array(dtype=wp.int32),
                        row_len: wp.array(dtype=wp.int32), offset: int, project: int, data: wp.array(dtype=f64)):
        t, k = wp.tid()
        a = k
        b = (k + 1) % 3
        ev = x[T[t][b]] - x[T[t][a]]
        l = wp.length(ev)
        u = ev / l
        Lk = L[t, k]
        c = spring_c[t]
        axial = c / (Lk * Lk)
        trans = c * (l / Lk - f64(1.0)) / (Lk * l)
        if project != 0:                           # the element Hessian's projection to PSD (springs.hessian)
            trans = wp.max(trans, f64(0.0))
        uu = wp.outer(u, u)
        K = axial * uu + trans * (wp.identity(n=3, dtype=f64) - uu)
        # element blocks (t, corner a, corner b): 3 x 3
        base = offset + t * 9
        va = T[t][a]
        vb = T[t][b]
        add_block(data, block, row_len, base + 3 * a + a, va, K, f64(1.0))
        add_block(data, block, row_len, base + 3 * b + b, vb, K, f64(1.0))
        add_block(data, block, row_len, base + 3 * a + b, va, K, f64(-1.0))
        add_block(data, block, row_len, base + 3 * b + a, vb, K, f64(-1.0))

    @func
    def select4(c: int, v0: Any, v1: Any, v2: Any, v3: Any):
        # the argument of corner c (one generic function for vectors and matrices)
        r = v3
        if c == 0:
            r = v0
        elif c == 1:
            r = v1
        elif c == 2:
            r = v2
        return r

    @kernel
    def hinge_jacobian(x: wp.array(dtype=vec3), hinges: wp.array(dtype=wp.vec4i), h0: int,
                       jac: wp.array3d(dtype=mat33), grad: wp.array2d(dtype=vec3), theta_out: wp.array(dtype=f64)):
        # jac[j, i, c] = d g_i / d x_c of hinge h = h0 + j (rows: components of g_i, columns: coordinates of x_c);
        # grad[j, i] = g_i, theta_out[j]: its angle
        j, c = wp.tid()
        h = h0 + j
        q = hinges[h]
        x0 = x[q[0]]
        x1 = x[q[1]]
        x2 = x[q[2]]
        x3 = x[q[3]]
        e = x1 - x0
        le2 = wp.dot(e, e)
        le = wp.sqrt(le2)
        a = x2 - x0
        b = x3 - x1
        cc = x3 - x0
        N1 = wp.cross(e, a)
        N2 = wp.cross(x0 - x1, b)
        n1sq = wp.dot(N1, N1)
        n2sq = wp.dot(N2, N2)
        g2 = -(le / n1sq) * N1
        g3 = -(le / n2sq) * N2
        a2 = wp.dot(a, e) / le2
        a3 = wp.dot(cc, e) / le2
        one = f64(1.0)
        if c == 0:
            theta_out[j] = wp.atan2(wp.dot(wp.cross(N1, N2), e) / le, wp.dot(N1, N2))
            grad[j, 0] = -(one - a2) * g2 - (one - a3) * g3
            grad[j, 1] = -a2 * g2 - a3 * g3
            grad[j, 2] = g2
            grad[j, 3] = g3
        Se = wp.skew(e)
        Sa = wp.skew(a)
        Sb = wp.skew(b)
        Z = mat33()
        zv = vec3()
        dN1 = select4(c, Sa - Se, -Sa, Se, Z)
        dN2 = select4(c, -Sb, Sb + Se, Z, -Se)
        ehat = e / le
        dle = select4(c, -ehat, ehat, zv, zv)
        I = wp.identity(n=3, dtype=f64)
        P1 = (I - (f64(2.0) / n1sq) * wp.outer(N1, N1)) / n1sq
        P2 = (I - (f64(2.0) / n2sq) * wp.outer(N2, N2)) / n2sq
        u1 = N1 / n1sq
        u2 = N2 / n2sq
        dg2 = -wp.outer(u1, dle) - le * (P1 * dN1)
        dg3 = -wp.outer(u2, dle) - le * (P2 * dN2)
        inv = one / le2
        da2 = select4(c, (-e - a) * inv + (f64(2.0) * a2 * inv) * e, a * inv - (f64(2.0) * a2 * inv) * e,
                            e * inv, zv)
        da3 = select4(c, (-e - cc) * inv + (f64(2.0) * a3 * inv) * e, cc * inv - (f64(2.0) * a3 * inv) * e,
                            zv, e * inv)
        jac[j, 0, c] = wp.outer(g2, da2) - (one - a2) * dg2 + wp.outer(g3, da3) - (one - a3) * dg3
        jac[j, 1, c] = -wp.outer(g2, da2) - a2 * dg2 - wp.outer(g3, da3) - a3 * dg3
        jac[j, 2, c] = dg2
        jac[j, 3, c] = dg3

    @kernel
    def hinge_scatter(jac: wp.array3d(dtype=mat33), grad: wp.array2d(dtype=vec3), theta: wp.array(dtype=f64),
                      w: wp.array(dtype=f64), rest: wp.array(dtype=f64), hinges: wp.array(dtype=wp.vec4i),
                      block: wp.array(dtype=wp.int32), row_len: wp.array(dtype=wp.int32), offset: int,
                      h0: int, gauss_newton: int, data: wp.array(dtype=f64)):
        j, i, c = wp.tid()
        h = h0 + j
        th = theta[j] - rest[h]                    # theta minus the rest angle
        if gauss_newton != 0:                      # the first part only (hinge.hessian's gauss_newton)
            th = f64(0.0)
        B = f64(2.0) * w[h] * (wp.outer(grad[j, i], grad[j, c])
                               + (f64(0.5) * th) * (jac[j, i, c] + wp.transpose(jac[j, c, i])))
        # element blocks (h, corner i, corner c): 4 x 4
        add_block(data, block, row_len, offset + h * 16 + 4 * i + c, hinges[h][i], B, f64(1.0))

    @kernel
    def membrane_hessian(x: wp.array(dtype=vec3), T: wp.array(dtype=wp.vec3i), Dinv: wp.array(dtype=mat22),
                         l2m: wp.array(dtype=mat33), L: wp.array2d(dtype=f64), k_t: wp.array(dtype=f64), law: int,
                         block: wp.array(dtype=wp.int32), row_len: wp.array(dtype=wp.int32), offset: int,
                         data: wp.array(dtype=f64)):
        # _membrane.corner_blocks' form, one triangle a thread; law 0: neo-Hookean (S = k (B - phi g^-1),
        # G = g^-1, c = k phi), 1: StVK (S = 2 k (tr(M) B + B Eg B), G = B, c = k)
        t = wp.tid()
        tri = T[t]
        e1 = x[tri[1]] - x[tri[0]]
        e2 = x[tri[2]] - x[tri[0]]
        D = Dinv[t]
        f0 = e1 * D[0, 0] + e2 * D[1, 0]          # the columns of F = [e1, e2] Dinv
        f1 = e1 * D[0, 1] + e2 * D[1, 1]
        g00 = wp.dot(f0, f0)
        g01 = wp.dot(f0, f1)
        g11 = wp.dot(f1, f1)
        Lt = vec3(L[t, 0] * L[t, 0], L[t, 1] * L[t, 1], L[t, 2] * L[t, 2])
        a = l2m[t] * Lt                                                               # (abar11, abar12, abar22)
        deta = a[0] * a[2] - a[1] * a[1]
        B = mat22(a[2] / deta, -a[1] / deta, -a[1] / deta, a[0] / deta)              # abar^-1
        k = k_t[t]
        S = mat22()
        G = B
        c = k
        if law == 0:
            detg = g00 * g11 - g01 * g01
            G = mat22(g11 / detg, -g01 / detg, -g01 / detg, g00 / detg)               # g^-1
            phi = deta / detg
            S = k * (B - phi * G)
            c = k * phi
        else:
            Eg = f64(0.5) * mat22(g00 - a[0], g01 - a[1], g01 - a[1], g11 - a[2])    # Green strain
            M = B * Eg
            S = (f64(2.0) * k) * ((M[0, 0] + M[1, 1]) * B + B * Eg * B)
        w0 = f0 * G[0, 0] + f1 * G[1, 0]           # the columns of W = F G
        w1 = f0 * G[0, 1] + f1 * G[1, 1]
        Q = wp.outer(w0, f0) + wp.outer(w1, f1)    # F G F^T
        Q = f64(0.5) * (Q + wp.transpose(Q))
        # C[p, corner] = (-(D0p + D1p), D0p, D1p)
        C0 = vec3(-(D[0, 0] + D[1, 0]), D[0, 0], D[1, 0])
        C1 = vec3(-(D[0, 1] + D[1, 1]), D[0, 1], D[1, 1])
        I = wp.identity(n=3, dtype=f64)
        base = offset + t * 9
        for ca in range(3):
            Va = w0 * C0[ca] + w1 * C1[ca]         # V[a, :] = sum_p C[p, a] W[:, p]
            for cb in range(ca, 3):
                Vb = w0 * C0[cb] + w1 * C1[cb]
                csc = (C0[ca] * (S[0, 0] * C0[cb] + S[0, 1] * C1[cb])
                       + C1[ca] * (S[1, 0] * C0[cb] + S[1, 1] * C1[cb]))
                cgc = (C0[ca] * (G[0, 0] * C0[cb] + G[0, 1] * C1[cb])
                       + C1[ca] * (G[1, 0] * C0[cb] + G[1, 1] * C1[cb]))
                Bk = csc * I + c * (f64(2.0) * wp.outer(Va, Vb) + wp.outer(Vb, Va) + cgc * Q)
                add_block(data, block, row_len, base + 3 * ca + cb, tri[ca], Bk, f64(1.0))
                if cb != ca:
                    add_block(data, block, row_len, base + 3 * cb + ca, tri[cb], wp.transpose(Bk), f64(1.0))

    _K.update(wp=wp, vec3=vec3, mat22=mat22, mat33=mat33, springs=springs_hessian, jac=hinge_jacobian,
              scatter=hinge_scatter, membrane=membrane_hessian)
    return _K


class HessianKernels:
    """Per-model Warp arrays and the compiled assembly of the springs, hinge and membrane Hessians (CPU, float64).

    ``add(name, x, s, data)`` adds term ``name``'s summed element Hessians at ``x`` into the CSR values
    ``data`` (NumPy, float64, modified in place); ``block``, ``row_len`` and ``offsets`` are the pattern's
    (:class:`~morphsim.sim.terms.assembly.HessianPattern`: the CSR position of each element block's first
    entry, the entries per row of each vertex, each term's first block)."""

    def __init__(self, model, block: np.ndarray, row_len: np.ndarray, offsets: dict):
        K = _build()
        wp = K["wp"]
        self.K, self.wp, self.model, self.offsets = K, wp, model, offsets
        self.dev = "cpu"
        # the pattern's arrays as they are (int32: on the CPU the Warp arrays alias them); ``self._keep`` keeps
        # the NumPy arrays alive
        self._keep = (np.ascontiguousarray(block, dtype=np.int32), np.ascontiguousarray(row_len, dtype=np.int32))
        self.block = wp.array(self._keep[0], dtype=wp.int32, device=self.dev, copy=False)
        self.row_len = wp.array(self._keep[1], dtype=wp.int32, device=self.dev, copy=False)
        self.T = wp.array(model.T.astype(np.int32), dtype=wp.vec3i, device=self.dev)
        self.hinges = wp.array(model.hinges.astype(np.int32), dtype=wp.vec4i, device=self.dev)
        chunk = min(len(model.hinges), HINGE_CHUNK)
        self.jac = wp.zeros((chunk, 4, 4), dtype=K["mat33"], device=self.dev)
        self.grad = wp.zeros((chunk, 4), dtype=K["vec3"], device=self.dev)
        self.theta = wp.zeros(chunk, dtype=wp.float64, device=self.dev)
        self._membrane = None

    def add(self, name: str, x: np.ndarray, s: float, data: np.ndarray, project: bool = False) -> None:
        """Add term ``name``'s element Hessians at ``x`` into ``data``; ``project``: the springs' projected to
        positive semi-definite (their compressive transverse stiffness dropped), the hinges' Gauss-Newton part
        (the modified Hessian of :meth:`~morphsim.sim.terms.assembly.HessianPattern.data`'s ``convex``)."""
        wp, K, m = self.wp, self.K, self.model
        xa = wp.array(np.ascontiguousarray(x, dtype=np.float64), dtype=K["vec3"], device=self.dev)
        out = wp.array(data, dtype=wp.float64, device=self.dev, copy=False)     # aliases data on the CPU
        if name == "springs":
            L = wp.array(np.ascontiguousarray(m.rest_lengths(s), dtype=np.float64), dtype=wp.float64, device=self.dev)
            c = wp.array(np.ascontiguousarray(m.spring_c, dtype=np.float64), dtype=wp.float64, device=self.dev)
            wp.launch(K["springs"], dim=(len(m.T), 3), inputs=[xa, self.T, L, c, self.block, self.row_len, self.offsets[name], int(project), out],
                      device=self.dev)
        elif name == "hinge":                    # ``project``: the Gauss-Newton part (hinge.hessian's gauss_newton)
            nh = len(m.hinges)
            w = wp.array(np.ascontiguousarray(m.hinge_weights(s), dtype=np.float64), dtype=wp.float64, device=self.dev)
            rest = wp.array(np.ascontiguousarray(m.hinge_rest_angles(s), dtype=np.float64), dtype=wp.float64,
                            device=self.dev)
            for h0 in range(0, nh, HINGE_CHUNK):     # hinges in order, a chunk at a time (the same sums)
                k = min(HINGE_CHUNK, nh - h0)
                wp.launch(K["jac"], dim=(k, 4), inputs=[xa, self.hinges, h0, self.jac, self.grad, self.theta],
                          device=self.dev)
                wp.launch(K["scatter"], dim=(k, 4, 4),
                          inputs=[self.jac, self.grad, self.theta, w, rest, self.hinges, self.block, self.row_len,
                                  self.offsets[name], h0, int(project), out],
                          device=self.dev)
        elif name in MEMBRANE_LAW and not project:
            L = wp.array(np.ascontiguousarray(m.rest_lengths(s), dtype=np.float64), dtype=wp.float64, device=self.dev)
            if self._membrane is None:           # the per-triangle constants, made once
                self._membrane = (
                    wp.array(np.ascontiguousarray(m.Dinv, dtype=np.float64), dtype=K["mat22"], device=self.dev),
                    wp.array(np.ascontiguousarray(m.len2metric, dtype=np.float64), dtype=K["mat33"], device=self.dev),
                    wp.array(np.ascontiguousarray(m.membrane_stiffness(), dtype=np.float64), dtype=wp.float64,
                             device=self.dev))
            Dinv, l2m, k_t = self._membrane
            wp.launch(K["membrane"], dim=len(m.T),
                      inputs=[xa, self.T, Dinv, l2m, L, k_t, MEMBRANE_LAW[name], self.block, self.row_len,
                              self.offsets[name], out],
                      device=self.dev)
        else:
            raise ValueError(f"no compiled Hessian for term {name!r}" + (" (convex)" if project else ""))
        wp.synchronize_device(self.dev)
