"""NVIDIA Warp backend of the shell forces and the damped step (interface: ``kernels/__init__.py``).

The energy is the one of ``morphsim/sim/model.py``; ``morphsim/sim/reference.py`` is its NumPy twin and the
test oracle.  One step is four launches and one 5-float copy:

1. the forces kernel of the model's stretch term (``kernels/warp/<model.stretch>.py``): one thread per
   triangle writes its three corner forces to ``tri_f[3 t + k]``;
2. the hinge term's (``kernels/warp/hinge.py``): one thread per hinge writes its four corner forces to
   ``hinge_f[4 e + j]``;
3. ``step_update``: one thread per vertex gathers its corners through the model's CSR maps (no float
   atomics on forces), does ``v <- (v + dt f / m) / (1 + gamma dt)``, ``x <- x + dt v`` and adds its
   share of ``[kinetic, power, fnorm2, vnorm2, fmax]`` to a small float64 array (atomic add / max);
4. ``stats_finalize`` (one thread) folds the partial rows of that array (threads add into row
   ``i % P``, P = 64 on CUDA, to spread the atomic contention; 1 on CPU) into the 5 returned numbers
   and zeroes them for the next step.

Launches are recorded once (``wp.launch(..., record_cmd=True)``) and replayed with only the scalar
parameters updated, which cuts the Python launch overhead (~65 us -> ~20 us per launch), what
dominates a step on a GPU for meshes of this size.

The term physics is in ``kernels/warp/`` (one module per term, discovered by name: interface in
``kernels/warp/__init__.py``); this module holds the drift, the gather, the kick and the statistics.

Precision: :func:`build_kernels` is a factory that defines every ``wp.func`` / ``wp.kernel`` (its own and
every term module's, through their ``build``) for one
scalar type (``wp.float64`` or ``wp.float32``) as closures over that type and its vector / matrix types,
in its own Warp module (``morphsim_warp_f64`` / ``morphsim_warp_f32``, backward pass disabled), so each
precision is one compile unit and the physics is written once.  Literals are written ``scalar(0.5)``
(float64 kernels need typed literals).  The step statistics are accumulated in float64 in both
precisions.

Warp's CPU backend runs each kernel on one thread: ``threads`` is accepted for the common interface and
ignored.  The same kernels run on ``device="cuda"`` / ``"cuda:0"``.

Throughput and kernel-load times: ``python tools/benchmark.py``.
"""
# no ``from __future__ import annotations``: Warp evaluates the closure-typed annotations
import importlib
import pkgutil
from types import SimpleNamespace

import numpy as np
import warp as wp

__all__ = ["WarpBackend", "build_kernels", "term_modules"]

_PRECISIONS = {"f64": (wp.float64, np.float64), "f32": (wp.float32, np.float32)}
_KERNELS: dict = {}
BEND = "hinge"          # the bending term's kernels (kernels/warp/hinge.py), used by every model


def term_modules() -> dict:
    """``{name: module}`` of the term kernels in ``kernels/warp/`` (interface: ``kernels/warp/__init__.py``)."""
    import kernels.warp as pkg

    mods = {}
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            mod = importlib.import_module(f"{pkg.__name__}.{info.name}")
            mods[mod.NAME] = mod
    return mods


class _Kernels:
    """The Warp functions and kernels of one precision (attributes set by :func:`build_kernels`)."""


def build_kernels(precision: str = "f64") -> _Kernels:
    """All kernels for ``precision`` ("f64" or "f32"), defined once per process (compiled lazily by Warp
    on first launch, then loaded from Warp's kernel cache)."""
    if precision in _KERNELS:
        return _KERNELS[precision]
    if precision not in _PRECISIONS:
        raise ValueError(f"precision = {precision!r}: allowed 'f64' or 'f32'")
    from kernels.quiet import init_warp

    init_warp()
    scalar = _PRECISIONS[precision][0]
    module = f"morphsim_warp_{precision}"
    wp.set_module_options({"enable_backward": False}, module)
    vec3 = wp.types.vector(3, scalar)
    mat22 = wp.types.matrix((2, 2), scalar)
    mat33 = wp.types.matrix((3, 3), scalar)
    func = wp.func(module=module)
    kernel = wp.kernel(module=module)

    # ------------------------------------------------------------------ element physics (wp.func)
    @func
    def lerp3(a: vec3, b: vec3, s: scalar) -> vec3:
        # L(s) = (1 - s) rest0 + s rest1
        return (scalar(1.0) - s) * a + s * b

    @func
    def abar_of(l2m: mat33, L: vec3) -> mat22:
        # (abar11, abar12, abar22) = len2metric @ L(s)^2
        a = l2m * wp.cw_mul(L, L)
        return mat22(a[0], a[1], a[1], a[2])

    # ------------------------------------------------------------------ the terms' kernels
    types = SimpleNamespace(scalar=scalar, vec3=vec3, mat22=mat22, mat33=mat33, func=func, kernel=kernel,
                            lerp3=lerp3, abar_of=abar_of)
    terms = {name: (mod, mod.build(types)) for name, mod in term_modules().items()}

    # ------------------------------------------------------------------ per-vertex gather and update
    def vertex_kernels(experiment: bool, pressure: bool = False):
        """``(gather_forces, step_update)``; with ``experiment`` (a model with loads, constraints or a table)
        the gather adds the external forces and the table's and masks the held coordinates, without it
        (every other model) it reads none of those arrays (compile-time ``wp.static``).  Measured on the cone
        (AMD EPYC, 2 cores, interleaved runs): always adding them cost 12 % of Warp's and 8 % of Taichi's
        throughput (7.0 -> 6.2 and 11.4 -> 10.5 M triangle-steps/s); with the branch 6.5 / 6.6 and 10.1 / 10.7,
        the same as before within the noise."""

        @func
        def gather(i: int, tri_ptr: wp.array(dtype=wp.int32), tri_idx: wp.array(dtype=wp.int32),
                   tri_f: wp.array(dtype=vec3), hinge_ptr: wp.array(dtype=wp.int32),
                   hinge_idx: wp.array(dtype=wp.int32), hinge_f: wp.array(dtype=vec3),
                   f_ext: wp.array(dtype=vec3), free: wp.array(dtype=vec3), x: wp.array(dtype=vec3),
                   table_z: scalar, table_k: scalar, slide_z: scalar, slide_k: scalar,
                   T: wp.array(dtype=wp.vec3i), p: scalar) -> vec3:
            # the elements' corner forces (plus, in an experiment, the external force, the table's k d^2
            # upwards at penetration d = max(0, table_z - z) and the upper slide's k u^2 downwards at
            # u = max(0, z - slide_z), times the free-dof mask: 0 for a constraint)
            f = vec3()
            if wp.static(experiment):
                d = wp.max(table_z - x[i][2], scalar(0.0))
                u = wp.max(x[i][2] - slide_z, scalar(0.0))
                f = f_ext[i] + vec3(scalar(0.0), scalar(0.0), table_k * d * d - slide_k * u * u)
            for j in range(tri_ptr[i], tri_ptr[i + 1]):
                c = tri_idx[j]
                f += tri_f[c]
                if wp.static(pressure):
                    # the pressure's p/6 x_a x x_b (corner k of triangle t: a, b the next two corners)
                    t = c // 3
                    k = c - 3 * t
                    f += (p / scalar(6.0)) * wp.cross(x[T[t][(k + 1) % 3]], x[T[t][(k + 2) % 3]])
            for j in range(hinge_ptr[i], hinge_ptr[i + 1]):
                f += hinge_f[hinge_idx[j]]
            if wp.static(experiment):
                f = wp.cw_mul(f, free[i])
            return f

        @kernel
        def gather_forces(tri_ptr: wp.array(dtype=wp.int32), tri_idx: wp.array(dtype=wp.int32),
                          tri_f: wp.array(dtype=vec3), hinge_ptr: wp.array(dtype=wp.int32),
                          hinge_idx: wp.array(dtype=wp.int32), hinge_f: wp.array(dtype=vec3),
                          f_ext: wp.array(dtype=vec3), free: wp.array(dtype=vec3), x: wp.array(dtype=vec3),
                          table_z: scalar, table_k: scalar, slide_z: scalar, slide_k: scalar,
                          T: wp.array(dtype=wp.vec3i), p: scalar, f: wp.array(dtype=vec3)):
            i = wp.tid()
            f[i] = gather(i, tri_ptr, tri_idx, tri_f, hinge_ptr, hinge_idx, hinge_f, f_ext, free, x, table_z, table_k,
                          slide_z, slide_k, T, p)

        @kernel
        def step_update(tri_ptr: wp.array(dtype=wp.int32), tri_idx: wp.array(dtype=wp.int32),
                        tri_f: wp.array(dtype=vec3), hinge_ptr: wp.array(dtype=wp.int32),
                        hinge_idx: wp.array(dtype=wp.int32), hinge_f: wp.array(dtype=vec3),
                        f_ext: wp.array(dtype=vec3), free: wp.array(dtype=vec3), xg: wp.array(dtype=vec3),
                        table_z: scalar, table_k: scalar, slide_z: scalar, slide_k: scalar,
                        T: wp.array(dtype=wp.vec3i), p: scalar, mass: wp.array(dtype=scalar), dt: scalar, gamma: scalar,
                        x: wp.array(dtype=vec3), v: wp.array(dtype=vec3), f: wp.array(dtype=vec3),
                        partial: wp.array2d(dtype=wp.float64)):
            i = wp.tid()
            fi = gather(i, tri_ptr, tri_idx, tri_f, hinge_ptr, hinge_idx, hinge_f, f_ext, free, xg, table_z, table_k,
                        slide_z, slide_k, T, p)
            m = mass[i]
            # kick of the drift-kick step: v <- (v + dt f(x) / m) / (1 + gamma dt), f at the drifted x
            vi = (v[i] + dt * fi / m) / (scalar(1.0) + gamma * dt)
            f[i] = fi
            v[i] = vi
            # reductions [kinetic, power, fnorm2, vnorm2, fmax] in float64, row i % P
            r = i % partial.shape[0]
            v2 = wp.float64(wp.dot(vi, vi))
            f2 = wp.float64(wp.dot(fi, fi))
            wp.atomic_add(partial, r, 0, wp.float64(0.5) * wp.float64(m) * v2)
            wp.atomic_add(partial, r, 1, wp.float64(wp.dot(fi, vi)))
            wp.atomic_add(partial, r, 2, f2)
            wp.atomic_add(partial, r, 3, v2)
            wp.atomic_max(partial, r, 4, f2)

        return gather_forces, step_update

    # (experiment, pressure) -> kernels; a pressure is an experiment
    vertex = {(False, False): vertex_kernels(False), (True, False): vertex_kernels(True),
              (True, True): vertex_kernels(True, True)}

    @kernel
    def drift(x: wp.array(dtype=vec3), v: wp.array(dtype=vec3), dt: scalar):
        # drift of the drift-kick step: x <- x + dt v
        i = wp.tid()
        x[i] = x[i] + dt * v[i]

    @kernel
    def stats_finalize(partial: wp.array2d(dtype=wp.float64), stats: wp.array(dtype=wp.float64)):
        # one thread: fold the P partial rows into [kinetic, power, fnorm2, vnorm2, max |f|] and
        # zero them for the next step
        for k in range(4):
            acc = wp.float64(0.0)
            for r in range(partial.shape[0]):
                acc += partial[r, k]
                partial[r, k] = wp.float64(0.0)
            stats[k] = acc
        fmax2 = wp.float64(0.0)
        for r in range(partial.shape[0]):
            fmax2 = wp.max(fmax2, partial[r, 4])
            partial[r, 4] = wp.float64(0.0)
        stats[4] = wp.sqrt(fmax2)

    @kernel
    def mix(v: wp.array(dtype=vec3), f: wp.array(dtype=vec3), alpha: scalar, beta: scalar):
        # FIRE: v <- (1 - alpha) v + beta f
        i = wp.tid()
        v[i] = (scalar(1.0) - alpha) * v[i] + beta * f[i]

    K = _Kernels()
    K.scalar, K.np_dtype, K.module = scalar, _PRECISIONS[precision][1], module
    K.vec3, K.mat22, K.mat33 = vec3, mat22, mat33
    K.terms = terms                   # name -> (term kernel module, (forces kernel, energy kernel))
    K.vertex = vertex                 # (experiment?, pressure?) -> (gather_forces, step_update)
    for k in (drift, stats_finalize, mix):
        setattr(K, k.func.__name__, k)
    _KERNELS[precision] = K
    return K


class WarpBackend:
    """The shell of ``model`` on one Warp device; see ``kernels/__init__.py`` for the interface."""

    name = "warp"

    def __init__(self, model, device: str = "cpu", precision: str = "f64", threads=None):
        self.model = model
        self.K = K = build_kernels(precision)
        allowed = tuple(n for n, (mod, _) in K.terms.items() if mod.ELEMENT == "triangle")
        if model.stretch not in allowed:
            raise ValueError(f"stretch = {model.stretch!r}: allowed {', '.join(allowed)}")
        self.precision = precision
        dev = wp.get_device(device)                 # "cpu", "cuda", "cuda:0", ...
        self._dev = dev
        self.device = str(dev.alias)
        self.threads = threads          # Warp's CPU backend is single-threaded per kernel: ignored
        self.n, self.m, self.nh = model.n_vertices, model.n_triangles, len(model.hinges)
        sd = K.np_dtype

        def arr(a, dtype, np_dtype=sd):
            return wp.array(np.ascontiguousarray(a, dtype=np_dtype), dtype=dtype, device=dev)

        def i32(a):
            return wp.array(np.ascontiguousarray(a, dtype=np.int32), dtype=wp.int32, device=dev)

        self.T = wp.array(np.ascontiguousarray(model.T, dtype=np.int32), dtype=wp.vec3i, device=dev)
        hinges = np.asarray(model.hinges, dtype=np.int32).reshape(-1, 4)
        self.hinges = wp.array(hinges, dtype=wp.vec4i, device=dev)
        kinds = {"scalar": K.scalar, "vec3": K.vec3, "mat22": K.mat22, "mat33": K.mat33}
        # the stretch term named by the model and the bending term: kernels and their arrays
        self.stretch_kernels = K.terms[model.stretch][1]
        self.stretch_arrays = [arr(a, kinds[k]) for a, k in K.terms[model.stretch][0].arrays(model)]
        self.bend_kernels = K.terms[BEND][1]
        self.bend_arrays = [arr(a, kinds[k]) for a, k in K.terms[BEND][0].arrays(model)]
        self.mass = arr(model.mass, K.scalar)
        # the constant external forces and the free-dof mask (1 free, 0 constrained), per vertex
        self.f_ext = arr(model.external_forces(), K.vec3)
        self.free = arr(model.free_dofs(), K.vec3)
        self.tri_ptr, self.tri_idx = i32(model.tri_ptr), i32(model.tri_idx)
        self.hinge_ptr, self.hinge_idx = i32(model.hinge_ptr), i32(model.hinge_idx)

        self.x = wp.zeros(self.n, dtype=K.vec3, device=dev)
        self.v = wp.zeros(self.n, dtype=K.vec3, device=dev)
        self.x.assign(np.concatenate([model.X, np.zeros((self.n, 1))], axis=1).astype(sd))
        self.f = wp.zeros(self.n, dtype=K.vec3, device=dev)          # force of the last step (mix)
        self.f_eval = wp.zeros(self.n, dtype=K.vec3, device=dev)     # forces() output
        self.tri_f = wp.zeros(3 * self.m, dtype=K.vec3, device=dev)
        self.hinge_f = wp.zeros(4 * self.nh, dtype=K.vec3, device=dev)
        self.tri_e = wp.zeros(self.m, dtype=K.scalar, device=dev)
        self.hinge_e = wp.zeros(self.nh, dtype=K.scalar, device=dev)
        # partial rows of the step reductions: spread atomics on CUDA, one row on CPU
        self._rows = 64 if dev.is_cuda else 1
        self.partial = wp.zeros((self._rows, 5), dtype=wp.float64, device=dev)
        self.stats = wp.zeros(5, dtype=wp.float64, device=dev)
        self._record_launches()             # loads (compiles or reads from cache) the kernels

    # ------------------------------------------------------------------ state
    def set_state(self, x, v):
        sd = self.K.np_dtype
        self.x.assign(np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(self.n, 3), dtype=sd))
        self.v.assign(np.ascontiguousarray(np.asarray(v, dtype=np.float64).reshape(self.n, 3), dtype=sd))

    def get_state(self):
        return self.x.numpy().astype(np.float64), self.v.numpy().astype(np.float64)

    # ------------------------------------------------------------------ launches
    def _record_launches(self):
        """Record every launch once (``record_cmd=True``: replaying costs a fraction of ``wp.launch``'s
        Python overhead); per call only the scalars ``s``, ``dt``, ``gamma``, ``alpha``, ``beta`` change."""
        K, dev = self.K, self._dev

        def record(kernel, dim, inputs):
            return wp.launch(kernel, dim, inputs=inputs, device=dev, record_cmd=True)

        tri_args = [self.x, self.T] + self.stretch_arrays + [0.0]
        tri_f, tri_e = self.stretch_kernels
        hinge_args = [self.x, self.hinges] + self.bend_arrays + [0.0]
        hinge_f, hinge_e = self.bend_kernels
        gather_args = [self.tri_ptr, self.tri_idx, self.tri_f, self.hinge_ptr, self.hinge_idx, self.hinge_f,
                       self.f_ext, self.free, self.x, float(self.model.table_z), float(self.model.table_k),
                       float(self.model.slide_z(0.0)), float(self.model.slide_k), self.T, float(self.model.pressure)]
        # corner-force launches, parameter "s"
        self._corner_cmds = [record(tri_f, self.m, tri_args + [self.tri_f])]
        self._energy_cmds = [record(tri_e, self.m, tri_args + [self.tri_e])]
        if self.nh:
            self._corner_cmds.append(record(hinge_f, self.nh, hinge_args + [self.hinge_f]))
            self._energy_cmds.append(record(hinge_e, self.nh, hinge_args + [self.hinge_e]))
        m = self.model
        pressure = bool(m.pressure)
        gather_forces, step_update = K.vertex[(m.f_ext is not None or m.free is not None or bool(m.table_k)
                                               or bool(m.slide_k) or pressure, pressure)]
        self._gather_cmd = record(gather_forces, self.n, gather_args + [self.f_eval])
        self._update_cmd = record(step_update, self.n,
                                  gather_args + [self.mass, 0.0, 0.0, self.x, self.v, self.f, self.partial])
        self._drift_cmd = record(K.drift, self.n, [self.x, self.v, 0.0])
        self._finalize_cmd = record(K.stats_finalize, 1, [self.partial, self.stats])
        self._mix_cmd = record(K.mix, self.n, [self.v, self.f, 0.0, 0.0])

    @staticmethod
    def _run(cmds, s):
        for c in cmds:
            c.set_param_by_name("s", s)
            c.launch()

    def forces(self, s):
        self._run(self._corner_cmds, float(s))
        self._gather_cmd.set_param_by_name("slide_z", self.model.slide_z(s))
        self._gather_cmd.launch()
        return self.f_eval.numpy().astype(np.float64)

    def energies(self, s):
        self._run(self._energy_cmds, float(s))
        es = float(np.sum(self.tri_e.numpy(), dtype=np.float64))
        eb = float(np.sum(self.hinge_e.numpy(), dtype=np.float64)) if self.nh else 0.0
        return es, eb

    def step(self, s, dt, gamma):
        self._drift_cmd.set_param_by_name("dt", float(dt))
        self._drift_cmd.launch()
        self._run(self._corner_cmds, float(s))
        u = self._update_cmd
        u.set_param_by_name("dt", float(dt))
        u.set_param_by_name("gamma", float(gamma))
        if self.model.slide_k:
            u.set_param_by_name("slide_z", self.model.slide_z(s))
        u.launch()
        self._finalize_cmd.launch()
        # the one device -> host copy of a step (5 float64); copied: on CPU .numpy() is a view
        return self.stats.numpy().copy()

    def mix(self, alpha, beta):
        c = self._mix_cmd
        c.set_param_by_name("alpha", float(alpha))
        c.set_param_by_name("beta", float(beta))
        c.launch()

    def zero_velocity(self):
        self.v.zero_()
