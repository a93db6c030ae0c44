"""The Saint Venant-Kirchhoff membrane (``model.stretch: stvk``, ``morphsim/sim/terms/stvk.py``): its
derivatives against central differences, its small-strain limit against the neo-Hookean term, the
compiled kernels (``kernels/warp/stvk.py``, ``kernels/taichi/stvk.py``) against NumPy, and the cone.

Finite-difference tolerances: central differences with step ``H_FD = 1e-6`` on coordinates of size ~1 have
a truncation error ``H_FD^2 / 6 |f'''| ~ 1e-13`` (relative) and a round-off error ``~ eps |f| / H_FD ~ 2e-10``
relative to the element's scale; the bound is ``REL = 1e-7`` of ``tests/test_terms.py`` (the same step;
measured here: gradient 6.4e-10, Hessian 6.5e-11 relative to the element's largest entry).
"""
import math

import numpy as np
import pytest

from morphsim.sim import reference as R
from morphsim.sim import terms
from morphsim.sim.terms import assembly, neo_hookean, stvk
from test_reference import random_config, random_model
from test_terms import H_FD, REL, _central_differences


@pytest.fixture(scope="module")
def model():
    return random_model("stvk")


@pytest.mark.parametrize("s", [0.0, 0.6, 1.0])
def test_gradient_matches_energy_differences(model, s):
    x = random_config(model)
    g = stvk.gradient(model, x, s)
    for i, a, j, fd in _central_differences(lambda y: stvk.energy(model, y, s), x, model.T):
        assert abs(fd - g[i, a, j]) <= REL * np.abs(g[i]).max()


@pytest.mark.parametrize("s", [0.0, 0.6, 1.0])
def test_hessian_matches_gradient_differences(model, s):
    x = random_config(model)
    H = stvk.hessian(model, x, s)
    assert np.abs(H - np.swapaxes(H, 1, 2)).max() <= 1e-14 * np.abs(H).max()
    for i, a, j, fd in _central_differences(lambda y: stvk.gradient(model, y, s), x, model.T):
        np.testing.assert_allclose(fd.reshape(-1), H[i][:, 3 * a + j], rtol=0, atol=REL * np.abs(H[i]).max())


def test_projected_hessian_is_psd_and_exact_where_convex(model):
    """The projection clamps the 6 x 6 Hessian in ``F``: PSD corner matrices everywhere, and the exact ones
    where that 6 x 6 matrix is already PSD (the 9 x 9 corner matrix is singular: translations)."""
    x = random_config(model)
    H = stvk.hessian(model, x, 0.7)
    P = stvk.hessian(model, x, 0.7, project=True)
    scale = np.abs(H).max(axis=(1, 2))
    assert np.all(np.linalg.eigvalsh(P).min(axis=1) >= -1e-12 * scale)   # eigh round-off of the clamped matrix
    lam_F = np.linalg.eigvalsh(stvk.hessian_F(model, stvk.deformation_gradient(model, x), 0.7)).min(axis=1)
    convex = lam_F >= 0
    assert 0 < np.sum(convex) < len(convex)                             # measured: 79 of 154 convex
    assert np.all(np.linalg.eigvalsh(H[~convex]).min(axis=1) < 0)
    np.testing.assert_allclose(P[convex], H[convex], atol=1e-12 * scale.max())


def test_assembled_hessian_matches_the_assembled_gradient(model):
    """The registry makes stvk part of every composition: the assembled Hessian (HessianPattern) is the
    derivative of the assembled gradient, which is the reference's force."""
    assert [t.NAME for t in terms.active(model)] == ["stvk", "hinge"]
    x = random_config(model)
    s = 0.6
    np.testing.assert_array_equal(R.forces(model, x, s), -assembly.gradient(model, x, s))
    P = assembly.HessianPattern(model)
    A = P.matrix(P.data(x, s, project=False))
    d = np.random.default_rng(2).standard_normal(x.shape)
    fd = (assembly.gradient(model, x + H_FD * d, s) - assembly.gradient(model, x - H_FD * d, s)) / (2 * H_FD)
    np.testing.assert_allclose(A @ d.reshape(-1), fd.reshape(-1), atol=REL * np.abs(fd).max())


def test_stiffness_rows_bound_the_hessian_at_rest_and_the_state_bound_grows_under_extension(model):
    x = np.c_[model.X, np.zeros(len(model.X))]                        # the rest state of s = 0
    L = model.rest_lengths(0.0)
    H = stvk.hessian(model, x, 0.0)
    rows = np.abs(H).reshape(len(H), 3, 3, 9).sum(axis=3).max(axis=2)   # per corner: max row sum
    true = np.bincount(model.T.reshape(-1), weights=rows.reshape(-1), minlength=model.n_vertices)
    bound = stvk.stiffness_rows(model, L, model.hinge_weights(0.0))
    np.testing.assert_allclose(true, bound, rtol=1e-12)                  # at rest it is that very bound
    stretched = stvk.state_stiffness_rows(model, 1.3 * x, 0.0)
    assert np.all(stretched > 1.3 * bound)                               # ~ (3 * 1.3^2 - 1) / 2 = 2.0 x


def test_small_strain_limit_is_the_neo_hookean_one():
    """For the incompressible sheet (lambda = 2 mu in plane stress) both energies are
    ``mu V (tr(M)^2 + tr(M^2)) + O(M^3)``: the relative difference falls like the strain."""
    m_st, m_nh = random_model("stvk"), random_model("neo_hookean")
    x0 = np.c_[m_st.X, np.zeros(len(m_st.X))]                          # rest state of s = 0 (flat reference)
    d = np.random.default_rng(5).standard_normal(x0.shape)
    d[:, 2] = 0.0                                                       # in plane: strains of order eps
    rel = []
    for eps in (1e-3, 1e-4, 1e-5):                                      # metric strains |g - I| ~ 44 eps
        x = x0 + eps * d
        e_st, e_nh = stvk.energy(m_st, x, 0.0), neo_hookean.energy(m_nh, x, 0.0)
        assert np.sum(e_nh) > 0
        rel.append(np.abs(e_st - e_nh).max() / np.abs(e_nh).max())
    assert rel[0] < 0.1                                                 # measured 5.2e-2 (strains ~4e-2)
    for a, b in zip(rel, rel[1:]):
        assert 0.08 < b / a < 0.12                                      # first order in eps: measured 0.101, 0.100


@pytest.mark.parametrize("backend", ["warp", "taichi"])
@pytest.mark.parametrize("s", [0.0, 0.5, 1.0])
def test_compiled_forces_and_energies_equal_numpy(model, backend, s):
    from morphsim.sim.backends import load_backend

    x = random_config(model)
    B = load_backend(backend)(model, device="cpu", precision="f64")
    B.set_state(x, np.zeros_like(x))
    f = R.forces(model, x, s)
    es, eb = B.energies(s)
    # measured (f64, s in {0, 0.5, 1}): forces within 4.0e-16 of max |f| (Warp 3.5e-16, Taichi 4.0e-16),
    # stretch energy within 1.3e-15 relative (Taichi's parallel sum; Warp 2.3e-16), bend 6.6e-16
    assert np.abs(B.forces(s) - f).max() <= 1e-14 * np.abs(f).max()
    assert abs(es - R.stretch_energy(model, x, s)) <= 1e-14 * R.stretch_energy(model, x, s)
    assert abs(eb - R.bend_energy(model, x, s)) <= 1e-14 * R.bend_energy(model, x, s)


@pytest.mark.slow
def test_cone_converges_under_stvk(tmp_path):
    import morphsim
    from morphsim.pipeline.run import run_scene
    from morphsim.theory.cones import cone
    from morphsim.theory.patterns import LCE, Circle
    from morphsim.validation.references import cone_r_min, fit_cone_half_angle

    scene = morphsim.load_scene("scenes/cone.yaml").with_overrides({"model.stretch": "stvk"})
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    assert res.summary["converged"], res.summary["message"]
    assert res.summary["strain"]["outside"]["p95"] <= 0.003             # measured 3.19e-4
    fit = fit_cone_half_angle(res.assembly.model.X, res.x, center=(0.0, 0.0), r_min=cone_r_min(0.01))
    exact = cone(Circle(), LCE(0.9)).half_angle
    assert abs(math.degrees(fit["half_angle"] - exact)) <= 0.05        # the bar; measured +0.0125 deg
