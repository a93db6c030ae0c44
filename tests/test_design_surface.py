"""Inverse design of any surface (issue 20): targets, conformal flattening (gel), the LCE local/global fit,
the adjoint gradient through the Newton equilibrium, and the ``design: surface`` pipeline."""
from __future__ import annotations

import numpy as np
import pytest

from morphsim.base.errors import DesignError
from morphsim.geometry.domain import Disc
from morphsim.geometry.mesh import conforming_mesh
from morphsim.theory import conformal as cf
from morphsim.theory import lce_fit as lf
from morphsim.theory.surface_targets import from_triangles, height_target


def _cap(edge, radius=0.8, R=1.5):
    """A spherical cap of radius R: the flat disc's points at geodesic distance r from the pole."""
    m = conforming_mesh(Disc(radius, (0.0, 0.0)), edge)
    r = np.hypot(*m.V.T)
    th = np.arctan2(m.V[:, 1], m.V[:, 0])
    Y = np.stack([R * np.sin(r / R) * np.cos(th), R * np.sin(r / R) * np.sin(th), R * np.cos(r / R)], 1)
    return from_triangles(Y, m.T, "cap")


# ----------------------------------------------------------------------------------------------
# targets
# ----------------------------------------------------------------------------------------------
def test_stl_style_duplicated_points_are_merged_and_oriented():
    m = conforming_mesh(Disc(1.0, (0.0, 0.0)), 0.3)
    P = np.hstack([m.V, 0.1 * m.V[:, :1] ** 2])
    soup = P[m.T].reshape(-1, 3)                       # every facet with its own three points (STL)
    T = np.arange(len(soup)).reshape(-1, 3)
    T[::2] = T[::2][:, [0, 2, 1]]                      # half of them flipped
    t = from_triangles(soup, T)
    assert len(t.V) == len(m.V) and len(t.F) == len(m.T)
    n = np.cross(t.V[t.F[:, 1]] - t.V[t.F[:, 0]], t.V[t.F[:, 2]] - t.V[t.F[:, 0]])
    assert np.all(n[:, 2] > 0)                         # oriented consistently, upward
    assert len(t.boundary) == len(m.boundary_edges)


def test_bad_targets_name_the_key():
    m = conforming_mesh(Disc(1.0, (0.0, 0.0)), 0.3)
    c = m.V[m.T].mean(1)
    keep = np.hypot(*c.T) > 0.4                         # an annulus: two boundary loops
    with pytest.raises(DesignError, match=r"target.mesh: .*boundary loops"):
        from_triangles(np.hstack([m.V, np.zeros((len(m.V), 1))]), m.T[keep])
    with pytest.raises(DesignError, match=r"target.height = 'log\(x\)': not finite"):
        height_target(lambda x, y: np.log(np.where(x > 0, x, np.nan)), Disc(1.0, (0.0, 0.0)), 0.3, "log(x)")


# ----------------------------------------------------------------------------------------------
# conformal flattening
# ----------------------------------------------------------------------------------------------
def test_conformal_pullback_is_isotropic_up_to_discretisation():
    """The target's metric pulled back onto the flattening is s^2 I up to the piecewise-linear error,
    first order in the edge: measured on the cap (R 1.5, disc 0.8) max |a - s^2 I| / s^2 = 1.40e-2, 7.3e-3
    at edge 0.08, 0.04 (ratio 0.52)."""
    e1 = cf.flatten(_cap(0.08)).error.max()
    e2 = cf.flatten(_cap(0.04)).error.max()
    assert e2 < 0.011                                  # 1.5 x measured
    assert e2 / e1 < 0.65                              # first order: 0.5 (measured 0.52)


def test_lscm_is_conformal_up_to_discretisation_too():
    """LSCM (two boundary vertices pinned) on the same cap: the same first-order error (measured max 7.4e-3
    at edge 0.04), its pins where they were put."""
    t = _cap(0.04)
    fl = cf.flatten(t, "lscm")
    assert fl.error.max() < 0.011
    X = cf.lscm(t.V, t.F, t.boundary, pins=(int(t.boundary[0]), int(t.boundary[10])))
    assert np.allclose(X[t.boundary[0]], 0.0) and np.isclose(X[t.boundary[10], 1], 0.0)


def test_flattening_closes_with_the_turning_angles_of_gauss_bonnet():
    t = _cap(0.08)
    L = cf.cotan_laplacian(t.V, t.F)
    assert abs(L.sum()) < 1e-9 and np.allclose((L - L.T).data, 0)      # symmetric, constants in the kernel
    X, u = cf.dirichlet_flattening(t.V, t.F, t.boundary)
    om = cf.angle_defects(t.V, t.F, t.boundary)
    k = om[t.boundary] + (L @ u)[t.boundary]
    assert abs(k.sum() - 2 * np.pi) < 1e-9              # discrete Gauss-Bonnet: exact
    flat = cf.angle_defects(np.hstack([X, np.zeros((len(X), 1))]), t.F, t.boundary)
    assert np.allclose(flat[t.boundary], k, atol=0.02)  # the layout turns by k~ (harmonic extension: O(h))


def test_gel_cap_matches_the_stereographic_design():
    """The designed gel swelling of a sphere cap (R 1.5 on a disc of radius 0.8) against the existing
    stereographic design lam(r) = lam0 / (1 + (lam0 r / 2R)^2) (morphsim.design.revolution with a Gel),
    the scale fitted: within 1e-3 (the issue's bound; measured 5.0e-4 at edge 0.02; LSCM, pinned at two
    boundary points, 2.1e-3: tools/design_surface.py cap)."""
    from scipy.optimize import minimize_scalar

    from morphsim.design import revolution
    from morphsim.theory.patterns import Gel

    fl = cf.flatten(_cap(0.02))
    r = np.hypot(*fl.X[_cap(0.02).F].mean(1).T)
    g = revolution({"sphere": {"radius": 1.5}}, Gel(1.0))

    def dev(c):                                          # swelling c s on the sheet X / c
        return np.max(np.abs(c * fl.s - g.lam(r / c)))

    best = minimize_scalar(dev, bounds=(0.5, 2.0), method="bounded", options={"xatol": 1e-10})
    assert best.fun < 1e-3


# ----------------------------------------------------------------------------------------------
# LCE local/global fit
# ----------------------------------------------------------------------------------------------
def test_lce_fit_recovers_a_reachable_target_and_its_director():
    """A flat target made by the uniform director at 0.6 rad (the affine map with singular values l_par,
    l_perp): the fit returns an exact flat sheet and a uniform director.  (A flat target does not fix the
    angle: any ``X = V S^-1 U^T Y`` with a rotation ``U`` reaches it; a curved one does.)"""
    lp, lq = 0.85, 0.85 ** -0.5
    m = conforming_mesh(Disc(1.0, (0.0, 0.0)), 0.15)
    c, s = np.cos(0.6), np.sin(0.6)
    Rn = np.array([[c, -s], [s, c]])
    J = Rn @ np.diag([lp, lq]) @ Rn.T
    t = from_triangles(np.hstack([m.V @ J.T, np.zeros((len(m.V), 1))]), m.T)
    fl = cf.flatten(t)
    fit = lf.fit_lce(t, lp, lq, fl.X)
    assert fit.error.max() < 1e-9                      # measured 1.3e-13 (Anderson-accelerated, 1,257 iterations)
    d = np.angle(np.exp(2j * (fit.angle - fit.angle[0]))) / 2
    assert np.abs(d).max() < 1e-6                      # a uniform director, as the target's
    lo, hi = np.sort(fit.sigma, axis=1)[:, 0], np.sort(fit.sigma, axis=1)[:, 1]
    assert np.allclose(lo, lp, atol=1e-9) and np.allclose(hi, lq, atol=1e-9)


def test_lce_fit_reports_the_residual_of_a_saddle():
    """The saddle z = 0.2 (x^2 - y^2) with l_par 0.85: a residual that the fit reports (measured at edge 0.1:
    rms 2 %, singular values beyond [l_par, l_perp] near the boundary)."""
    lp, lq = 0.85, 0.85 ** -0.5
    t = height_target(lambda x, y: 0.2 * (x * x - y * y), Disc(1.0, (0.0, 0.0)), 0.1, "saddle")
    fl = cf.flatten(t)
    fit = lf.fit_lce(t, lp, lq, fl.X * np.sqrt(1 / (lp * lq)), max_iter=200)
    a = cf.pullback_metric(fit.X, t.V, t.F)
    ap = lf.lce_metric(fit.angle, lp, lq)
    err = np.linalg.norm((a - ap).reshape(len(a), -1), axis=1) / np.linalg.norm(ap.reshape(len(a), -1), axis=1)
    assert np.allclose(err, fit.error)
    assert fit.energy[-1] < fit.energy[0]
    assert 0.0 < np.sqrt(np.mean(fit.error ** 2)) < 0.05


def test_smooth_fit_gradient_and_improvement():
    """metric_mismatch's gradient (dPhi/dD = -4 A a (a - b) M^T, d b / d angle) against central differences
    (measured 4.8e-7 relative), and the smoothed fit lowers its objective and the director's roughness
    (measured on the saddle at edge 0.1, 300 iterations: roughness 94 -> 59, metric error rms 2.7 % -> 3.4 %:
    the smoothness weight trades metric for smoothness here)."""
    lp, lq = 0.85, 0.85 ** -0.5
    t = height_target(lambda x, y: 0.2 * (x * x - y * y), Disc(1.0, (0.0, 0.0)), 0.1, "saddle")
    fit = lf.fit_lce(t, lp, lq, cf.flatten(t).X * np.sqrt(1 / (lp * lq)), max_iter=100)
    V, F = t.V, t.F
    e = np.stack([V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]], -1)
    G = np.einsum("mki,mkj->mij", e, e)
    rng = np.random.default_rng(0)
    dX, da = rng.standard_normal(fit.X.shape), rng.standard_normal(len(F))
    _, gX, ga = lf.metric_mismatch(fit.X, fit.angle, G, t.areas, F, lp, lq)
    eps = 1e-6
    fd = (lf.metric_mismatch(fit.X + eps * dX, fit.angle + eps * da, G, t.areas, F, lp, lq)[0]
          - lf.metric_mismatch(fit.X - eps * dX, fit.angle - eps * da, G, t.areas, F, lp, lq)[0]) / (2 * eps)
    assert abs(np.sum(gX * dX) + ga @ da - fd) <= 1e-5 * abs(fd)
    from morphsim.design.adjoint import cell_pairs

    pairs = cell_pairs(F)
    sf = lf.smooth_fit(t, fit, max_iter=300)
    phi = [lf.metric_mismatch(f.X, f.angle, G, t.areas, F, lp, lq, lf.SMOOTH_BETA, pairs)[0] for f in (fit, sf)]
    assert phi[1] < phi[0]
    rough = [np.sum(1 - np.cos(2 * (f.angle[pairs[:, 0]] - f.angle[pairs[:, 1]]))) for f in (fit, sf)]
    assert rough[1] < 0.75 * rough[0]


# ----------------------------------------------------------------------------------------------
# adjoint
# ----------------------------------------------------------------------------------------------
def _small(kind):
    from morphsim.design import adjoint as ad

    m = conforming_mesh(Disc(1.0, (0.0, 0.0)), 0.12)            # 557 triangles
    X, T = m.V, m.T.astype(np.int64)
    c = X[T].mean(1)
    if kind == "gel":
        return ad.GelProgramme(X, T), 0.05 * np.sum(c * c, 1), np.ones(len(T))
    rng = np.random.default_rng(0)
    p = np.arctan2(c[:, 1], c[:, 0]) + np.pi / 2 + 0.1 * rng.standard_normal(len(T))
    if kind == "lce_shape":                                      # the director and the flat sheet
        prog = ad.LCEShapeProgramme(X, T, 0.85, 0.85 ** -0.5, 0.12)
        return prog, prog.start(p), None
    return ad.LCEProgramme(X, T, 0.85, 0.85 ** -0.5), p, None


@pytest.mark.parametrize("kind", ["gel", "lce", "lce_shape"])
def test_mixed_derivative_against_finite_differences(kind):
    """lam . dg/dp analytic against central differences of the assembled gradient (measured 2e-11 gel,
    5e-9 LCE, 4e-10 LCE with the flat sheet: the differences' own error)."""
    from morphsim.design import adjoint as ad
    from morphsim.sim.terms import assembly

    prog, p, ratio = _small(kind)
    rng = np.random.default_rng(1)
    X = prog.flat(p)
    x = np.hstack([X, 0.1 * np.sum(X * X, 1, keepdims=True)]) + 0.01 * rng.standard_normal((len(X), 3))
    lam = rng.standard_normal(x.shape)
    v = rng.standard_normal(len(p))
    an = -prog.pullback(p, ad.model_of(prog, p, 0.02, ratio), x, lam, ratio) @ v
    eps = 1e-6
    gp = assembly.gradient(ad.model_of(prog, p + eps * v, 0.02, ratio), x, 1.0)
    gm = assembly.gradient(ad.model_of(prog, p - eps * v, 0.02, ratio), x, 1.0)
    fd = -np.sum(lam * (gp - gm)) / (2 * eps)
    assert abs(an - fd) <= 1e-7 * abs(fd)


@pytest.mark.parametrize("kind", ["gel", "lce", "lce_shape"])
def test_adjoint_gradient_against_central_differences(kind):
    """d loss / dp through the Newton equilibrium (557 triangles, h 0.02) against a fourth-order central
    difference of the loss along a random direction and along one component: relative error <= 1e-5
    (the issue's bound; measured with second-order differences 1.9e-6 gel, 1.1e-6 LCE; LCE with the flat sheet,
    fourth order: 9e-10 random, 3.4e-8 along the largest flat-sheet component)."""
    from morphsim.design import adjoint as ad
    from morphsim.solvers.newton import newton

    prog, p, ratio = _small(kind)
    X = prog.flat(p)
    h = 0.02
    model = ad.model_of(prog, p, h, ratio)
    xs = newton(model, np.hstack([X, 0.05 * (1 - np.sum(X * X, 1, keepdims=True))]), tol=1e-12, max_iter=300).x
    Y = xs + 0.02 * np.stack([np.sin(3 * X[:, 0]), np.cos(2 * X[:, 1]), X[:, 0] * X[:, 1]], 1)
    _, g, _ = ad.loss_and_gradient(prog, p, xs, Y, 2.0, h, ratio, smooth_weight=1e-3)

    def loss(q):
        r = newton(ad.model_of(prog, q, h, ratio), xs, tol=1e-13, max_iter=100)
        return ad.alignment_loss(r.x, Y, 2.0)[0] + 1e-3 * prog.smooth(q)[0]

    rng = np.random.default_rng(2)
    v = rng.standard_normal(len(p))
    e1 = np.zeros(len(p))
    off = len(prog.T) if kind == "lce_shape" else 0              # the largest flat-sheet component
    e1[off + int(np.argmax(np.abs(g[off:])))] = 1.0
    # steps against truncation (the gel's loss is strongly curved along a rough direction) and the solves'
    # noise; measured relative errors: gel 4.2e-7 (v), 2.7e-7 (e1); LCE 2.2e-8, 3.1e-8
    for d, eps in ((v, 3e-5 if kind == "gel" else 1e-4), (e1, 3e-4 if kind == "gel" else 1e-4)):
        fd = (8 * (loss(p + eps * d) - loss(p - eps * d)) - (loss(p + 2 * eps * d) - loss(p - 2 * eps * d))) / (12 * eps)
        assert abs(g @ d - fd) <= 1e-5 * abs(fd)


# ----------------------------------------------------------------------------------------------
# the pipeline and the command line
# ----------------------------------------------------------------------------------------------
SADDLE = ("design: surface\nname: small_saddle\nmaterial: {kind: gel, thickness: 0.01}\n"
          "target: {height: '0.2*(x**2 - y**2)', domain: {disc: {radius: 1.0}}}\nmesh: {edge: 0.15}\n"
          "refine: {max_iter: 12}\n")


def _write(tmp_path, text, name="d.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_design_cli_gel_saddle_writes_pattern_scene_and_refines(tmp_path, capsys):
    """A coarse gel saddle (edge 0.15, 350 triangles): exit 0; the pattern file and the scene reading it, the
    refined ones, distance.vtu, design.png, design.json written; the pipeline's model is the adjoint's
    model (rest lengths and hinge weights to round-off); refinement lowers the tracked branch's distance
    (measured: point rms 4.3e-2 -> 6.4e-3 in 12 evaluations)."""
    import json

    import meshio

    from morphsim.cli import main
    from morphsim.design import adjoint as ad
    from morphsim.pipeline.assemble import assemble
    from morphsim.scene.parse import load_scene

    out = tmp_path / "o"
    assert main(["design", _write(tmp_path, SADDLE), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "refined (" in text and "time per phase" in text
    rep = json.loads((out / "design.json").read_text())
    for f in ("pattern.vtu", "small_saddle.yaml", "refined/pattern.vtu", "refined/small_saddle_refined.yaml",
              "distance.vtu", "design.png", "target.vtu", "final.vtu"):
        assert (out / f).exists(), f
    d0, d1 = rep["distance_direct"]["tracked"], rep["distance_refined"]["tracked"]
    assert d1["point_rms"] < 0.5 * d0["point_rms"]
    assert np.all(meshio.read(str(out / "pattern.vtu")).cell_data["metric_error"][0] < 0.05)   # per triangle
    m = meshio.read(str(out / "refined" / "pattern.vtu"))
    asm = assemble(load_scene(str(out / "refined" / "small_saddle_refined.yaml")))
    prog = ad.GelProgramme(asm.model.X, asm.model.T.astype(np.int64))
    mine = ad.model_of(prog, np.log(m.cell_data["swelling"][0]), 0.01, np.ones(len(asm.model.T)))
    assert np.allclose(mine.rest1, asm.model.rest1, rtol=1e-12)
    assert np.allclose(mine.hinge_w1, asm.model.hinge_w1, rtol=1e-12)


@pytest.mark.parametrize("text, match", [
    (SADDLE.replace("thickness: 0.01}", "thickness: 0.01, range: [0.99, 1.01]}"),
     r"material.range = \[0.99, 1.01\]: the conformal swelling of the target spans 0.9.* \(at \(.*\)\) to .* a ratio "
     r"1.0\d+ beyond hi / lo = 1.02 by .* %"),
    (SADDLE.replace("kind: gel,", "kind: lce, lambda_par: 0.97,").replace("0.2*(x**2 - y**2)", "0.6*(x**2 - y**2)"),
     r"target: not reachable with lambda_par 0.97, lambda_perp 1.015: the nearest flat sheet needs stretches from "
     r".* beyond \[0.97, 1.015\] at \(.*\) \(\d+ of \d+ triangles"),
    (SADDLE.replace("{height: '0.2*(x**2 - y**2)', domain: {disc: {radius: 1.0}}}", "{mesh: nothere.stl}"),
     r"target.mesh = 'nothere.stl': file not found"),
    (SADDLE.replace("kind: gel,", "kind: lce,"), r"material.lambda_par = None: allowed a number > 0"),
    (SADDLE.replace("'0.2*(x**2 - y**2)'", "'0.2*q'"), r"target.height = '0.2\*q': unknown name 'q'"),
    (SADDLE + "colour: red\n", r"colour: unknown key; allowed keys: design, name"),
])
def test_surface_design_bad_or_unreachable_input_exits_2(tmp_path, capsys, text, match):
    import re

    from morphsim.cli import main

    assert main(["design", _write(tmp_path, text), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err


def test_sculpted_stl_target_reads_as_a_disc():
    """scenes/design/sculpted.stl (tools/make_sculpted_target.py): a facet soup that merges into a disc."""
    import os

    from morphsim.design.surface_design import parse_target

    t = parse_target({"mesh": "sculpted.stl"}, base_dir=os.path.join(os.path.dirname(__file__), "..", "scenes",
                                                                     "design"))
    assert len(t.F) == 2400 and len(t.V) - len(np.unique(np.sort(np.concatenate(
        [t.F[:, [0, 1]], t.F[:, [1, 2]], t.F[:, [2, 0]]]), axis=1), axis=0)) + len(t.F) == 1


def test_facade_exports_surface():
    import morphsim.design as d

    assert callable(d.surface) and d.surface.__module__ == "morphsim.design.surface_design"


def test_gel_range_fits_by_scale_or_clips_with_its_metric_error():
    """The conformal factor is free up to scale: a range wide enough holds it (centred in the logarithm); a
    narrower one with clip: true bounds it and reports |s_clip^2 - s^2| / s^2 (max, where)."""
    from morphsim.design.surface_design import direct_gel, parse_material

    t = height_target(lambda x, y: 0.2 * np.exp(-(x * x + y * y) / 0.18), Disc(1.0, (0.0, 0.0)), 0.1, "bump")
    X, s, rep = direct_gel(t, parse_material({"kind": "gel", "range": [0.9, 1.2]}, 2.0))
    assert 0.9 <= s.min() and s.max() <= 1.2
    assert np.isclose(s.min() * s.max(), 0.9 * 1.2)
    X2, s2, rep2 = direct_gel(t, parse_material({"kind": "gel", "range": [0.98, 1.02], "clip": True}, 2.0))
    assert s2.min() >= 0.98 - 1e-12 and s2.max() <= 1.02 + 1e-12
    su = cf.flatten(t).s                                        # recomputed: scale, clip, metric error
    su = su * np.sqrt(0.98 * 1.02 / (su.min() * su.max()))
    err = np.abs(np.clip(su, 0.98, 1.02) ** 2 - su ** 2) / su ** 2
    assert rep2["clipped_triangles"] == int(np.sum((su < 0.98) | (su > 1.02)))
    assert np.isclose(rep2["clip_error_max"], err.max(), rtol=1e-12) and err.max() > 0
