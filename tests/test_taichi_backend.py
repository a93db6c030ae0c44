"""kernels/taichi_backend.py against morphsim/sim/reference.py (CPU; one ti.init per stretch mode x precision)."""
import math

import numpy as np
import pytest
import taichi as ti
import triangle

from morphsim.sim.backends import load_backend
from morphsim.sim import reference as R
from kernels.taichi_backend import TaichiBackend, fast_atan2
from morphsim.geometry.domain import Disc
from morphsim.sim.model import build_model

TOL = {"f64": 1e-10, "f32": 1e-4}


def small_model(stretch):
    b = Disc(1.0).boundary(0.3)
    k = len(b)
    seg = np.stack([np.arange(k), (np.arange(k) + 1) % k], 1)
    mesh = triangle.triangulate({"vertices": b, "segments": seg}, "pq30a0.03")
    X, T = mesh["vertices"], mesh["triangles"]
    rng = np.random.default_rng(0)
    rest0 = np.linalg.norm(X[np.roll(T, -1, 1)] - X[T], axis=-1)
    return build_model(X, T, rest0 * rng.uniform(0.8, 1.2, (len(T), 1)), thickness=0.05, stretch=stretch)


def random_state(model, seed=1):
    rng = np.random.default_rng(seed)
    X = model.X
    x = np.c_[X, 0.15 * np.sin(2.0 * X[:, 0]) + 0.1 * X[:, 1] ** 2] + 0.03 * rng.standard_normal((len(X), 3))
    v = 0.2 * rng.standard_normal(x.shape)
    return x, v


def close(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b).max() <= tol * np.abs(b).max()


def test_load_backend():
    assert load_backend("taichi") is TaichiBackend


@pytest.mark.parametrize("precision", ["f64", "f32"])
@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_matches_reference(stretch, precision):
    model = small_model(stretch)
    x, v = random_state(model)
    B = TaichiBackend(model, device="cpu", precision=precision)
    assert (B.name, B.device, B.precision) == ("taichi", "cpu", precision)
    tol = TOL[precision]
    B.set_state(x, v)
    xs, vs = B.get_state()
    assert xs.dtype == np.float64 and xs.shape == x.shape
    assert close(xs, x, 1e-7 if precision == "f32" else 0.0) and close(vs, v, 1e-7 if precision == "f32" else 0.0)

    for s in (0.0, 0.5, 1.0):
        f = B.forces(s)
        assert f.dtype == np.float64 and f.shape == x.shape
        assert close(f, R.forces(model, x, s), tol), s
        es, eb = B.energies(s)
        assert es == pytest.approx(R.stretch_energy(model, x, s), rel=tol)
        assert eb == pytest.approx(R.bend_energy(model, x, s), rel=tol)
        assert eb > 0 and es > 0

    # step == reference step (the force of this step is kept for mix)
    s, dt, gamma = 0.4, 2e-3, 3.0
    stats = B.step(s, dt, gamma)
    xr, vr, fr, st_ref = R.step(model, x, v, None, s, dt, gamma)
    assert stats.dtype == np.float64 and stats.shape == (5,)
    x1, v1 = B.get_state()
    assert close(x1, xr, tol) and close(v1, vr, tol)
    np.testing.assert_allclose(stats, st_ref, rtol=10 * tol)
    assert st_ref[1] != 0.0                                   # power really exercised

    # a second step from the updated state
    stats2 = B.step(s, dt, gamma)
    xr2, vr2, fr2, st_ref2 = R.step(model, xr, vr, None, s, dt, gamma)
    x2, v2 = B.get_state()
    assert close(x2, xr2, 10 * tol) and close(v2, vr2, 10 * tol)
    np.testing.assert_allclose(stats2, st_ref2, rtol=100 * tol)

    # mix uses the force of the last step
    B.mix(0.1, 0.05)
    _, vm = B.get_state()
    assert close(vm, 0.9 * vr2 + 0.05 * fr2, 10 * tol)
    B.zero_velocity()
    x3, v3 = B.get_state()
    assert np.all(v3 == 0.0)
    assert np.array_equal(x3, x2)
    # forces() does not touch the state or the force kept for mix
    B.set_state(x2, vm)
    B.forces(0.0)
    B.mix(0.0, 0.0)
    _, v4 = B.get_state()
    assert np.array_equal(v4, vm.astype(B.np_fp).astype(np.float64))

    # the flat reference is the rest state at s = 0
    flat = np.c_[model.X, np.zeros(model.n_vertices)]
    B.set_state(flat, np.zeros_like(flat))
    scale = np.abs(B.forces(1.0)).max()
    assert scale > 1e-3
    assert np.abs(B.forces(0.0)).max() < (1e-12 if precision == "f64" else 1e-5) * scale
    es, eb = B.energies(0.0)
    assert abs(es) < (1e-14 if precision == "f64" else 1e-6) * model.mu * model.thickness * model.area_ref.sum()
    assert eb == 0.0
    stats = B.step(0.0, 1e-3, 1.0)
    assert stats[0] < (1e-30 if precision == "f64" else 1e-12) and stats[4] < 1e-5 * scale


def test_fast_atan2_and_reinit():
    B1 = TaichiBackend(small_model("springs"), precision="f64", threads=1)
    rng = np.random.default_rng(0)
    k = 4096
    y = rng.standard_normal(k) * np.exp(rng.uniform(-20, 3, k))
    x = rng.standard_normal(k) * np.exp(rng.uniform(-20, 3, k))
    th = np.linspace(-math.pi + 1e-12, math.pi, 1001)
    y = np.concatenate([y, np.sin(th), [0.0, 1.0, -1.0, 0.0]])
    x = np.concatenate([x, np.cos(th), [1.0, 0.0, 0.0, -1.0]])
    n = len(x)
    fy, fx, out = (ti.field(ti.f64, shape=n) for _ in range(3))
    fy.from_numpy(y)
    fx.from_numpy(x)

    @ti.kernel
    def run():
        for i in range(n):
            out[i] = fast_atan2(fy[i], fx[i])

    run()
    ref = np.arctan2(y, x)
    assert np.max(np.abs(out.to_numpy() - ref) / np.maximum(np.abs(ref), 1e-300)) < 1e-15
    # a second backend re-initialises Taichi: the first one refuses to run
    B2 = TaichiBackend(small_model("springs"), precision="f64")
    with pytest.raises(RuntimeError):
        B1.forces(0.0)
    x2 = np.c_[B2.model.X, np.ones(B2.n)]
    B2.set_state(x2, -x2)
    xs, vs = B2.get_state()
    assert np.array_equal(xs, x2) and np.array_equal(vs, -x2)
