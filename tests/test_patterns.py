"""Directors, bend/splay (eq. 4.6), metrics (eq. 2.1-2.2) and point compatibility (eq. 2.3-2.5, 2.10),
each checked from first principles (finite differences, direct evaluation of the actuated length)."""
import math

import numpy as np
import pytest

import morphsim as ms
from morphsim.theory.compat import compatibility, metric_from_stretches

RNG = np.random.default_rng(1)
PTS = RNG.uniform(-1, 1, size=(200, 2))
PTS = PTS[np.hypot(*PTS.T) > 0.1]


def _fd_curl_div(pattern, p, h=1e-6):
    """Scalar curl and divergence of the director by central differences, with the sign of n fixed
    locally (n and -n are the same state)."""
    n0 = pattern.director(p)

    def n_at(q):
        n = pattern.director(q)
        return n * np.sign(np.sum(n * n0, axis=1))[:, None]

    dx = (n_at(p + [h, 0]) - n_at(p - [h, 0])) / (2 * h)
    dy = (n_at(p + [0, h]) - n_at(p - [0, h])) / (2 * h)
    return dx[:, 1] - dy[:, 0], dx[:, 0] + dy[:, 1]


@pytest.mark.parametrize("pattern", [
    ms.Circle((0.2, -0.1)), ms.Radial(), ms.LogSpiral(1.1, (0.3, 0.2)),
    ms.Axisymmetric(lambda r: r ** 1.5, (0.1, 0.0)),                    # numerical alpha'(r)
    ms.Axisymmetric(lambda r: -r ** 2, (0.0, 0.2), dalpha_dr=lambda r: -2 * r),
])
def test_bend_splay_match_finite_differences(pattern):
    curl, div = _fd_curl_div(pattern, PTS)
    n = pattern.director(PTS)
    nperp = np.stack([-n[:, 1], n[:, 0]], 1)
    np.testing.assert_allclose(pattern.bend(PTS), curl[:, None] * nperp, atol=2e-6, rtol=1e-6)
    np.testing.assert_allclose(pattern.splay(PTS), div[:, None] * n, atol=2e-6, rtol=1e-6)


def test_log_spiral_bend_splay_closed_form_eq_4_8():
    a = 0.7
    pat = ms.LogSpiral(a)
    r = np.hypot(*PTS.T)
    n = pat.director(PTS)
    nperp = np.stack([-n[:, 1], n[:, 0]], 1)
    np.testing.assert_allclose(pat.bend(PTS), nperp * (math.sin(a) / r)[:, None], rtol=1e-12)
    np.testing.assert_allclose(pat.splay(PTS), n * (math.cos(a) / r)[:, None], rtol=1e-12)


def test_director_convention_alpha_from_radial():
    pat = ms.LogSpiral(0.3, center=(1.0, 2.0))
    p = np.array([[1.0 + 0.5, 2.0]])                # on the +x ray from the centre: e_r = x, e_theta = y
    np.testing.assert_allclose(pat.director(p)[0], [math.cos(0.3), math.sin(0.3)], atol=1e-15)


def test_metric_is_actuated_length():
    mat = ms.LCE(0.8)
    assert mat.lambda_perp == pytest.approx(0.8 ** -0.5)
    pat = ms.LogSpiral(1.0)
    a = ms.metric(pat, mat, PTS)
    U = ms.spontaneous_deformation(pat, mat, PTS)
    t = RNG.normal(size=(len(PTS), 2))
    lhs = np.einsum("ni,nij,nj->n", t, a, t)
    rhs = np.sum(np.einsum("nij,nj->ni", U, t) ** 2, axis=1)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-13)
    n = pat.director(PTS)
    np.testing.assert_allclose(np.einsum("ni,nij,nj->n", n, a, n), 0.64, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.det(a), (0.8 * 0.8 ** -0.5) ** 2, rtol=1e-12)


def test_gel_and_passive_metrics():
    gel = ms.Gel(lambda p: 1 + 0.1 * p[:, 0])
    a = ms.metric(None, gel, PTS)
    np.testing.assert_allclose(a[:, 0, 0], (1 + 0.1 * PTS[:, 0]) ** 2)
    np.testing.assert_allclose(a[:, 0, 1], 0)
    a = ms.metric(ms.Passive(), ms.LCE(0.7), PTS)
    np.testing.assert_allclose(a, np.broadcast_to(np.eye(2), a.shape))


@pytest.mark.parametrize("bad, match", [
    (lambda: ms.LCE(0), "lambda_par = 0"), (lambda: ms.LCE(-1), "lambda_par = -1"),
    (lambda: ms.LCE(0.9, 0), "lambda_perp = 0"), (lambda: ms.LogSpiral("x"), "alpha = 'x'"),
    (lambda: ms.Gel(-2.0), "lam = -2.0"), (lambda: ms.Circle((1, 2, 3)), "center"),
])
def test_bad_input_names_parameter(bad, match):
    with pytest.raises(ValueError, match=match):
        bad()


def _actuated(a, t):
    return t @ a @ t


def test_compatible_directions_equal_lengths_and_eq_2_5():
    for _ in range(50):
        l1, m1, l2, m2 = RNG.uniform(0.5, 1.6, size=4)
        th1, xi = RNG.uniform(0, math.pi, size=2)
        a1 = metric_from_stretches(l1, m1, th1)
        a2 = metric_from_stretches(l2, m2, th1 + xi)
        dirs = ms.compatible_directions(a1, a2)
        for t in dirs:
            assert abs(_actuated(a1, t) - _actuated(a2, t)) < 1e-10
        # eq. 2.5: tan(theta) from n1 solves the quadratic (theta measured from n1)
        A, B, C = ms.twinning_quadratic(l1, m1, l2, m2, xi)
        disc = B * B - 4 * A * C
        assert (disc > 0) == (len(dirs) == 2) or abs(disc) < 1e-9
        n1 = np.array([math.cos(th1), math.sin(th1)])
        for t in dirs:
            theta = math.atan2(n1[0] * t[1] - n1[1] * t[0], n1 @ t)
            T = math.tan(theta)
            assert abs(A * T * T + B * T + C) < 1e-8 * (1 + T * T)


def test_lce_twinning_pair_is_bisector_and_orthogonal():
    mat = ms.LCE(0.7)
    a1 = metric_from_stretches(mat.lambda_par, mat.lambda_perp, 0.3)
    a2 = metric_from_stretches(mat.lambda_par, mat.lambda_perp, 1.1)
    res = compatibility(a1, a2)
    assert res.case == 1 and len(res.directions) == 2
    got = sorted(math.atan2(t[1], t[0]) % math.pi for t in res.directions)
    want = sorted([0.7 % math.pi, (0.7 + math.pi / 2) % math.pi])     # bisector of 0.3 and 1.1, and normal
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_identical_metrics_case_4():
    a = metric_from_stretches(0.8, 1.2, 0.4)
    assert ms.compatible_directions(a, a).shape == (0, 2)
    res = compatibility(a, a)
    assert res.identical and res.case == 4


def test_active_passive_angle_eq_2_10():
    mat = ms.LCE(0.8)
    th = ms.active_passive_angle(mat.lambda_par, mat.lambda_perp)
    a1 = metric_from_stretches(mat.lambda_par, mat.lambda_perp, 0.0)
    t = np.array([math.cos(th), math.sin(th)])
    assert _actuated(a1, t) == pytest.approx(1.0, abs=1e-14)
    dirs = ms.compatible_directions(a1, np.eye(2))
    got = sorted(abs(math.atan2(d[1], d[0])) for d in dirs)
    np.testing.assert_allclose(got, [th, th], atol=1e-12)
    with pytest.raises(ValueError, match="lambda_par"):
        ms.active_passive_angle(1.1, 1.2)


def test_cases_and_critical_angle():
    # case 3: disjoint stretch ranges
    assert compatibility(metric_from_stretches(0.5, 0.6, 0), metric_from_stretches(0.8, 0.9, 0.4)).case == 3
    # case 1: range of 2 encloses range of 1 -> always two directions
    r = compatibility(metric_from_stretches(0.8, 1.0, 0), metric_from_stretches(0.6, 1.3, 0.0))
    assert r.case == 1 and len(r.directions) == 2
    # case 2: partially overlapping; count changes at the critical angle
    l1, m1, l2, m2 = 0.8, 1.2, 0.6, 1.0
    xc = compatibility(metric_from_stretches(l1, m1, 0), metric_from_stretches(l2, m2, 0.3)).critical_xi
    assert xc is not None and 0 < xc < math.pi / 2
    A, B, C = ms.twinning_quadratic(l1, m1, l2, m2, xc)
    assert abs(B * B - 4 * A * C) < 1e-10
    few = len(ms.compatible_directions(metric_from_stretches(l1, m1, 0), metric_from_stretches(l2, m2, xc - 0.05)))
    many = len(ms.compatible_directions(metric_from_stretches(l1, m1, 0), metric_from_stretches(l2, m2, xc + 0.05)))
    assert {few, many} == {0, 2}


def test_bad_metric_rejected():
    with pytest.raises(ValueError, match="a1"):
        ms.compatible_directions(np.eye(3), np.eye(2))
    with pytest.raises(ValueError, match="positive definite"):
        ms.compatible_directions(-np.eye(2), np.eye(2))


def test_field_pattern_equal_to_a_log_spiral():
    """``kind: field`` with the log spiral's absolute angle atan2(y - cy, x - cx) + alpha: the same director,
    and bend and splay (finite differences of the angle, step 1e-6: measured error 4e-10) within 1e-8 of
    the closed forms."""
    import morphsim as ms

    L = ms.LogSpiral(1.309, (-0.4, 0.0))
    F = ms.Field(lambda x, y: np.arctan2(y, x + 0.4) + 1.309, center=(-0.4, 0.0))
    pts = np.random.default_rng(0).uniform(-1, 1, (400, 2))
    pts = pts[np.hypot(pts[:, 0] + 0.4, pts[:, 1]) > 0.05]
    d = np.angle(np.exp(1j * (F.angle(pts) - L.angle(pts))))
    assert np.max(np.abs(d)) < 1e-12
    assert np.max(np.abs(F.bend(pts) - L.bend(pts))) < 1e-8
    assert np.max(np.abs(F.splay(pts) - L.splay(pts))) < 1e-8
    assert [tuple(c) for c in F.centers] == [(-0.4, 0.0)] and ms.Field(lambda x, y: 0 * x).centers == []


def test_field_scene_gives_the_log_spiral_shape(tmp_path):
    """spirals.yaml with pattern A written as a field: the same traced interface and, after the best rigid
    alignment (the two meshes differ by a few vertices), the same shape within 1e-3 of the domain size
    (measured 4.8e-4 at edge 0.08)."""
    import morphsim as ms
    from morphsim.pipeline.coarse import carry_shape
    from morphsim.validation.references import shape_rms

    sp = ms.load_scene("scenes/spirals.yaml").with_overrides({"mesh.edge": 0.08, "output.record": False,
                                                             "output.vtu": False})
    fd = sp.with_overrides({"patterns.A": {"kind": "field", "angle": "atan2(y, x + 0.4) + 1.309",
                                           "center": [-0.4, 0.0], "buckle": "up"}})
    a = ms.run_scene(sp, out_dir=str(tmp_path / "a"))
    b = ms.run_scene(fd, out_dir=str(tmp_path / "b"))
    assert a.summary["converged"] and b.summary["converged"]
    xb, _ = carry_shape(b.assembly.model, b.x, a.assembly.model)
    assert shape_rms(a.x, xb, np.ones(len(a.x), bool)) < 1e-3 * 2.0        # domain size: the disc's diameter


@pytest.mark.parametrize("expr, text", [
    ("atan2(y, z)", "patterns.A.angle = 'atan2(y, z)': unknown name 'z'; allowed: x, y,"),
    ("atan2(y, x", "patterns.A.angle = 'atan2(y, x': not a valid expression"),
    ("log(x - 5)", "patterns.A.angle = 'log(x - 5)': must give a finite angle at every point of the domain"),
    (1.2, "patterns.A.angle = 1.2: expected an expression in x and y"),
])
def test_bad_field_expressions_are_named(expr, text):
    import morphsim as ms

    with pytest.raises(ms.SceneError) as err:
        ms.load_scene("scenes/spirals.yaml").with_overrides({"patterns.A": {"kind": "field", "angle": expr}})
    assert text in str(err.value)
