"""Warp backend (kernels/warp_backend.py) against the NumPy reference (morphsim/sim/reference.py).

Small disc mesh, random 3D configuration, both stretch modes, s in {0, 0.5, 1}, f64 (rel 1e-10) and
f32 (rel 1e-4); the backend's forces against central differences of its own energies; step, mix,
zero_velocity.  Runs on Warp's CPU device (compile ~10 s cold, cached afterwards).
"""
import numpy as np
import pytest
import triangle
import warp as wp

from morphsim.sim.backends import load_backend
from morphsim.sim import reference as R
from kernels.warp_backend import WarpBackend
from morphsim.geometry.domain import Disc
from morphsim.sim.model import build_model

RTOL = {"f64": 1e-10, "f32": 1e-4}
S_VALUES = (0.0, 0.5, 1.0)
DEVICES = ["cpu"] + (["cuda:0"] if wp.is_cuda_available() else [])


def _disc_mesh():
    b = Disc(1.0).boundary(0.2)
    k = len(b)
    seg = np.stack([np.arange(k), (np.arange(k) + 1) % k], 1)
    mesh = triangle.triangulate({"vertices": b, "segments": seg}, "pq30a0.01")
    X, T = mesh["vertices"], mesh["triangles"].astype(np.int32)
    a, c = X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]
    flip = a[:, 0] * c[:, 1] - a[:, 1] * c[:, 0] < 0
    T[flip] = T[flip][:, [0, 2, 1]]
    return X, T


def _programmed_lengths(X, T):
    """Edge lengths of an LCE-like metric: stretch 1.2 along an azimuthal director, 1/sqrt(1.2) across."""
    c = X[T].mean(axis=1)
    phi = np.arctan2(c[:, 1], c[:, 0]) + np.pi / 2
    n = np.stack([np.cos(phi), np.sin(phi)], -1)
    lam = 1.2
    A = (lam ** 2 - 1 / lam) * n[:, :, None] * n[:, None, :] + (1 / lam) * np.eye(2)
    e = X[np.roll(T, -1, axis=1)] - X[T]
    return np.sqrt(np.einsum("tki,tij,tkj->tk", e, A, e))


@pytest.fixture(scope="module", params=["springs", "neo_hookean"])
def model(request):
    X, T = _disc_mesh()
    return build_model(X, T, _programmed_lengths(X, T), thickness=0.05, stretch=request.param)


@pytest.fixture(scope="module")
def state(model):
    rng = np.random.default_rng(7)
    X = model.X
    x = np.stack([1.05 * X[:, 0], 0.95 * X[:, 1], 0.3 * np.sin(2 * X[:, 0]) * np.cos(1.5 * X[:, 1])], 1)
    x += 0.02 * rng.standard_normal(x.shape)
    v = rng.standard_normal(x.shape)
    return x, v


def _rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b)


def _close_stats(got, want, rtol):
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == (5,) and got.dtype == np.float64
    for k in (0, 2, 3, 4):                          # kinetic, fnorm2, vnorm2, fmax
        assert abs(got[k] - want[k]) <= rtol * abs(want[k]), (k, got[k], want[k])
    # power = sum f . v can be small: relative to |f| |v|
    assert abs(got[1] - want[1]) <= rtol * np.sqrt(want[2] * want[3]), (got[1], want[1])


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_forces_and_energies_match_reference(model, state, precision, device):
    x, v = state
    B = WarpBackend(model, device=device, precision=precision)
    assert (B.name, B.device, B.precision) == ("warp", device, precision)
    B.set_state(x, v)
    rtol = RTOL[precision]
    assert np.all(R.hinge_angle(x, model.hinges) ** 2 > 0)
    for s in S_VALUES:
        f = B.forces(s)
        assert f.shape == (model.n_vertices, 3) and f.dtype == np.float64
        assert _rel(f, R.forces(model, x, s)) < rtol
        es, eb = B.energies(s)
        assert abs(es - R.stretch_energy(model, x, s)) <= rtol * abs(R.stretch_energy(model, x, s))
        assert abs(eb - R.bend_energy(model, x, s)) <= rtol * abs(R.bend_energy(model, x, s))


def test_forces_are_minus_gradient_of_own_energy(model, state):
    x, _ = state
    B = WarpBackend(model, device="cpu", precision="f64")
    rng = np.random.default_rng(3)
    h = 1e-6
    for s in (0.0, 0.7):
        B.set_state(x, np.zeros_like(x))
        f = B.forces(s)
        for _ in range(3):
            d = rng.standard_normal(x.shape)
            d /= np.linalg.norm(d)
            B.set_state(x + h * d, np.zeros_like(x))
            ep = sum(B.energies(s))
            B.set_state(x - h * d, np.zeros_like(x))
            em = sum(B.energies(s))
            fd = -(ep - em) / (2 * h)
            assert abs(fd - np.sum(f * d)) <= 1e-8 * np.linalg.norm(f), (fd, np.sum(f * d))


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_step_matches_reference(model, state, precision, device):
    x, v = state
    B = load_backend("warp")(model, device=device, precision=precision)
    B.set_state(x, v)
    rtol = RTOL[precision]
    xr, vr = x, v
    for s, dt, gamma in ((0.5, 1e-3, 0.5), (0.6, 2e-3, 0.0), (1.0, 1e-3, 2.0)):
        stats = B.step(s, dt, gamma)
        xr, vr, fr, sr = R.step(model, xr, vr, None, s, dt, gamma)
        xb, vb = B.get_state()
        assert xb.dtype == np.float64 and vb.dtype == np.float64
        assert _rel(xb, xr) < rtol and _rel(vb, vr) < rtol
        _close_stats(stats, sr, rtol)
    # FIRE mixing uses the force of the last step
    B.mix(0.1, 0.02)
    _, vb = B.get_state()
    assert _rel(vb, R.mix(vr, fr, 0.1, 0.02)) < rtol
    B.zero_velocity()
    xb, vb = B.get_state()
    assert np.all(vb == 0) and _rel(xb, xr) < rtol


def test_state_roundtrip_and_mix_without_step(model, state):
    x, v = state
    B = WarpBackend(model, device="cpu", precision="f64")
    B.set_state(x, v)
    xb, vb = B.get_state()
    np.testing.assert_array_equal(xb, x)
    np.testing.assert_array_equal(vb, v)
    xb[:] = 0                                          # get_state returns copies
    assert np.array_equal(B.get_state()[0], x)
    B.forces(0.5)                                      # forces() does not change the step's force
    B.mix(0.25, 1.0)                                   # no step yet: f = 0
    np.testing.assert_allclose(B.get_state()[1], 0.75 * v, rtol=1e-15)
    B.zero_velocity()
    assert np.all(B.get_state()[1] == 0)
    stats = B.step(0.0, 1e-3, 0.0)                     # from rest: v = dt f / m
    _, vb = B.get_state()
    f = R.forces(model, x, 0.0)
    assert _rel(vb, 1e-3 * f / model.mass[:, None]) < 1e-10
    _close_stats(stats, R.step_stats(model, vb, f), 1e-10)


def test_bad_precision():
    with pytest.raises(ValueError):
        from kernels.warp_backend import build_kernels
        build_kernels("f16")


def test_partial_stat_rows(model, state):
    """The CUDA layout of the step reductions (64 partial rows folded by stats_finalize), run on CPU."""
    x, v = state
    B = WarpBackend(model, device="cpu", precision="f64")
    B._rows = 64
    B.partial = wp.zeros((64, 5), dtype=wp.float64, device=B._dev)
    B._record_launches()
    B.set_state(x, v)
    xr, vr = x, v
    for _ in range(2):                                 # the partial rows are zeroed between steps
        stats = B.step(0.3, 1e-3, 1.0)
        xr, vr, fr, sr = R.step(model, xr, vr, None, 0.3, 1e-3, 1.0)
        _close_stats(stats, sr, 1e-10)


def test_stats_are_copies(model, state):
    x, v = state
    B = WarpBackend(model, device="cpu", precision="f64")
    B.set_state(x, v)
    s1 = B.step(0.5, 1e-3, 0.0)
    keep = s1.copy()
    B.step(0.5, 1e-3, 0.0)
    np.testing.assert_array_equal(s1, keep)


@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_cuda_code_compiles(precision, tmp_path):
    """CUDA codegen + NVRTC to PTX for sm_90, so the GPU path is compile-checked on CPU-only machines."""
    from kernels.warp_backend import build_kernels
    wp.init()
    runtime = wp._src.context.runtime
    if not runtime.is_cuda_enabled or 90 not in (runtime.nvrtc_supported_archs or ()):
        pytest.skip("this Warp build cannot compile CUDA for sm_90")
    out = wp.compile_aot_module(build_kernels(precision).module, arch=90, module_dir=str(tmp_path),
                                use_ptx=True)
    assert out and all(p.exists() for p in out)
