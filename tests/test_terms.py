"""morphsim/terms: each energy term's gradient against finite differences of its energy, its Hessian
against finite differences of its gradient, the projected Hessians positive semi-definite, the assembled
sparse Hessian equal to a dense assembly, and the stiffness bounds against the Hessians they bound.

Tolerances: central differences with step h = 1e-6 on O(1) coordinates have truncation error ~h^2 f'''
(1e-12 relative) and round-off ~eps f / h (1e-10 relative); the measured worst relative error is 5e-10
(Hessians) and 5e-10 (gradients), so 1e-7 is a bound that a wrong term (error O(1)) cannot meet.
"""
import numpy as np
import pytest

from morphsim.sim import terms
from morphsim.sim.terms import assembly, hinge, neo_hookean, springs
from test_reference import random_config, random_model

H_FD = 1e-6
REL = 1e-7


def _pairs():
    return [("springs", springs), ("springs", hinge), ("neo_hookean", neo_hookean)]


def _sample(k, count=12):
    return range(0, k, max(1, k // count))


def _central_differences(fun, x, el):
    """``(i, a, j, d fun[i] / d x[el[i, a], j])`` by central differences (step H_FD) for a sample of the
    elements ``i``, each corner ``a`` and coordinate ``j``; ``fun(x)`` returns per-element values."""
    for i in _sample(len(el)):
        for a in range(el.shape[1]):
            for j in range(3):
                xp, xm = x.copy(), x.copy()
                xp[el[i, a], j] += H_FD
                xm[el[i, a], j] -= H_FD
                yield i, a, j, (fun(xp)[i] - fun(xm)[i]) / (2 * H_FD)


@pytest.mark.parametrize("stretch,term", _pairs())
@pytest.mark.parametrize("s", [0.0, 0.6, 1.0])
def test_gradient_matches_energy_differences(stretch, term, s):
    model = random_model(stretch)
    x = random_config(model)
    el = term.elements(model)
    g = term.gradient(model, x, s)
    for i, a, j, fd in _central_differences(lambda y: term.energy(model, y, s), x, el):
        assert abs(fd - g[i, a, j]) <= REL * np.abs(g[i]).max()


@pytest.mark.parametrize("stretch,term", _pairs())
@pytest.mark.parametrize("s", [0.0, 0.6, 1.0])
def test_hessian_matches_gradient_differences(stretch, term, s):
    model = random_model(stretch)
    x = random_config(model)
    el = term.elements(model)
    H = term.hessian(model, x, s)
    for i, a, j, fd in _central_differences(lambda y: term.gradient(model, y, s), x, el):
        np.testing.assert_allclose(fd.reshape(-1), H[i][:, 3 * a + j], rtol=0, atol=REL * np.abs(H[i]).max())


def test_hinge_angle_hessian_matches_differences_of_the_angle_gradient():
    """The Hessian of theta alone (before the weights), against differences of dtheta/dx."""
    model = random_model("springs")
    x = random_config(model)
    _, _, Hs = hinge.angle_hessian(x, model.hinges)
    i = 3
    cols = []
    for c in range(4):
        for j in range(3):
            xp, xm = x.copy(), x.copy()
            xp[model.hinges[i, c], j] += H_FD
            xm[model.hinges[i, c], j] -= H_FD
            cols.append((hinge.angle_gradient(xp, model.hinges)[1][i] - hinge.angle_gradient(xm, model.hinges)[1][i])
                        .reshape(-1) / (2 * H_FD))
    J = np.array(cols).T
    assert np.abs(J - J.T).max() <= REL * np.abs(J).max()
    np.testing.assert_allclose(Hs[i], J, atol=REL * np.abs(J).max())


@pytest.mark.parametrize("stretch,term", _pairs())
def test_projected_hessian_is_psd_and_exact_where_convex(stretch, term):
    model = random_model(stretch)
    x = random_config(model)
    H = term.hessian(model, x, 0.7)
    P = term.hessian(model, x, 0.7, project=True)
    lam_p = np.linalg.eigvalsh(P)
    lam = np.linalg.eigvalsh(0.5 * (H + np.swapaxes(H, 1, 2)))
    scale = np.abs(H).max(axis=(1, 2))
    assert np.all(lam_p.min(axis=1) >= -1e-12 * scale)
    assert np.any(lam.min(axis=1) < -1e-6 * scale)                      # the random state is indefinite somewhere
    convex = lam.min(axis=1) >= 0
    if np.any(convex) and term is not springs:     # springs clamp their transverse part, not eigenvalues
        np.testing.assert_allclose(P[convex], H[convex], atol=1e-12 * scale.max())


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_assembled_hessian_matches_dense_assembly_and_gradient(stretch):
    model = random_model(stretch)
    x = random_config(model)
    s = 0.6
    P = assembly.HessianPattern(model)
    A = P.matrix(P.data(x, s, project=False)).toarray()
    D = np.zeros_like(A)
    for t in terms.active(model):
        el = t.elements(model)
        Hs = t.hessian(model, x, s)
        k, c = el.shape
        dof = (3 * el[:, :, None] + np.arange(3)).reshape(k, 3 * c)
        for i in range(k):
            D[np.ix_(dof[i], dof[i])] += Hs[i]
    np.testing.assert_allclose(A, D, atol=1e-13 * np.abs(D).max())
    np.testing.assert_allclose(np.diag(A), P.data(x, s, project=False)[P.diag], rtol=0, atol=0)
    # the assembled Hessian is the derivative of the assembled gradient: a directional difference
    d = np.random.default_rng(2).standard_normal(x.shape)
    fd = (assembly.gradient(model, x + H_FD * d, s) - assembly.gradient(model, x - H_FD * d, s)) / (2 * H_FD)
    np.testing.assert_allclose(A @ d.reshape(-1), fd.reshape(-1), atol=REL * np.abs(fd).max())
    # scattered a few elements at a time (SCATTER_CHUNK: large meshes), the same sums in another association:
    # an entry sums at most ~8 element terms, so they differ by at most 8 x 1.1e-16 of the largest entry
    whole = P.data(x, s, project=False)
    chunk, assembly.SCATTER_CHUNK = assembly.SCATTER_CHUNK, 7
    try:
        parts = P.data(x, s, project=False)
    finally:
        assembly.SCATTER_CHUNK = chunk
    assert len(model.T) > 7
    np.testing.assert_allclose(parts, whole, rtol=0, atol=1e-15 * np.abs(whole).max())


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_stiffness_rows_bound_the_hessian_at_rest(stretch):
    """At the programmed rest state (x at the rest lengths of s = 0) the Gershgorin rows bound each vertex's
    row sums of the true Hessian."""
    model = random_model(stretch)
    x = np.c_[model.X, np.zeros(len(model.X))]
    s = 0.0
    L, w = model.rest_lengths(s), model.hinge_weights(s)
    P = assembly.HessianPattern(model)
    A = np.abs(P.matrix(P.data(x, s, project=False)).toarray())
    rows = A.reshape(len(x), 3, -1).sum(axis=2).max(axis=1)
    bound = sum(t.stiffness_rows(model, L, w) for t in terms.active(model))
    assert np.all(rows <= bound * (1 + 1e-12))


@pytest.mark.parametrize("stretch", ["neo_hookean", "stvk"])
def test_membrane_closed_form_hessian_is_the_directional_one(stretch):
    """The neo-Hookean and StVK hessian's closed form (each module docstring's derivation, _membrane.corner_blocks)
    against hessian_F, which differentiates dE/dF one direction at a time, mapped to the corners: equal to
    round-off (measured 4.4e-16 / 2.1e-16 relative here, 5.7e-13 on a 79k-triangle cone for the neo-Hookean), and
    symmetric exactly."""
    from morphsim.sim.terms import _membrane, neo_hookean, stvk

    law = {"neo_hookean": neo_hookean, "stvk": stvk}[stretch]
    model = random_model(stretch)
    for s in (0.3, 1.0):
        x = random_config(model)
        ref = _membrane.corner_hessian(law.hessian_F, model, x, s)
        got = law.hessian(model, x, s)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
        assert np.array_equal(got, np.swapaxes(got, 1, 2))


def test_neo_hookean_state_bound_grows_under_compression():
    """phi = det(abar) / det(g) makes the membrane stiffer as a triangle is compressed: at half the rest
    lengths the state bound must exceed the rest bound (by about (1/0.5^2)^2 = 16 in the det term)."""
    model = random_model("neo_hookean")
    x = np.c_[model.X, np.zeros(len(model.X))]
    rest = neo_hookean.stiffness_rows(model, model.rest_lengths(0.0), model.hinge_weights(0.0))
    at_rest = neo_hookean.state_stiffness_rows(model, x, 0.0)
    squeezed = neo_hookean.state_stiffness_rows(model, 0.5 * x, 0.0)
    np.testing.assert_allclose(at_rest, rest, rtol=1e-10)
    assert squeezed.max() > 8 * rest.max()


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_per_triangle_energies_match_the_reference_split(stretch):
    """The output fields (run.py) come from the terms: per-triangle stretch and half of each hinge's energy
    on each of its triangles, against morphsim/sim/reference.py's own split (the same sums: round-off)."""
    from morphsim.sim import reference as R

    model = random_model(stretch)
    x = random_config(model)
    es, eb = assembly.per_triangle_energies(model, x, 0.7)
    rs, rb_h = R.element_energies(model, x, 0.7)
    np.testing.assert_allclose(es, rs, rtol=1e-12, atol=0)
    np.testing.assert_allclose(eb, R.bend_energy_per_triangle(model, x, 0.7), rtol=1e-12, atol=1e-300)
    assert np.sum(eb) == pytest.approx(np.sum(rb_h), rel=1e-12)
