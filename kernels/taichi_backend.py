"""Taichi backend of the shell forces and the damped step (interface: ``kernels/__init__.py``).

The energy is the one of ``morphsim/sim/model.py``; ``morphsim/sim/reference.py`` is its NumPy twin and the
test oracle (its docstring has the hinge-angle sign and the gradient formulas used here).  The term
physics is in ``kernels/taichi/`` (one module per term, loaded by name; interface in
``kernels/taichi/__init__.py``); this module holds the drift, the gather, the kick and the statistics.

One ``step`` (drift-kick: ``x <- x + dt v``, ``f <- f(x, s)``, ``v <- (v + dt f / m) / (1 + gamma dt)``)
is one kernel launch with four parallel loops (Taichi runs them in order):

0. per vertex: the drift ``x <- x + dt v``;
1. per triangle: the three stretch corner forces into ``tri_f[3 t + k]`` (the model's stretch term,
   ``kernels/taichi/<model.stretch>.py``, so only that term is compiled);
2. per hinge (``kernels/taichi/hinge.py``): the four bending corner forces ``-2 w(s) theta dtheta/dx`` into ``hinge_f[4 e + j]``;
3. per block of ``block_dim`` vertices: gather the corners through the CSR maps (no float atomics),
   the damped kick ``v <- (v + dt f / m) / (1 + gamma dt)`` and
   the block's partial ``[kinetic, power, fnorm2, vnorm2, max |f_i|^2]`` (float64 in both precisions);
   a short serial pass then sums the blocks in a fixed order (deterministic statistics) straight into
   a NumPy array passed to the kernel.  On ``device="cuda"`` the vertex loop is one thread per vertex
   with global float64 reductions instead (not exercised by the CPU tests).

Notes on speed (Taichi 1.7 CPU): every parallel loop sets ``ti.loop_config(block_dim=...)`` -- with the
default, loops of ~10^4 items ran on one thread; a kernel's return value costs ~20 us per scalar in
Taichi's Python layer, so the statistics go out through an external array instead; Taichi's CPU code is
scalar SSE2 (generic x86-64 target), so the hinge loop (~150 flops, 5 divisions, an atan2) dominates.

``ti.init`` is global to the process: constructing a backend (re)initialises Taichi with its device,
precision and thread count, which frees the fields of every earlier instance; an earlier instance then
raises ``RuntimeError`` when used.  Kernels are cached on disk (``offline_cache=True``).

Throughput and compile times: ``python tools/benchmark.py``.
"""
# no ``from __future__ import annotations``: Taichi evaluates the annotations

import os

import numpy as np
import taichi as ti

from kernels import taichi as _terms
from kernels.taichi.hinge import fast_atan2  # noqa: F401  (re-exported: tests check it against arctan2)

__all__ = ["TaichiBackend"]

_PRECISIONS = {"f64": (ti.f64, np.float64), "f32": (ti.f32, np.float32)}
_GENERATION = [0]          # bumped at every ti.init: older backends are invalid

vec2 = ti.types.vector(2, ti.f64)
BEND = "hinge"          # the bending term (kernels/taichi/hinge.py), used by every model


@ti.data_oriented
class TaichiBackend:
    name = "taichi"

    def __init__(self, model, device: str = "cpu", precision: str = "f64", threads=None, block_dim: int = 256):
        if precision not in _PRECISIONS:
            raise ValueError(f"precision = {precision!r}: allowed 'f64' or 'f32'")
        if device not in ("cpu", "cuda"):
            raise ValueError(f"device = {device!r}: allowed 'cpu' or 'cuda'")
        self.device, self.precision = device, precision
        self.fp, self.np_fp = _PRECISIONS[precision]
        self.model = model
        kw = dict(arch=ti.cpu if device == "cpu" else ti.cuda, default_fp=self.fp, default_ip=ti.i32,
                  offline_cache=True, log_level=ti.WARN)
        if device == "cpu":
            kw["cpu_max_num_threads"] = int(threads) if threads else (os.cpu_count() or 1)
        ti.init(**kw)
        _GENERATION[0] += 1
        self._generation = _GENERATION[0]

        stretch_module = _terms.load(model.stretch, "triangle")       # ValueError for an unknown name
        self.block_dim = int(block_dim)
        n, m, H = model.n_vertices, model.n_triangles, len(model.hinges)
        self.n, self.m, self.H = n, m, max(H, 1)
        fp, F = self.fp, self.np_fp

        def field(shape, dtype=fp):
            return ti.field(dtype, shape=shape)

        def vfield(k, shape, dtype=fp):
            return ti.Vector.field(k, dtype, shape=shape)

        # state and buffers
        self.x, self.v, self.f, self.f_eval = (vfield(3, n) for _ in range(4))
        self.mass = field(n)
        self.f_ext, self.free = vfield(3, n), vfield(3, n)     # external forces; 1 free / 0 constrained per dof
        self.tri_f = vfield(3, 3 * m)
        self.hinge_f = vfield(3, 4 * self.H)
        self.stats = ti.field(ti.f64, shape=2)             # energies
        self.vblock = int(block_dim)
        self.n_vblocks = (n + self.vblock - 1) // self.vblock
        self.partial = ti.Vector.field(5, ti.f64, shape=self.n_vblocks)
        self.stats5 = ti.field(ti.f64, shape=5)
        # topology and gather maps
        self.T = vfield(3, m, ti.i32)
        self.hinges = vfield(4, self.H, ti.i32)
        self.tri_ptr, self.tri_idx = field(n + 1, ti.i32), field(3 * m, ti.i32)
        self.hinge_ptr, self.hinge_idx = field(n + 1, ti.i32), field(4 * self.H, ti.i32)

        self.T.from_numpy(np.ascontiguousarray(model.T, dtype=np.int32))
        self.mass.from_numpy(model.mass.astype(F))
        self.f_ext.from_numpy(np.ascontiguousarray(model.external_forces(), dtype=F))
        self.table_z, self.table_k = float(model.table_z), float(model.table_k)   # compile-time constants
        # the upper slide: its heights at s = 0 and 1 and its penalty (compile-time; its height per call from s)
        self.slide_z0, self.slide_z1, self.slide_k = float(model.slide_z0), float(model.slide_z1), float(model.slide_k)
        self.pressure = float(model.pressure)                 # compile-time: the pressure's gather branch
        self.experiment = (model.f_ext is not None or model.free is not None or bool(model.table_k)
                           or bool(model.slide_k) or bool(model.pressure))
        self.free.from_numpy(np.ascontiguousarray(model.free_dofs(), dtype=F))
        self.tri_ptr.from_numpy(model.tri_ptr.astype(np.int32))
        self.tri_idx.from_numpy(model.tri_idx.astype(np.int32))
        hp = model.hinge_ptr.astype(np.int32)
        self.hinge_ptr.from_numpy(hp)
        hinges = np.zeros((self.H, 4), np.int32)
        hidx = np.zeros(4 * self.H, np.int32)
        if H:
            hinges[:] = model.hinges
            hidx[:] = model.hinge_idx
        self.hinges.from_numpy(hinges)
        self.hinge_idx.from_numpy(hidx)
        self.n_hinges = H
        # the terms' own fields and element physics (kernels/taichi/<name>.py)
        self.stretch = stretch_module.Term(model, fp, F, self.x, self.T, self.tri_f)
        self.bend = _terms.load(BEND, "hinge").Term(model, fp, F, self.x, self.hinges, self.hinge_f)

    # ------------------------------------------------------------------------------ element physics
    @ti.func
    def _tri(self, t, s, want_energy: ti.template()):
        return self.stretch.corners(t, s, want_energy)

    @ti.func
    def _hinge(self, e, s, want_energy: ti.template()):
        return self.bend.corners(e, s, want_energy)

    @ti.func
    def _corner_pass(self, s):
        ti.loop_config(block_dim=self.block_dim)
        for t in range(self.m):
            self._tri(t, s, False)
        ti.loop_config(block_dim=self.block_dim)
        for e in range(self.n_hinges):
            self._hinge(e, s, False)

    @ti.func
    def _slide_z(self, s_):
        # the upper slide's height at actuation s (Model.slide_z)
        t = ti.min(ti.max(s_, 0.0), 1.0)
        return ti.cast((1.0 - t) * self.slide_z0 + t * self.slide_z1, self.fp)

    @ti.func
    def _gather(self, i, zs):
        # the elements' corner forces (plus, in an experiment, the external force, the table's k d^2
        # upwards at penetration d = max(0, table_z - z) and the upper slide's k d^2 downwards at
        # d = max(0, z - zs), times the free-dof mask: 0 for a constraint); a compile-time branch, so that
        # other models read none of those fields (as the Warp gather)
        acc = ti.Vector([0.0, 0.0, 0.0], dt=self.fp)
        if ti.static(self.experiment):
            d = ti.max(self.table_z - self.x[i][2], 0.0)
            u = ti.max(self.x[i][2] - zs, 0.0)
            acc = self.f_ext[i] + ti.Vector([0.0, 0.0, self.table_k * d * d - self.slide_k * u * u], dt=self.fp)
        for k in range(self.tri_ptr[i], self.tri_ptr[i + 1]):
            c = self.tri_idx[k]
            acc += self.tri_f[c]
            if ti.static(self.pressure != 0.0):
                # the pressure's p/6 x_a x x_b (corner j of triangle t: a, b the next two corners)
                t = c // 3
                j = c - 3 * t
                acc += (self.pressure / 6.0) * self.x[self.T[t][(j + 1) % 3]].cross(self.x[self.T[t][(j + 2) % 3]])
        for k in range(self.hinge_ptr[i], self.hinge_ptr[i + 1]):
            acc += self.hinge_f[self.hinge_idx[k]]
        if ti.static(self.experiment):
            acc = acc * self.free[i]
        return acc

    # ---------------------------------------------------------------------------------- kernels
    @ti.kernel
    def _k_step(self, s_: ti.f64, dt_: ti.f64, gamma_: ti.f64, out: ti.types.ndarray(dtype=ti.f64, ndim=1)):
        s = ti.cast(s_, self.fp)
        zs = self._slide_z(s_)
        dt = ti.cast(dt_, self.fp)
        damp = ti.cast(1.0 / (1.0 + gamma_ * dt_), self.fp)
        # drift x <- x + dt v, then the force at the new positions, then the kick
        ti.loop_config(block_dim=self.block_dim)
        for i in range(self.n):
            self.x[i] += dt * self.v[i]
        self._corner_pass(s)
        if ti.static(self.device == "cpu"):
            # vertices in blocks: serial sums inside a block into its own row of `partial` (no atomics)
            ti.loop_config(block_dim=1)
            for b in range(self.n_vblocks):
                acc = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0], dt=ti.f64)
                for i in range(b * self.vblock, ti.min((b + 1) * self.vblock, self.n)):
                    st = self._vertex_update(i, dt, damp, zs)
                    acc += ti.Vector([st[0], st[1], st[2], st[3], 0.0])
                    acc[4] = ti.max(acc[4], st[4])
                self.partial[b] = acc
            # one serial pass over the blocks, in a fixed order: the statistics are deterministic
            tot = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0], dt=ti.f64)
            ti.loop_config(serialize=True)
            for b in range(self.n_vblocks):
                p = self.partial[b]
                tot += ti.Vector([p[0], p[1], p[2], p[3], 0.0])
                tot[4] = ti.max(tot[4], p[4])
            for k in ti.static(range(4)):
                out[k] = tot[k]
            out[4] = ti.sqrt(tot[4])
        else:
            # GPU: one thread per vertex, global reductions (Taichi reduces them per warp first)
            for k in ti.static(range(5)):
                self.stats5[k] = 0.0
            for i in range(self.n):
                st = self._vertex_update(i, dt, damp, zs)
                for k in ti.static(range(4)):
                    self.stats5[k] += st[k]
                ti.atomic_max(self.stats5[4], st[4])
            for k in ti.static(range(4)):
                out[k] = self.stats5[k]
            out[4] = ti.sqrt(self.stats5[4])

    @ti.func
    def _vertex_update(self, i, dt, damp, zs):
        """Gather and kick; returns (m|v|^2/2, f.v, |f|^2, |v|^2, |f|^2) in float64."""
        fi = self._gather(i, zs)
        vi = (self.v[i] + (dt / self.mass[i]) * fi) * damp
        self.v[i] = vi
        self.f[i] = fi
        f64 = ti.cast(fi, ti.f64)
        v64 = ti.cast(vi, ti.f64)
        vv = v64.dot(v64)
        ff = f64.dot(f64)
        return ti.Vector([0.5 * ti.cast(self.mass[i], ti.f64) * vv, f64.dot(v64), ff, vv, ff])

    @ti.kernel
    def _k_forces(self, s_: ti.f64):
        s = ti.cast(s_, self.fp)
        zs = self._slide_z(s_)
        self._corner_pass(s)
        ti.loop_config(block_dim=self.block_dim)
        for i in range(self.n):
            self.f_eval[i] = self._gather(i, zs)

    @ti.kernel
    def _k_energies(self, s_: ti.f64) -> vec2:
        s = ti.cast(s_, self.fp)
        self.stats[0] = 0.0
        self.stats[1] = 0.0
        ti.loop_config(block_dim=self.block_dim)
        for t in range(self.m):
            self.stats[0] += ti.cast(self._tri(t, s, True), ti.f64)
        ti.loop_config(block_dim=self.block_dim)
        for e in range(self.n_hinges):
            self.stats[1] += ti.cast(self._hinge(e, s, True), ti.f64)
        return vec2(self.stats[0], self.stats[1])

    @ti.kernel
    def _k_mix(self, alpha_: ti.f64, beta_: ti.f64):
        a = ti.cast(1.0 - alpha_, self.fp)
        b = ti.cast(beta_, self.fp)
        ti.loop_config(block_dim=self.block_dim)
        for i in range(self.n):
            self.v[i] = a * self.v[i] + b * self.f[i]

    @ti.kernel
    def _k_zero_velocity(self):
        ti.loop_config(block_dim=self.block_dim)
        for i in range(self.n):
            self.v[i] = ti.Vector([0.0, 0.0, 0.0], dt=self.fp)

    # ------------------------------------------------------------------------------- interface
    def _check(self):
        if self._generation != _GENERATION[0]:
            raise RuntimeError("TaichiBackend: Taichi was re-initialised by a newer backend; "
                               "this instance's fields are gone")

    def set_state(self, x, v):
        self._check()
        x = np.asarray(x, dtype=np.float64).reshape(self.n, 3)
        v = np.asarray(v, dtype=np.float64).reshape(self.n, 3)
        self.x.from_numpy(x.astype(self.np_fp))
        self.v.from_numpy(v.astype(self.np_fp))
        self.f.fill(0.0)

    def get_state(self):
        self._check()
        return (self.x.to_numpy().astype(np.float64), self.v.to_numpy().astype(np.float64))

    def forces(self, s):
        self._check()
        self._k_forces(float(s))
        return self.f_eval.to_numpy().astype(np.float64)

    def energies(self, s):
        self._check()
        e = self._k_energies(float(s))
        return float(e[0]), float(e[1])

    def step(self, s, dt, gamma):
        self._check()
        out = np.empty(5)
        self._k_step(float(s), float(dt), float(gamma), out)
        return out

    def mix(self, alpha, beta):
        self._check()
        self._k_mix(float(alpha), float(beta))

    def zero_velocity(self):
        self._check()
        self._k_zero_velocity()
