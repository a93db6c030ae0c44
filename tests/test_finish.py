"""The second-order finish (morphsim/solvers/newton.py) and its hand-over from dynamic relaxation.

* On a small stitched scene (spirals.yaml, a log-spiral and a circle pattern across a traced interface,
  at edge 0.08) the default ``finish: newton`` reaches the residual target 1e-8 and the same state as
  ``finish: dynamic`` run to a tight force tolerance: same branch (tips up), energy not higher, shape
  within 1e-3 of the domain size after the best rigid alignment.
* The residual reported is the backend's own (the kernels' forces at the finished state agree with the
  NumPy terms to round-off).
* The factor (CHOLMOD via cvxopt) against a dense solve on an SPD system, with its symbolic analysis reused
  for a second matrix on the same pattern; its "not positive definite" answer for an indefinite one.
* The compiled (Warp) springs, hinge and membrane Hessians against the NumPy ones, entry by entry.
"""
import numpy as np
import pytest

from morphsim.solvers.factor import Factor
from morphsim.solvers.newton import newton
from morphsim.pipeline.run import run_scene
from morphsim.sim.terms import assembly
from morphsim.validation.references import shape_rms
from scene_helpers import small_spirals
from test_reference import random_config, random_model


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("finish")
    newton_run = run_scene(small_spirals(), out_dir=str(out / "newton"))
    # the dynamic reference, driven far below its default tolerance so that the two states are comparable
    dyn_run = run_scene(small_spirals(finish="dynamic", tol_force=1e-7, tol_kinetic=1e-14, max_steps=400000),
                        out_dir=str(out / "dynamic"))
    return newton_run, dyn_run


def test_newton_finish_reaches_the_target_residual(both):
    s = both[0].summary
    assert s["converged"], s["message"]
    assert s["residual"] <= 1e-8
    nw = s["phases"]["newton"]
    assert nw["iterations"] >= 1 and nw["reason"] == "converged"
    # the kernels' forces and the NumPy terms at the finished state give the same residual (round-off: the
    # forces are sums of element forces ~1e4 times larger than the residual force, relative round-off 1e-16
    # each, so the two routes differ by ~1e-12 in residual units)
    assert nw["backend_residual"] == pytest.approx(nw["residual"], rel=1e-3, abs=1e-10)
    assert nw["terms_residual"] == pytest.approx(nw["residual"], rel=1e-3, abs=1e-10)
    assert s["phases"]["dynamic"]["steps"] < both[1].summary["steps"]


def test_newton_and_dynamic_reach_the_same_state(both):
    a, b = both
    ea = a.summary["stretch_energy"] + a.summary["bend_energy"]
    eb = b.summary["stretch_energy"] + b.summary["bend_energy"]
    assert b.summary["converged"], b.summary["message"]
    assert ea <= eb * (1 + 1e-3)
    X = a.assembly.model.X
    # tips: both centres of the scene up in both runs (the buckle: up branch)
    for c in a.assembly.centers:
        i = int(np.argmin(np.hypot(*(X - c).T)))
        for run in (a, b):
            zc = run.x[:, 2] - run.x[:, 2].mean()
            assert zc[i] > 0
    assert shape_rms(a.x, b.x, np.ones(len(X), bool)) < 1e-3 * 2.0      # domain size: the unit disc's diameter


def test_factor_solves_spd_systems_and_flags_indefinite():
    model = random_model("springs")
    x = random_config(model)
    P = assembly.HessianPattern(model)
    F = Factor(P)
    b = np.random.default_rng(0).standard_normal(P.n3)
    for shift in (1e-3, 1.0):                      # the second factorisation reuses the symbolic analysis
        data = P.data(x, 0.5, project=True)
        data[P.diag] += shift * np.abs(data).max()
        assert F.factor(data)
        A = P.matrix(data).toarray()
        d = F.solve(b)
        # backward error of a Cholesky solve: a small multiple of eps times the condition number
        cond = np.linalg.cond(A)
        assert np.linalg.norm(A @ d - b) <= 1e3 * np.finfo(float).eps * cond * np.linalg.norm(b)
        np.testing.assert_allclose(d, np.linalg.solve(A, b), rtol=0, atol=1e3 * np.finfo(float).eps * cond * np.abs(d).max())
    assert not F.factor(-data)                     # negative definite: no Cholesky factor
    indefinite = data.copy()
    indefinite[P.diag[0]] = -1.0                   # one negative pivot
    assert not F.factor(indefinite)


def test_factor_values_are_in_cvxopts_storage_order_and_the_shift_lands_on_the_diagonal():
    """The Factor writes the lower triangle's CSR values straight into cvxopt's storage (compressed columns):
    the order is cvxopt's own (each entry tagged with its CSR position and passed as triplets, cvxopt sorts
    them), and ``factor(H, shift)`` factorises the same matrix as ``factor(H + diag(shift))``, leaving ``H`` as
    it was."""
    from cvxopt import matrix, spmatrix

    model = random_model("springs")
    x = random_config(model)
    P = assembly.HessianPattern(model)
    F = Factor(P)
    # a symmetric CSR is its own CSC: the entry at CSR (r, c) is (row c, column r); the lower triangle c >= r
    cols = np.repeat(np.arange(P.n3), np.diff(P.indptr))
    low = np.nonzero(P.indices >= cols)[0]
    tags = spmatrix(matrix(low.astype(float) + 1.0), matrix(P.indices[low].astype(np.intp)), matrix(cols[low]),
                    (P.n3, P.n3))
    np.testing.assert_array_equal(np.flatnonzero(F._lower), np.array(tags.V, dtype=float).ravel().astype(np.int64) - 1)
    data = P.data(x, 0.5, project=True)
    shift = np.random.default_rng(3).uniform(0.5, 1.0, P.n3) * 1e-2 * np.abs(data).max()
    kept = data.copy()
    b = np.random.default_rng(4).standard_normal(P.n3)
    assert F.factor(data, shift)
    np.testing.assert_array_equal(data, kept)
    d1 = F.solve(b)
    shifted = data.copy()
    shifted[P.diag] += shift
    assert F.factor(shifted)
    np.testing.assert_array_equal(F.solve(b), d1)        # the same values in the same order: the same bits
    # values handed over in a list are taken out and freed before the factorisation (the large meshes' peak)
    import weakref

    held = [data.copy()]
    gone = weakref.ref(held[0])
    F.load(held, shift)
    assert held == [] and gone() is None
    assert F.numeric()
    np.testing.assert_array_equal(F.solve(b), d1)


def test_the_nested_dissection_ordering_is_a_vertex_permutation_and_solves_alike(monkeypatch):
    """Large patterns (ND_DOFS) order by METIS's nested dissection of the vertex graph: a permutation of the
    unknowns keeping each vertex's three coordinates together, and the factor solves as CHOLMOD's AMD one
    does (both backward-stable: the difference a small multiple of eps times the condition number)."""
    import morphsim.solvers.factor as fac

    model = random_model("springs")
    x = random_config(model)
    P = assembly.HessianPattern(model)
    perm = fac.vertex_nested_dissection(P)
    assert np.array_equal(np.sort(perm), np.arange(P.n3))
    assert np.array_equal(perm.reshape(-1, 3) % 3, np.tile(np.arange(3), (P.n3 // 3, 1)))
    assert np.all(np.diff(perm.reshape(-1, 3), axis=1) == 1)
    data = P.data(x, 0.5, project=True)
    data[P.diag] += 1e-2 * np.abs(data).max()
    b = np.random.default_rng(1).standard_normal(P.n3)
    amd = Factor(P)
    assert amd._perm is None and amd.factor(data)
    monkeypatch.setattr(fac, "ND_DOFS", 0)
    nd = Factor(P)
    assert nd._perm is not None and nd.factor(data)
    A = P.matrix(data).toarray()
    cond = np.linalg.cond(A)
    da, dn = amd.solve(b), nd.solve(b)
    np.testing.assert_allclose(dn, da, rtol=0, atol=1e3 * np.finfo(float).eps * cond * np.abs(da).max())
    assert not nd.factor(-data)


def test_pattern_slots_are_where_each_element_entry_lands():
    """The pattern stores one CSR position per element block (plus each vertex's row length); the entries it
    expands to are, for every element entry (k, a, d, b, e), the CSR position of row 3 v_a + d, column
    3 v_b + e, found here by searching the row's column indices (and the kernels, which read the same arrays,
    agree with NumPy: test_compiled_hessians_equal_the_numpy_ones)."""
    model = random_model("neo_hookean")
    P = assembly.HessianPattern(model)
    assert P.block.dtype == np.int32 and P.row_len.dtype == np.int32
    for t in P.terms:
        el = t.elements(model)
        k, c = el.shape
        got = P.slots(t).reshape(k, c, 3, c, 3)
        ref = np.empty_like(got)
        for kk in range(k):
            for a in range(c):
                for d in range(3):
                    r = 3 * el[kk, a] + d
                    cols = P.indices[P.indptr[r]:P.indptr[r + 1]]
                    for b in range(c):
                        ref[kk, a, d, b] = P.indptr[r] + np.searchsorted(cols, 3 * el[kk, b] + np.arange(3))
        assert np.all(P.indices[ref] == 3 * el[:, None, None, :, None] + np.arange(3))   # the search found them
        np.testing.assert_array_equal(got, ref)


def test_hinges_assembled_in_chunks_give_the_same_hessian(monkeypatch):
    """The compiled hinge Hessian holds the angle Jacobians of HINGE_CHUNK hinges at a time: a chunk smaller
    than the mesh's hinges (and not dividing their number) gives the identical values (same order of sums)."""
    from morphsim.sim.terms import compiled as cmp

    model = random_model("springs")
    x = random_config(model)
    ref = assembly.HessianPattern(model).data(x, 0.7, False, True)
    nh = len(model.hinges)
    monkeypatch.setattr(cmp, "HINGE_CHUNK", 7)
    assert nh > 7 and nh % 7
    np.testing.assert_array_equal(assembly.HessianPattern(model).data(x, 0.7, False, True), ref)


def test_step_cap_scales_down_far_moves():
    """A Newton direction moving a vertex further than STEP_CAP of its local edge is scaled to it; one within
    is left as it is.  local_edge is the smallest mean (shorter of reference and programmed) edge of a vertex's
    triangles, from the model's own lengths."""
    import morphsim.solvers.newton as nt

    model = random_model("springs")
    le = nt.local_edge(model)
    per_tri = np.minimum(model.rest0, model.rest1).mean(axis=1)
    v = int(model.T[0, 0])
    assert le[v] == pytest.approx(per_tri[np.any(model.T == v, axis=1)].min(), rel=1e-15)
    cap = nt.STEP_CAP * le
    d = np.zeros(3 * len(le))
    d[3 * v] = 4.0 * cap[v]
    out, capped = nt._capped(d, cap)
    assert capped and np.max(np.abs(out)) == pytest.approx(cap[v], rel=1e-14)
    out, capped = nt._capped(0.5 * out, cap)
    assert not capped


def test_the_step_cap_grows_where_the_quadratic_model_holds():
    """The step cap is a trust region (CAP_GROW): from a flat sheet stretched to three times its size, unactuated
    (s = 0, the minimum a congruent copy of the flat reference), Newton with the cap reaches the minimum in
    fewer iterations than any path under the fixed cap could.  Bound: a step moves each vertex by at most the
    largest cap c and the mass centroid by at most c, so a vertex's distance from the centroid changes by at
    most 2 c a step; the minimum has each vertex at its reference distance, a third of the start's."""
    import morphsim.solvers.newton as nt
    from morphsim.pipeline.assemble import assemble

    model = assemble(small_spirals()).model
    X = np.c_[np.asarray(model.X, dtype=float)[:, :2], np.zeros(model.n_vertices)]
    C = (model.mass[:, None] * X).sum(axis=0) / model.mass.sum()
    x0 = C + 3.0 * (X - C)
    c = float(np.max(nt.STEP_CAP * nt.local_edge(model)))
    fixed_cap_bound = 2.0 * np.max(np.linalg.norm(X - C, axis=1)) / (2.0 * c)
    nr = newton(model, x0, 0.0, step_cap=nt.STEP_CAP, lam_dec=nt.LAM_DEC_LOCAL)
    assert nr.converged and nr.capped >= 1
    assert nr.iterations < fixed_cap_bound / 2, (nr.iterations, fixed_cap_bound)
    assert max(h["step"] for h in nr.history) > 4.0 * c                  # the radius grew past the base cap
    assert nt.cap_radius(1.0, True, 1.0, 1.0) == nt.CAP_GROW and nt.cap_radius(nt.CAP_MAX, True, 1.0, 1.0) == nt.CAP_MAX
    assert nt.cap_radius(4.0, False, 0.5, 1.0) == 4.0 / nt.CAP_GROW and nt.cap_radius(1.0, True, 0.5, 1.0) == 1.0
    assert nt.cap_radius(4.0, True, 1.0, 2.0) == 4.0                     # capped but poorly predicted: held


def test_cg_on_a_reused_factor_solves_the_shifted_system():
    """The large-mesh step (REUSE_DOFS): CG preconditioned with the factor of another shift solves
    (H + lam M) d = b to REUSE_RTOL, and meets negative curvature where the shifted matrix is indefinite."""
    import morphsim.solvers.newton as nt

    model = random_model("springs")
    x = random_config(model)
    P = assembly.HessianPattern(model)
    H = P.data(x, 0.5, project=True)
    mdof = np.repeat(model.mass, 3)
    lam_f = 1e-2 * np.abs(H).max() / mdof.max()
    A = H.copy()
    A[P.diag] += 2.0 * lam_f * mdof                  # the factor of a shift twice the system's
    F = Factor(P)
    assert F.factor(A) and F.ready
    Hm = P.matrix(H)
    b = np.random.default_rng(2).standard_normal(P.n3)
    counts = {"cg_iterations": 0, "reused": 0}
    d = nt._reused_solve(F, Hm, lam_f, mdof, b, counts)
    assert d is not None and counts["reused"] == 1 and 1 <= counts["cg_iterations"] <= nt.REUSE_MAX_CG
    r = Hm @ d + lam_f * mdof * d - b
    assert np.linalg.norm(r) <= nt.REUSE_RTOL * np.linalg.norm(b)
    assert nt._reused_solve(F, P.matrix(-H), lam_f, mdof, b, counts) is None     # negative definite
    # the direction of negative curvature it met (Steihaug's): p . A p <= 0 for A = -H + lam M, and p . r >= 0
    # for CG's residual (r = b at the first iteration, where CG's iterate x is 0 and p = F^-1 b: b . F^-1 b > 0)
    neg = []
    A = P.matrix(-H)
    assert nt._reused_solve(F, A, lam_f, mdof, b, counts, negative=neg) is None and len(neg) == 1
    xk, p = neg[0]
    assert not np.any(xk) and float(p @ (A @ p) + lam_f * p @ (mdof * p)) <= 0.0 and float(p @ b) > 0.0
    # Steihaug's step x + tau p to the trust region's edge: the largest vertex move is the cap, and the curvature
    # handed to the line search is d . H d (here with H -> -H, any symmetric matrix, and a non-zero iterate x)
    cap = nt.STEP_CAP * nt.local_edge(model)
    rng = np.random.default_rng(5)
    x0 = 1e-3 * cap.min() * rng.standard_normal(P.n3)
    Hx, Hp = A @ x0, A @ p
    c = {"negative_curvature": 0}
    packed = (x0, p, float(x0 @ Hx), float(x0 @ Hp), float(p @ Hp))
    d, capped, curv = nt._scaled(packed, "negative", cap, model, c, None)
    move = np.sqrt(np.sum(d.reshape(-1, 3) ** 2, axis=1))
    assert capped and c["negative_curvature"] == 1 and np.max(move / cap) == pytest.approx(1.0, rel=1e-12)
    tau = (d - x0) @ p / (p @ p)
    np.testing.assert_allclose(d, x0 + tau * p, rtol=0, atol=1e-14 * np.abs(d).max())
    assert tau > 0 and curv(d) == pytest.approx(float(d @ (A @ d)), rel=1e-10)
    d2, _, _ = nt._scaled(packed, "negative", None, model, c, None)   # no cap given: STEP_CAP local edges
    np.testing.assert_allclose(d2, d, rtol=1e-12)
    # an iterate already beyond the cap is scaled to it (tau 0)
    d3, _, _ = nt._scaled((1e3 * x0,) + packed[1:], "negative", cap, model, c, None)
    np.testing.assert_allclose(d3 / np.linalg.norm(d3), x0 / np.linalg.norm(x0), rtol=1e-12)


def test_cg_forcing_and_the_rate_that_gives_up_early():
    """CG's target on a reused factor is the inexact-Newton forcing term min(ETA_MAX, residual), never below
    REUSE_RTOL; CG gives up as soon as its rate over the last REUSE_RATE_WINDOW iterations, continued, leaves
    the target out of reach within REUSE_MAX_CG (a stalled or slow residual), and goes on where it reaches
    it."""
    import morphsim.solvers.newton as nt

    assert nt.forcing(3.0) == nt.ETA_MAX and nt.forcing(1e-3) == 1e-3 and nt.forcing(1e-9) == nt.REUSE_RTOL
    w = nt.REUSE_RATE_WINDOW
    stalled = [1.0] + [0.5] * w
    assert nt._out_of_reach(stalled, 1e-2)
    # a rate of 0.5 an iteration reaches 1e-5 after log2(1e5) = 16.6 iterations in all
    fast = [0.5 ** k for k in range(w + 1)]
    assert (16.6 <= nt.REUSE_MAX_CG) and not nt._out_of_reach(fast, 1e-5)
    # a rate of 0.9 needs 109 iterations for 1e-5
    slow = [0.9 ** k for k in range(w + 1)]
    assert nt._out_of_reach(slow, 1e-5) and not nt._out_of_reach(slow, 0.9 ** (nt.REUSE_MAX_CG - 1))
    # the rate is the smallest residual's: a rise after a fast fall is not a stall, a plateau is
    rise = [0.5 ** k for k in range(w)] + [0.5 ** (w - 3)]
    assert not nt._out_of_reach(rise[:-1] + [0.5 ** w], 1e-5) and not nt._out_of_reach(rise, 0.5 ** 12)
    plateau = [1.0, 0.5, 0.4, 0.4, 0.4, 0.4, 0.4]
    assert nt._out_of_reach(plateau, 1e-5)


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean", "stvk"])
def test_compiled_hessians_equal_the_numpy_ones(stretch, monkeypatch):
    """Warp kernels (morphsim/sim/terms/compiled.py) against the NumPy definitions: the same formulas in another
    order of operations, so they agree to round-off (relative 1e-12 of the largest entry; measured ~1e-16 for the
    springs, 2.8e-15 for the neo-Hookean and 4.8e-16 for the StVK membrane, whose kernel sums its products in another
    order).  The membranes' ``convex`` modification (their projected element Hessians) is NumPy in both."""
    from morphsim.sim.terms import compiled as cmp
    ran = []                                     # the terms the kernels assembled (not a NumPy fallback)
    add = cmp.HessianKernels.add
    monkeypatch.setattr(cmp.HessianKernels, "add", lambda self, name, *a, **k: (ran.append(name), add(self, name, *a, **k)))
    model = random_model(stretch)
    x = random_config(model)
    P = assembly.HessianPattern(model)
    for s in (0.3, 1.0):
        ref = P.data(x, s, project=False)
        ran.clear()
        got = P.data(x, s, project=False, compiled=True)
        assert ran == [stretch, "hinge"]
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        # the convex modification: the membrane projected (the springs' compressive transverse stiffness
        # dropped), the bending's Gauss-Newton part
        ref = P.data(x, s, project=False, convex=True)
        got = P.data(x, s, project=False, compiled=True, convex=True)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_newton_from_a_perturbed_minimum_returns_to_it(both):
    """A converged state plus a small random perturbation: Newton returns to the same energy (the
    quadratic phase: a handful of iterations) and the same positions up to a rigid motion."""
    run = both[0]
    model = run.assembly.model
    x0 = run.x
    rng = np.random.default_rng(4)
    xp = x0 + 1e-3 * rng.standard_normal(x0.shape)
    nr = newton(model, xp, 1.0)
    assert nr.converged, nr.message
    E0 = assembly.energy(model, x0, 1.0)
    assert nr.energy == pytest.approx(E0, rel=1e-6)
    assert shape_rms(nr.x, x0, np.ones(len(x0), bool)) < 1e-4


@pytest.mark.parametrize("solver", [{"backend": "warp"}, {"precision": "f32"}])
def test_newton_finish_on_other_backends_reaches_the_same_minimum(both, tmp_path, solver):
    """The finish evaluates energies and forces with the run's backend when it is float64 (Warp here) and
    with the NumPy terms otherwise (a float32 Taichi run): both reach the residual target and the Taichi
    float64 run's minimum.  The ramps differ by round-off (or float32 arithmetic), the minimum does not:
    at residual 1e-8 the energy is within ~1e-12 relative of its minimum (quadratic in the distance), a
    different equilibrium would differ by far more than the 1e-6 allowed here."""
    ref = both[0].summary
    run = run_scene(small_spirals(**solver), out_dir=str(tmp_path))
    s = run.summary
    assert s["converged"], s["message"]
    assert s["residual"] <= 1e-8
    e_ref = ref["stretch_energy"] + ref["bend_energy"]
    assert s["stretch_energy"] + s["bend_energy"] == pytest.approx(e_ref, rel=1e-6)


def test_the_convex_hessian_is_psd_projected_membrane_plus_gauss_newton_bending_and_rescues_a_compressed_start(
        monkeypatch):
    """The modified Hessian of large meshes (CONVEXIFY_FAILS): the membrane terms' element Hessians projected
    to positive semi-definite plus the bending's Gauss-Newton part 2 w grad theta grad theta^T (entry by
    entry against those NumPy definitions), positive semi-definite as a whole.  From a sheet compressed by
    20 % in its plane (springs in compression: the exact Hessian indefinite), Newton on the large-mesh path
    (REUSE_DOFS lowered to this mesh) modifies its Hessian, steps along negative curvature and converges to
    residual 1e-8."""
    import morphsim.solvers.newton as nt
    from morphsim.sim.scales import bending_omega
    from morphsim.sim.terms import REGISTRY
    from morphsim.sim.terms.hinge import angle_gradient

    model = random_model("springs")
    P = assembly.HessianPattern(model)
    x = random_config(model)
    x[:, :2] *= 0.8
    springs, hinge = REGISTRY["springs"], REGISTRY["hinge"]
    _, g = angle_gradient(x, model.hinges)
    gv = g.reshape(len(model.hinges), 12)
    gn = (2.0 * model.hinge_weights(1.0))[:, None, None] * gv[:, :, None] * gv[:, None, :]
    ref = (np.bincount(P.slots(springs), weights=springs.hessian(model, x, 1.0, project=True).reshape(-1),
                       minlength=len(P.indices))
           + np.bincount(P.slots(hinge), weights=gn.reshape(-1), minlength=len(P.indices)))
    for compiled in (False, True):
        got = P.data(x, 1.0, project=False, compiled=compiled, convex=True)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    lo = np.linalg.eigvalsh(P.matrix(ref).toarray())
    assert lo.min() >= -1e-12 * np.abs(lo).max()
    exact = P.matrix(P.data(x, 1.0, project=False)).toarray()
    assert np.linalg.eigvalsh(exact).min() < 0.0                   # the compressed start is non-convex
    monkeypatch.setattr(nt, "REUSE_DOFS", 0)
    nr = newton(model, x, 1.0, lam0=nt.LAM_MIN * bending_omega(model) ** 2)
    assert nr.convexified >= 1 and nr.converged, (nr.convexified, nr.message)
    # CG on the exact Hessian, preconditioned by the modified one's factor, meets its negative curvature and
    # steps along it (measured: 13 of 28 steps, 32 factorisations; before, 86 iterations and 176 factorisations, 110
    # of them failed)
    assert nr.negative_curvature >= 1
