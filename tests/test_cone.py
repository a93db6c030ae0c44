"""Conical isometries of log-spiral patterns and two-cone isometries of circle pairs (section 3.1,
supplement section 3), checked from first principles: the pull-back metric of each map is compared with
the programmed metric ``metric(pattern, material, x)`` by central differences; the geometry of the
image (axis, generators) is fitted independently; the angle deficit is measured by numerically
minimising the actuated length of curves.

Paper formulas found wrong (derivation + these tests win):

* supplement eq. for ``a_rtheta``: printed ``-r (l_perp^2 - l_par^2) sin(2 alpha)``; the pull-back gives
  ``r (l_par^2 - l_perp^2) sin(alpha) cos(alpha)``, i.e. the printed one is twice too large (the sign is
  right) -- ``test_polar_metric_components_and_paper_a_rtheta``.
* the proto-radius constant: printed ``b = [1 - q cot(alpha)] / [q + cot^2 alpha]``, ``q = (l_par/l_perp)^2``;
  the pull-back requires ``b = (1 - q) cot(alpha) / (q + cot^2 alpha)`` (zero for circles) --
  ``test_twist_constant_b_from_pullback_and_paper_b``.
* the flat-spiral angle: printed ``alpha_c = arctan(1/sqrt(l_par l_perp))``; the zero-deficit angle is
  ``arctan(sqrt(l_perp/l_par))`` (the two agree only for ``l_perp = 1``) -- ``test_flat_spiral_alpha_*``.
"""
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import morphsim as ms
from morphsim.theory.cones import cone, flat_spiral_alpha, two_cone_isometry

RNG = np.random.default_rng(7)
MAT_A = ms.LCE(0.8)                      # lambda_perp = 0.8^-1/2 (heating: l_par < l_perp)
MAT_B = ms.LCE(0.6, 1.3)
MAT_C = ms.LCE(1.3, 0.75)                # cooling: l_par > l_perp, circles are anticones


def _annulus(n, center, rmin=0.05, rmax=2.0):
    r = rmin + (rmax - rmin) * RNG.random(n)
    th = 2 * np.pi * RNG.random(n)
    return np.asarray(center) + np.stack([r * np.cos(th), r * np.sin(th)], 1)


def _pullback(fmap, pts, h=1e-5):
    jx = (fmap(pts + [h, 0.0]) - fmap(pts - [h, 0.0])) / (2 * h)
    jy = (fmap(pts + [0.0, h]) - fmap(pts - [0.0, h])) / (2 * h)
    J = np.stack([jx, jy], 2)
    return np.einsum("nki,nkj->nij", J, J), J


# (alpha, material, expected kind)
CASES = [
    (math.pi / 2, MAT_A, "cone"), (1.3, MAT_A, "cone"), (1.0, MAT_A, "cone"), (-1.2, MAT_A, "cone"),
    (math.pi / 2, MAT_B, "cone"), (1.1, MAT_B, "cone"), (-1.2, MAT_B, "cone"),
    (0.0, MAT_C, "cone"), (0.4, MAT_C, "cone"), (-0.5, MAT_C, "cone"),
]


@pytest.mark.parametrize("alpha,mat,kind", CASES)
@pytest.mark.parametrize("up", [True, False])
def test_pullback_metric_equals_programmed_metric(alpha, mat, kind, up):
    center = (0.3, -0.2)
    pat = ms.LogSpiral(alpha, center)
    k = cone(pat, mat, r0=0.7, up=up)
    assert k.kind == kind
    pts = _annulus(200, center)
    g, J = _pullback(k.map, pts)
    np.testing.assert_allclose(g, ms.metric(pat, mat, pts), atol=1e-7, rtol=0)
    np.testing.assert_allclose(k.jacobian(pts), J, atol=1e-7)
    # apex at the origin, z <= 0 for up=True, >= 0 for up=False
    z = k.map(pts)[:, 2]
    assert np.all(z < 0) if up else np.all(z > 0)
    np.testing.assert_allclose(k.map(np.array([center])), 0.0, atol=1e-15)
    # |y| = rho_tilde r, horizontal radius = rho r
    r = np.hypot(*(pts - center).T)
    y = k.map(pts)
    np.testing.assert_allclose(np.linalg.norm(y, axis=1), k.rho_tilde * r, rtol=1e-12)
    np.testing.assert_allclose(np.hypot(y[:, 0], y[:, 1]), k.rho * r, rtol=1e-12)


def test_polar_metric_components_and_paper_a_rtheta():
    """a_rtheta = r (l_par^2 - l_perp^2) sin a cos a; the supplement's -r (l_perp^2 - l_par^2) sin 2a is 2x."""
    for alpha, mat in [(1.1, MAT_A), (-1.2, MAT_B), (0.4, MAT_C)]:
        pat = ms.LogSpiral(alpha)
        pts = _annulus(50, (0, 0))
        r = np.hypot(*pts.T)
        th = np.arctan2(pts[:, 1], pts[:, 0])
        er = np.stack([np.cos(th), np.sin(th)], 1)
        et = np.stack([-np.sin(th), np.cos(th)], 1)
        a = ms.metric(pat, mat, pts)
        a_rt = np.einsum("ni,nij,nj->n", er, a, r[:, None] * et)    # coordinate component a(d_r, d_theta)
        lp, lq = mat.lambda_par, mat.lambda_perp
        mine = r * (lp ** 2 - lq ** 2) * math.sin(alpha) * math.cos(alpha)
        paper = -r * (lq ** 2 - lp ** 2) * math.sin(2 * alpha)
        np.testing.assert_allclose(a_rt, mine, rtol=1e-12)
        np.testing.assert_allclose(paper, 2 * mine, rtol=1e-12)      # paper is off by a factor 2
        assert np.max(np.abs(paper - a_rt)) > 0.05 * np.max(np.abs(a_rt))
        # and the cone map's own pull-back has the same component
        g, _ = _pullback(cone(pat, mat).map, pts)
        np.testing.assert_allclose(np.einsum("ni,nij,nj->n", er, g, r[:, None] * et), mine, atol=1e-7)


def test_twist_constant_b_from_pullback_and_paper_b():
    """Proto-radii theta = theta0 + b ln r are a-orthogonal to the circles (supplement eq. S-proto),
    their images are straight generators through the apex, and b is not the paper's expression."""
    for alpha, mat in [(1.2, MAT_A), (-1.0, MAT_B), (0.3, MAT_C), (math.pi / 2, MAT_A)]:
        k = cone(ms.LogSpiral(alpha), mat, r0=0.5)
        lp, lq = mat.lambda_par, mat.lambda_perp
        q = (lp / lq) ** 2
        cot = math.cos(alpha) / math.sin(alpha)
        assert k.twist_b == pytest.approx((1 - q) * cot / (q + cot ** 2), abs=1e-14)
        paper_b = (1 - q * cot) / (q + cot ** 2)
        assert abs(paper_b - k.twist_b) > 0.05                     # the printed form is not it
        # a-orthogonality of the proto-radius tangent (dr, dtheta) = (1, b/r) to the circle (0, 1)
        r = np.linspace(0.1, 2.0, 9)
        th = 0.3 + k.twist_b * np.log(r / 0.5)
        pts = np.stack([r * np.cos(th), r * np.sin(th)], 1)
        er = np.stack([np.cos(th), np.sin(th)], 1)
        et = np.stack([-np.sin(th), np.cos(th)], 1)
        a = ms.metric(ms.LogSpiral(alpha), mat, pts)
        tprot = er + k.twist_b * et                                  # d x / d r along the proto-radius
        np.testing.assert_allclose(np.einsum("ni,nij,nj->n", et, a, tprot), 0.0, atol=1e-12)
        # image is a straight line through the apex, at the unrotated azimuth 0.3
        y = k.map(pts)
        d = y / np.linalg.norm(y, axis=1)[:, None]
        np.testing.assert_allclose(d, np.broadcast_to(d[0], d.shape), atol=1e-12)
        assert math.atan2(y[0, 1], y[0, 0]) == pytest.approx(0.3, abs=1e-12)
        np.testing.assert_allclose(k.twist(r), -k.twist_b * np.log(r / 0.5), rtol=1e-14)
    assert cone(ms.Circle(), MAT_B).twist_b == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("alpha,mat", [(1.3, MAT_A), (1.0, MAT_B), (0.2, MAT_C), (math.pi / 2, MAT_B)])
def test_half_angle_from_fitted_geometry(alpha, mat):
    k = cone(ms.LogSpiral(alpha, (1.0, 2.0)), mat, up=True)
    # axis: normal of the plane fitted to the image of a reference circle (SVD), no use of the formula
    th = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    circ = np.array([1.0, 2.0]) + 0.8 * np.stack([np.cos(th), np.sin(th)], 1)
    yc = k.map(circ)
    _, _, vt = np.linalg.svd(yc - yc.mean(0))
    axis = vt[2] * np.sign(vt[2] @ yc.mean(0))          # from apex (origin) towards the circle's centre
    # generator: line fitted (SVD) to the image of a proto-radius
    r = np.linspace(0.2, 1.5, 20)
    thp = 0.7 + k.twist_b * np.log(r / k.r0)
    prot = np.array([1.0, 2.0]) + np.stack([r * np.cos(thp), r * np.sin(thp)], 1)
    yp = k.map(prot)
    _, s, vt2 = np.linalg.svd(yp)                       # through the origin (apex)
    assert s[1] < 1e-12 * s[0]
    gen = vt2[0] * np.sign(vt2[0] @ yp[-1])
    fitted = math.acos(np.clip(gen @ axis, -1, 1))
    assert fitted == pytest.approx(k.half_angle, abs=1e-10)
    assert axis[2] < 0                                   # up=True: the rim lies below the apex
    assert math.sin(k.half_angle) == pytest.approx(k.sin_phi, rel=1e-14)
    lp, lq = mat.lambda_par, mat.lambda_perp             # supplement eq. S-cone_angle (printed correctly)
    assert k.sin_phi == pytest.approx(lq / lp - (lq / lp - lp / lq) * math.sin(alpha) ** 2, rel=1e-13)


# --- angle deficit measured independently: circumference vs numerically minimised geodesic radius ----
def _circumference(pat, mat, R=1.0, n=256):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = R * np.stack([np.cos(th), np.sin(th)], 1)
    tan = R * np.stack([-np.sin(th), np.cos(th)], 1)
    a = ms.metric(pat, mat, pts)
    return float(np.sum(np.sqrt(np.einsum("ni,nij,nj->n", tan, a, tan))) * 2 * np.pi / n)


_GX, _GW = np.polynomial.legendre.leggauss(6)


def _geodesic_radius(pat, mat, R=1.0, eps=1e-10, m=16):
    """Minimum over curves from r = eps to the circle r = R of the actuated length.  Curves are piecewise
    linear in (ln r, theta) (16 segments); each segment's length is the Gauss quadrature of
    sqrt(x'.a x') with a = metric(...).  The pattern is axisymmetric, so a segment's length does not
    depend on its starting angle and the minimum splits into one Brent search per segment slope."""
    u = np.linspace(math.log(eps), math.log(R), m + 1)
    total = 0.0
    for j in range(m):
        uq = 0.5 * (u[j] + u[j + 1]) + 0.5 * (u[j + 1] - u[j]) * _GX
        wq = 0.5 * (u[j + 1] - u[j]) * _GW
        r = np.exp(uq)

        def seg(slope):
            th = slope * (uq - u[j])
            er = np.stack([np.cos(th), np.sin(th)], 1)
            et = np.stack([-np.sin(th), np.cos(th)], 1)
            xd = r[:, None] * (er + slope * et)                      # dx/du
            a = ms.metric(pat, mat, r[:, None] * er)
            return float(np.sum(wq * np.sqrt(np.einsum("ni,nij,nj->n", xd, a, xd))))

        total += minimize_scalar(seg, bracket=(-1.0, 1.0), tol=1e-12).fun
    return total


@pytest.mark.parametrize("mat", [MAT_A, MAT_B, MAT_C])
def test_flat_spiral_alpha_has_zero_angle_deficit(mat):
    a_c = flat_spiral_alpha(mat)
    assert 0 < a_c < math.pi / 2
    lp, lq = mat.lambda_par, mat.lambda_perp
    assert a_c == pytest.approx(math.atan(math.sqrt(lq / lp)), rel=1e-15)
    for a in (a_c, -a_c):
        k = cone(ms.LogSpiral(a), mat)
        assert k.kind == "flat" and k.sin_phi == pytest.approx(1.0, abs=1e-14)
        assert k.half_angle == pytest.approx(math.pi / 2)
        np.testing.assert_allclose(k.map(_annulus(20, (0, 0)))[:, 2], 0.0, atol=1e-12)
        pat = ms.LogSpiral(a)
        deficit = 2 * math.pi - _circumference(pat, mat) / _geodesic_radius(pat, mat)
        assert abs(deficit) < 1e-8
    # the paper's alpha_c = arctan(1/sqrt(l_par l_perp)) is not flat: a clear angle deficit / excess
    a_paper = math.atan(1 / math.sqrt(lp * lq))
    pat = ms.LogSpiral(a_paper)
    deficit = 2 * math.pi - _circumference(pat, mat) / _geodesic_radius(pat, mat)
    assert abs(deficit) > 0.05
    assert deficit == pytest.approx(cone(pat, mat).angle_deficit, abs=1e-8)


@pytest.mark.parametrize("alpha,mat", [(1.3, MAT_A), (math.pi / 2, MAT_B), (0.3, MAT_A), (0.2, MAT_C)])
def test_angle_deficit_matches_sin_phi(alpha, mat):
    """Measured 2 pi - C / d equals 2 pi (1 - sin_phi) for cones and anticones alike."""
    pat = ms.LogSpiral(alpha)
    k = cone(pat, mat)
    d = _geodesic_radius(pat, mat)
    assert d == pytest.approx(k.rho_tilde, rel=1e-9)                 # the proto-radius is the shortest
    deficit = 2 * math.pi - _circumference(pat, mat) / d
    assert deficit == pytest.approx(k.angle_deficit, abs=1e-8)


def test_anticone_has_no_map_and_kinds():
    k = cone(ms.LogSpiral(0.2), MAT_A)
    assert k.kind == "anticone" and k.sin_phi > 1 and k.half_angle is None
    with pytest.raises(ValueError, match="anticone"):
        k.map([[0.5, 0.1]])
    assert cone(ms.Radial(), MAT_A).kind == "anticone"
    assert cone(ms.Circle(), MAT_C).kind == "anticone"
    assert cone(ms.LogSpiral(0.7), ms.LCE(1.0, 1.0)).kind == "flat"


def test_bad_input():
    with pytest.raises(ValueError, match="pattern"):
        cone(ms.Axisymmetric(lambda r: r), MAT_A)
    with pytest.raises(ValueError, match="pattern"):
        cone(ms.Uniform(0.3), MAT_A)
    with pytest.raises(ValueError, match="material"):
        cone(ms.Circle(), ms.Gel(1.2))
    with pytest.raises(ValueError, match="r0"):
        cone(ms.Circle(), MAT_A, r0=0.0)
    with pytest.raises(ValueError, match="up"):
        cone(ms.Circle(), MAT_A, up="yes")
    with pytest.raises(ValueError, match="lambda_par = lambda_perp"):
        flat_spiral_alpha(ms.LCE(1.1, 1.1))
    with pytest.raises(ValueError, match="lambda_par"):
        ms.LCE(-1.0)


# ----------------------------------------------------------------------------------------------
# two cones (section 3.1)
# ----------------------------------------------------------------------------------------------
C1, C2 = (1.0, 0.0), (-1.0, 0.0)
TWO_CASES = [("hyperbolic", (0.0, 0.7)), ("hyperbolic", (0.4, 0.9)), ("hyperbolic", (-0.6, -1.3)),
             ("elliptic", (0.3, 1.0)), ("elliptic", (2.0, -0.5))]


def _region_points(iso, n=400):
    pts = RNG.uniform(-3, 3, size=(3 * n, 2))
    r1 = np.hypot(*(pts - C1).T)
    r2 = np.hypot(*(pts - C2).T)
    f = iso._level_fn(pts)
    keep = (r1 > 0.1) & (r2 > 0.1) & (np.abs(f - iso.level) > 1e-3)
    return pts[keep][:n]


@pytest.mark.parametrize("family,through", TWO_CASES)
@pytest.mark.parametrize("mat", [MAT_A, MAT_B])
def test_two_cone_isometry(family, through, mat):
    iso = two_cone_isometry(C1, C2, mat, family, through)
    assert iso.interface_mismatch < 1e-10
    # the interface passes through `through` and is twinning (|n1.t| = |n2.t|)
    P = iso.interface_points
    assert np.min(np.linalg.norm(P - through, axis=1)) < 0.05
    t = np.gradient(P, axis=0)
    t /= np.linalg.norm(t, axis=1)[:, None]
    n1, n2 = ms.Circle(C1).director(P), ms.Circle(C2).director(P)
    np.testing.assert_allclose(np.abs(np.sum(n1 * t, 1))[1:-1], np.abs(np.sum(n2 * t, 1))[1:-1], atol=1e-3)
    # documented default choice: rotation-free placement, heights as in section 3.1
    np.testing.assert_allclose(iso.rotation, np.eye(3), atol=1e-9)
    k = iso.cone1
    if family == "hyperbolic":
        assert iso.up2 == iso.up1
        np.testing.assert_allclose(iso.translation[2], -k.cot_phi * mat.lambda_par * iso.level, atol=1e-9)
    else:
        assert iso.up2 != iso.up1
    # the two regions' images agree on the interface, and each region's pull-back is its own metric
    np.testing.assert_allclose(iso.map(P, 1), iso.map(P, 2), atol=1e-10)
    pts = _region_points(iso)
    reg = iso.region_of(pts)
    assert set(np.unique(reg)) == {1, 2}
    g, _ = _pullback(lambda q: iso.map(q, reg), pts)
    for i, c in ((1, C1), (2, C2)):
        np.testing.assert_allclose(g[reg == i], ms.metric(ms.Circle(c), mat, pts[reg == i]), atol=1e-7)
    # region rule: hyperbolic -> the side of the centre; elliptic -> pattern 2 inside
    if family == "hyperbolic":
        assert iso.region_of(np.array([C1, C2])).tolist() == [1, 2]
    else:
        assert iso.region_of(np.array([C1, C2, [0.0, 0.0], [10.0, 10.0]])).tolist() == [2, 2, 2, 1]


def test_two_cone_alternative_embedding_and_fold_rejection():
    # explicit up2 gives the other valid embedding (sheet 2 reflected through the crease plane)
    iso = two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0.4, 0.9), up2=False)
    assert iso.interface_mismatch < 1e-10 and iso.candidates[False]["rotation_angle"] > 0.1
    pts = _region_points(iso, 200)
    reg = iso.region_of(pts)
    g, _ = _pullback(lambda q: iso.map(q, reg), pts)
    np.testing.assert_allclose(g[reg == 2], ms.metric(ms.Circle(C2), MAT_A, pts[reg == 2]), atol=1e-7)
    # on the symmetric line r1 = r2 the reflected sheet lies on top of sheet 1: rejected as folded
    iso0 = two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0.0, 1.0))
    assert iso0.candidates[False]["folded"] and iso0.up2 is True
    with pytest.raises(ValueError, match="no consistent rigid placement"):
        two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0.0, 1.0), up2=False)


def test_two_cone_bad_input():
    with pytest.raises(ValueError, match="family"):
        two_cone_isometry(C1, C2, MAT_A, "parabolic", (0, 1))
    with pytest.raises(ValueError, match="anticone"):
        two_cone_isometry(C1, C2, MAT_C, "hyperbolic", (0, 1))
    with pytest.raises(ValueError, match="center1 = center2"):
        two_cone_isometry(C1, C1, MAT_A, "hyperbolic", (0, 1))
    with pytest.raises(ValueError, match="through"):
        two_cone_isometry(C1, C2, MAT_A, "elliptic", (0.2, 0.0))
    with pytest.raises(ValueError, match="through"):
        two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (3.0, 0.0))
    with pytest.raises(ValueError, match="n_points"):
        two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0, 1), n_points=2)
    iso = two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0, 1))
    with pytest.raises(ValueError, match="region"):
        iso.map([[0.0, 1.0]], region=3)


def test_package_exports():
    import morphsim.theory.cones as mod                     # importing the submodule first must not break ms.cone
    k = ms.cone(ms.Circle(), MAT_A)
    assert k.kind == "cone" and k == mod.cone(ms.Circle(), MAT_A)
    assert ms.flat_spiral_alpha is flat_spiral_alpha and ms.two_cone_isometry is two_cone_isometry
    from morphsim.theory.curvature import crease_gc, geodesic_curvature
    assert ms.crease_gc is crease_gc and ms.geodesic_curvature is geodesic_curvature
