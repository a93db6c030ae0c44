"""Constraints and loads (``constraints:``, ``loads:``; morphsim/scene/experiment.py, morphsim/pipeline/loads.py):
clamped coordinates stay put in the dynamics and the Newton finish, the reaction at the clamp balances the
load, a small load deflects the clamped strip in proportion to it, and bad keys are named.

The tip deflection against beam theory is a measurement, not asserted here (tools/cantilever.py,
docs/cantilever.md): a wide plate's fitted bending stiffness is 0.93-0.97 of the plate modulus (the
relaxed hinge model), a narrow strip bends as a beam with free anticlastic curvature (README, "Constraints
and loads").
"""
import numpy as np
import pytest

from morphsim.base.errors import SceneError
from morphsim.pipeline.run import run_scene
from morphsim.scene.parse import parse_scene
from morphsim.sim.terms import assembly


def _cantilever(g=2.6667e-6, fix="all", side="left", width=0.2, **extra):
    raw = {"name": "cantilever", "material": {"lambda_par": 1.0, "lambda_perp": 1.0, "thickness": 0.01},
           "domain": {"rectangle": {"width": 1.0, "height": width}}, "mesh": {"edge": 0.02},
           "patterns": {"A": {"kind": "uniform", "angle": 0.0, "buckle": "none"}},
           "constraints": [{"clamp": side, "fix": fix}], "loads": {"gravity": [0.0, 0.0, -g]},
           "output": {"every": 500, "record": False}}
    raw.update(extra)
    return raw


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for g in (2.6667e-6, 5.3334e-6):
        d = tmp_path_factory.mktemp("cant")
        out[g] = run_scene(parse_scene(_cantilever(g)), out_dir=str(d))
    return out


def test_the_clamp_holds_and_balances_the_weight(runs):
    res = runs[2.6667e-6]
    s, m, x = res.summary, res.assembly.model, res.x
    assert s["converged"] and s["residual"] < 1e-8
    held = m.free[:, 0] == 0.0
    # the side's row and the next (within one edge): the slope is held too
    x0 = m.X[:, 0].min()
    assert np.all(held[m.X[:, 0] == x0]) and np.any(m.X[held, 0] > x0 + 0.5 * 0.02)
    np.testing.assert_array_equal(x[held], np.c_[m.X[held], np.zeros(held.sum())])
    # equilibrium: on a free vertex -dE/dx + f_ext = 0; on a held one the clamp adds its reaction
    # R = dE/dx - f_ext.  The elastic forces sum to zero (translation invariance), so sum R = -weight
    g_int = assembly.gradient(m, x, 1.0)
    weight = m.f_ext.sum(axis=0)
    scale = np.abs(weight).sum()
    np.testing.assert_allclose(g_int.sum(axis=0), 0.0, atol=1e-10 * scale)
    reaction = (g_int[held] - m.f_ext[held]).sum(axis=0)
    # reaction + weight is minus the sum of the free vertices' residual forces (each below 1e-8 mu h edge):
    # the bar is 1 %; measured 3.9e-4 relative
    np.testing.assert_allclose(reaction, -weight, atol=1e-2 * scale)


def test_a_small_load_deflects_in_proportion(runs):
    tips = {}
    for g, res in runs.items():
        X = res.assembly.model.X
        tips[g] = -res.x[X[:, 0] > X[:, 0].max() - 1e-9, 2].mean()
    g1, g2 = sorted(tips)
    # deflection / length 1.2 %: the nonlinearity is O(delta^2 / L^2) ~ 1e-4 (measured ratio 1.9992)
    assert tips[g2] / tips[g1] == pytest.approx(2.0, rel=2e-3)
    assert tips[g1] > 0                                  # it hangs down


def test_z_only_pins_let_the_sheet_slide(tmp_path):
    res = run_scene(parse_scene(_cantilever(fix="z")), out_dir=str(tmp_path))
    m = res.assembly.model
    held = m.free[:, 2] == 0.0
    assert np.all(m.free[held, :2] == 1.0)
    np.testing.assert_array_equal(res.x[held, 2], 0.0)   # the heights are held


@pytest.mark.parametrize("change,match", [
    ({"constraints": [{"clamp": "front"}]}, r"constraints\[0\].clamp = 'front': boundary, a side of the rectangle"),
    ({"constraints": [{"clamp": "left", "fix": "xy"}]}, r"constraints\[0\].fix = 'xy': allowed: all, z"),
    ({"constraints": [{"clamp": {"box": [[0.6, 0.0], [0.7, 0.1]]}}]}, r"constraints\[0\].clamp: selects no vertex"),
    ({"constraints": [{"fix": "z"}]}, r"constraints\[0\].clamp: missing"),
    ({"loads": {"gravity": [0, -1]}}, r"loads.gravity = \[0, -1\]: expected \[x, y, z\]"),
    ({"loads": {"weight": 1}}, r"loads.weight: unknown key"),
    ({"domain": {"disc": {"radius": 1.0}}}, r"constraints\[0\].clamp = 'left': a named side needs domain: rectangle"),
])
def test_bad_experiment_keys_are_named(change, match, tmp_path):
    raw = _cantilever()
    raw.update(change)
    with pytest.raises(SceneError, match=match):
        run_scene(parse_scene(raw), out_dir=str(tmp_path))


def _cone_on_table(**table):
    return {"name": "cone_on_table", "material": {"lambda_par": 0.9, "thickness": 0.01},
            "domain": {"disc": {"radius": 1.0}}, "mesh": {"edge": 0.05},
            "patterns": {"A": {"kind": "circle", "center": [0.0, 0.0], "buckle": "up"}},
            "loads": {"gravity": [0.0, 0.0, -1.0e-6]}, "contact": {"table": table},
            "output": {"every": 500, "record": False}}


def test_a_cone_actuating_on_a_table_rests_on_it(tmp_path):
    res = run_scene(parse_scene(_cone_on_table(z=0.0)), out_dir=str(tmp_path))
    s, x = res.summary, res.x
    assert s["converged"] and s["strain"]["outside"]["p95"] <= 3e-3
    size = float(np.max(np.ptp(res.assembly.mesh.V, axis=0)))
    # the penalty is set so that the whole weight on one vertex sinks it by 1e-6 of the size; shared
    # by the rim it sinks less (measured 9.8e-7 of 2e-6 at edge 0.04)
    assert x[:, 2].min() >= -1e-6 * size
    assert s["table_penetration_max"] <= 1e-6 * size
    # the table carries the weight: the bar is 1 %; measured 1e-13 relative
    weight = -s["total_load"][2]
    assert s["table_reaction"][2] == pytest.approx(weight, rel=1e-2)
    # a cone with its tip up stands on its rim
    X = res.assembly.model.X
    low = np.argsort(x[:, 2])[:20]
    assert np.all(np.hypot(*X[low].T) > 0.9)


def test_the_table_penalty_gradient_agrees_with_energy_differences():
    from morphsim.pipeline.assemble import assemble
    from morphsim.solvers.energies import NumpyEnergy

    asm = assemble(parse_scene(_cone_on_table(z=0.02)))
    m = asm.model
    rng = np.random.default_rng(0)
    x = np.c_[m.X, 0.03 * rng.standard_normal(len(m.X))]           # about half the vertices below z = 0.02
    ev = NumpyEnergy(m)
    g = ev.gradient(x, 1.0)
    h = 1e-7
    for i in rng.choice(len(x), 8, replace=False):
        xp, xm = x.copy(), x.copy()
        xp[i, 2] += h
        xm[i, 2] -= h
        fd = (ev.energy(xp, 1.0) - ev.energy(xm, 1.0)) / (2 * h)
        assert abs(fd - g[i, 2]) <= 1e-6 * np.abs(g).max()


def test_a_table_needs_a_load():
    raw = _cone_on_table(z=0.0)
    del raw["loads"]
    from morphsim.pipeline.assemble import assemble

    with pytest.raises(SceneError, match=r"contact.table: nothing presses the sheet on the table"):
        assemble(parse_scene(raw))


# ----------------------------------------------------------------------------------------------
# two slides (contact.slides): the upper one moves down with the actuation to the gap
# ----------------------------------------------------------------------------------------------
def _dome_between_slides(**slides):
    return {"name": "squashed_dome", "material": {"kind": "gel", "swelling": "1 / (1 + r**2 / 4)", "thickness": 0.01},
            "domain": {"disc": {"radius": 1.0}}, "mesh": {"edge": 0.06},
            "patterns": {"cap": {"center": [0.0, 0.0], "curvature": -1.0}},
            "contact": {"slides": dict({"gap": 0.25}, **slides)}, "output": {"every": 500, "record": False}}


def test_a_dome_squashed_between_slides_stays_in_the_gap(tmp_path):
    res = run_scene(parse_scene(_dome_between_slides()), out_dir=str(tmp_path))
    s, x = res.summary, res.x
    assert s["converged"] and s["residual"] <= 1e-8
    size = float(np.max(np.ptp(res.assembly.mesh.V, axis=0)))
    # the stated penetration (1e-6 of the size) holds on both slides, after the finish's penalty rounds
    assert x[:, 2].min() >= -1e-6 * size and x[:, 2].max() <= 0.25 + 1e-6 * size
    assert s["slides"]["penetration_max"] <= 1e-6 * size and s["contact_rounds"]
    # the free cap is 0.4 high: the upper slide presses it, and nothing else loads the sheet, so the two
    # slides' forces balance to the finish's residual (measured 1e-12 relative)
    lo, up = s["slides"]["lower"][2], s["slides"]["upper"][2]
    assert lo > 0 and up < 0 and s["slides"]["touching"][1] > 0
    assert abs(lo + up) <= 1e-6 * lo
    assert s["strain_bar"] is None and s["strain_ok"]


def test_the_slides_penalty_gradient_and_stiffness_agree_with_differences():
    from dataclasses import replace

    from morphsim.pipeline.assemble import assemble
    from morphsim.solvers.energies import NumpyEnergy

    m = assemble(parse_scene(_dome_between_slides(start=0.5))).model
    m = replace(m, table_z=0.01)
    s = 0.5                                      # the upper slide half way down: z = 0.375
    rng = np.random.default_rng(1)
    x = np.c_[m.X, 0.375 * rng.random(len(m.X)) * 2 - 0.1]     # vertices below, between and above
    ev = NumpyEnergy(m)
    g = ev.gradient(x, s)
    kz = m.contact_stiffness_z(x, s)
    h = 1e-7
    hit = np.nonzero((m.table_penetration(x) > 1e-3) | (m.slide_penetration(x, s) > 1e-3))[0]
    assert len(hit) > 10
    for i in rng.choice(hit, 8, replace=False):
        xp, xm = x.copy(), x.copy()
        xp[i, 2] += h
        xm[i, 2] -= h
        fd = (ev.energy(xp, s) - ev.energy(xm, s)) / (2 * h)
        assert abs(fd - g[i, 2]) <= 1e-6 * np.abs(g).max()
        # the penalty's second derivative against differences of its force (the elastic part cancels)
        fdk = -(m.contact_force_z(xp, s)[i] - m.contact_force_z(xm, s)[i]) / (2 * h)
        assert fdk == pytest.approx(kz[i], rel=1e-6)


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_the_kernels_push_as_the_slides_do(backend):
    from morphsim.pipeline.assemble import assemble
    from morphsim.pipeline.run import make_backend
    from morphsim.solvers.energies import NumpyEnergy

    scene = parse_scene(_dome_between_slides(start=0.5))
    m = assemble(scene).model
    be, _ = make_backend(m, dict(scene.solver, backend=backend, precision="f64"))
    rng = np.random.default_rng(2)
    for s in (0.3, 1.0):
        x = np.c_[m.X, 0.5 * rng.random(len(m.X)) - 0.05]
        be.set_state(x, np.zeros_like(x))
        f = be.forces(s)
        g = NumpyEnergy(m).gradient(x, s)
        assert np.any(m.slide_penetration(x, s) > 0) and np.any(m.table_penetration(x) > 0)
        # f64 kernels against the NumPy terms: round-off of the force sums (measured ~1e-16 relative)
        assert np.abs(f + g).max() <= 1e-10 * np.abs(g).max()


@pytest.mark.parametrize("slides, match", [
    ({"gap": -0.1}, r"contact.slides.gap = -0.1"),
    ({"gap": 0.2, "start": 0.1}, r"contact.slides.start = 0.1: at least the gap"),
    ({"gap": 0.2, "spacing": 1}, r"contact.slides.spacing: unknown key"),
    ({}, r"contact.slides.gap: missing"),
])
def test_bad_slides_keys_are_named(slides, match):
    raw = _dome_between_slides()
    raw["contact"] = {"slides": slides}
    with pytest.raises(SceneError, match=match):
        parse_scene(raw)


def test_a_table_and_slides_are_one_or_the_other():
    raw = _dome_between_slides()
    raw["contact"]["table"] = {}
    with pytest.raises(SceneError, match=r"contact = .*: one of table or slides"):
        parse_scene(raw)


def test_the_cantilever_elastica_of_the_benchmark():
    """tools/cantilever.py's elastica (solve_bvp on D theta'' = -q (L - s) cos theta) against an independent
    shooting integration (solve_ivp from the clamp, theta'(0) found so that the free end carries no moment),
    and its small-load limit against Euler-Bernoulli, q L^4 / (8 D)."""
    import importlib.util
    import os

    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    spec = importlib.util.spec_from_file_location("cantilever", os.path.join("tools", "cantilever.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    L, D = 0.5, 1e-6 / 3
    q_small = 1e-3 * 8 * D / L ** 3                 # tip 1e-3 L in the linear theory
    assert mod.elastica_tip(L, q_small, D) == pytest.approx(q_small * L ** 4 / (8 * D), rel=2e-3)  # O(theta^2)
    q = 0.45 * 8 * D / L ** 3

    def shoot(k0, dense=False):
        f = lambda s, y: [y[1], -q * (L - s) * np.cos(y[0]) / D, np.sin(y[0])]
        return solve_ivp(f, (0.0, L), [0.0, k0, 0.0], rtol=1e-12, atol=1e-14)

    k0 = brentq(lambda k: shoot(k).y[1, -1], 0.01 * q * L ** 2 / D, q * L ** 2 / D, xtol=1e-14)
    tip = shoot(k0).y[2, -1]
    assert 0.3 * L < tip < 0.45 * L                 # large deflection: well off the linear 0.45 L
    assert mod.elastica_tip(L, q, D) == pytest.approx(tip, rel=1e-6)


# ----------------------------------------------------------------------------------------------
# stress per triangle (final.vtu: stress, stress_max, stress_min)
# ----------------------------------------------------------------------------------------------
def _flat_sheet(stretch):
    from morphsim.pipeline.assemble import assemble

    raw = {"name": "flat", "material": {"kind": "passive", "thickness": 0.01, "mu": 2.0},
           "domain": {"rectangle": {"width": 1.0, "height": 0.5}}, "mesh": {"edge": 0.1},
           "model": {"stretch": stretch}, "patterns": {"P": {"kind": "passive"}},
           "output": {"record": False}}
    return assemble(parse_scene(raw)).model


@pytest.mark.parametrize("lam", [1.1, 0.95])
def test_the_neo_hookean_stress_of_an_equibiaxial_stretch(lam):
    """The incompressible neo-Hookean membrane (plane stress, W = mu/2 (l1^2 + l2^2 + 1/(l1 l2)^2 - 3)) under
    l1 = l2 = lambda has the Cauchy stress sigma = l dW/dl = mu (lambda^2 - lambda^-4) in the plane, zero
    across; rotated, the stress rotates with it."""
    from morphsim.sim.measures import triangle_stress

    m = _flat_sheet("neo_hookean")
    x = np.c_[lam * m.X, np.zeros(len(m.X))]
    sig, prin = triangle_stress(m, x, 1.0)
    want = 2.0 * (lam ** 2 - lam ** -4)
    assert np.allclose(prin, want, rtol=1e-12)
    assert np.allclose(sig[:, :2, :2], want * np.eye(2), rtol=1e-12, atol=1e-12 * abs(want))
    assert np.abs(sig[:, 2, :]).max() <= 1e-12 * abs(want)
    # a rigid rotation of the stretched sheet rotates the stress: sigma' = R sigma R^T
    c, s_ = np.cos(0.7), np.sin(0.7)
    R = np.array([[1, 0, 0], [0, c, -s_], [0, s_, c]])
    sig_r, prin_r = triangle_stress(m, x @ R.T, 1.0)
    assert np.allclose(sig_r, R @ sig @ R.T, atol=1e-12 * abs(want)) and np.allclose(prin_r, prin, rtol=1e-12)


def test_the_springs_stress_is_the_membranes_at_small_strain():
    """SPRING_C makes the springs' small-strain areal energy the incompressible membrane's under an isotropic
    stretch (morphsim/sim/model.py): the stress too, 6 mu eps to first order in eps (measured O(eps^2))."""
    from morphsim.sim.measures import triangle_stress

    m = _flat_sheet("springs")
    eps = 1e-5
    x = np.c_[(1 + eps) * m.X, np.zeros(len(m.X))]
    _, prin = triangle_stress(m, x, 1.0)
    # the mean over the triangles (measured 1e-5 off: the O(eps) term); per triangle the springs' stress
    # scatters 0.42-1.58 times it (a triangle of springs is isotropic only when equilateral)
    assert prin.mean() == pytest.approx(6 * 2.0 * eps, rel=1e-4)


# ----------------------------------------------------------------------------------------------
# a uniform pressure (loads.pressure) and the whole-boundary clamp (clamp: boundary)
# ----------------------------------------------------------------------------------------------
def _blister(p=1.0e-8, edge=0.04, **extra):
    raw = {"name": "blister", "material": {"kind": "passive", "thickness": 0.01},
           "domain": {"disc": {"radius": 1.0}}, "mesh": {"edge": edge},
           "patterns": {"P": {"kind": "passive", "buckle": "none"}}, "model": {"stretch": "neo_hookean"},
           "constraints": [{"clamp": "boundary"}], "loads": {"pressure": p},
           "output": {"every": 500, "record": False}}
    raw.update(extra)
    return raw


def test_the_pressure_gradient_and_hessian_agree_with_differences():
    from morphsim.pipeline.assemble import assemble
    from morphsim.sim.terms.assembly import HessianPattern
    from morphsim.solvers.energies import NumpyEnergy

    m = assemble(parse_scene(_blister(p=0.3, edge=0.2))).model
    rng = np.random.default_rng(4)
    x = np.c_[m.X, 0.2 * rng.standard_normal(len(m.X))] + 0.05 * rng.standard_normal((len(m.X), 3))
    g = m.pressure_gradient(x)
    h = 1e-6
    for i in rng.choice(len(x), 6, replace=False):
        for d in range(3):
            xp, xm = x.copy(), x.copy()
            xp[i, d] += h
            xm[i, d] -= h
            fd = (m.pressure_energy(xp) - m.pressure_energy(xm)) / (2 * h)
            assert fd == pytest.approx(g[i, d], abs=1e-9 * np.abs(g).max())   # V is cubic: FD error ~h^2
    # the Hessian blocks, assembled, against differences of the gradient
    pat = HessianPattern(m)
    H = np.zeros(len(pat.indices))
    pat.add_triangle_blocks(H, m.pressure_hessian_blocks(x))
    Hm = pat.matrix(H).toarray()
    assert np.allclose(Hm, Hm.T, atol=1e-14)                # -p V is a potential: a symmetric Hessian
    v = rng.standard_normal(x.shape)
    fd = (m.pressure_gradient(x + h * v) - m.pressure_gradient(x - h * v)).reshape(-1) / (2 * h)
    assert np.allclose(Hm @ v.reshape(-1), fd, atol=1e-8 * np.abs(fd).max())
    # on a closed ring the force is the follower load p/3 sum A n (origin-free); on the rim it is not
    from morphsim.pipeline.loads import boundary_vertices
    inner = np.setdiff1d(np.arange(len(x)), boundary_vertices(m.T))
    assert np.allclose(-g[inner], m.pressure_follower(x)[inner], atol=1e-12 * np.abs(g).max())


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_the_kernels_press_as_the_terms(backend):
    from morphsim.pipeline.assemble import assemble
    from morphsim.pipeline.run import make_backend
    from morphsim.solvers.energies import NumpyEnergy

    scene = parse_scene(_blister(p=0.3, edge=0.1))
    m = assemble(scene).model
    be, _ = make_backend(m, dict(scene.solver, backend=backend, precision="f64"))
    rng = np.random.default_rng(5)
    x = np.c_[m.X, 0.1 * rng.standard_normal(len(m.X))]
    be.set_state(x, np.zeros_like(x))
    f = be.forces(1.0)
    g = NumpyEnergy(m).gradient(x, 1.0)
    assert np.abs(m.pressure_gradient(x)).max() > 0.1 * np.abs(g).max()   # the pressure is a good part of it
    # f64 kernels against the NumPy terms and the pressure's gradient (measured ~1e-16 relative)
    assert np.abs(f + g).max() <= 1e-10 * np.abs(g).max()


def test_a_clamped_plate_under_a_small_pressure_is_kirchhoffs(tmp_path):
    """The clamped circular plate of radius a under a small uniform pressure: w(0) = p a^4 / (64 D),
    D = mu h^3 / 3 (Kirchhoff, w << h: here w/h = 0.05, the membrane's correction ~ (w/h)^2).  The discrete
    clamp line lies between the held ring's inner vertices and the rim (a = 0.967 and 1 at edge 0.04):
    measured 1.14 times Kirchhoff at the ring's radius and 0.996 at the rim's (edges 0.08 / 0.04 / 0.02:
    0.88 / 1.00 / 1.03 at the rim's, the hinge model 3-7 % soft on relaxed meshes, tools/cantilever.py).
    Bound: within 10 % of the range the two radii give."""
    res = run_scene(parse_scene(_blister()), out_dir=str(tmp_path))
    m, x, s = res.assembly.model, res.x, res.summary
    assert s["converged"] and s["residual"] <= 1e-8
    held = m.free[:, 2] == 0
    r = np.hypot(*m.X.T)
    a = float(np.mean(r[held & (r < r.max() - 1e-9)]))
    w0 = float(x[np.argmin(r), 2])
    kirchhoff = 1.0e-8 / (64 * 0.01 ** 3 / 3)
    assert 0.9 * kirchhoff * a ** 4 <= w0 <= 1.1 * kirchhoff
    # the rim carries the pressure on the sheet: p times its area vector, balanced to the residual
    assert s["pressure"]["force"][2] == pytest.approx(1.0e-8 * np.pi, rel=1e-3)
    assert s["clamp_reaction"][2] == pytest.approx(-s["pressure"]["force"][2], rel=1e-6)


def test_a_pressure_on_a_free_rim_is_warned_of():
    from morphsim.pipeline.assemble import assemble

    asm = assemble(parse_scene(_blister(constraints=[{"clamp": {"point": [0.0, 0.0]}}])))
    assert any("loads.pressure:" in w and "free in z" in w for w in asm.warnings)
