"""Geodesic curvature (eq. 4.4) and crease Gaussian curvature (eq. 4.5, 4.7, 4.9, 4.10), checked by
routes that do not use Liouville's formula:

(a) circle-circle twinning interfaces: the exact two-cone embedding (``two_cone_isometry``); kappa_g on
    each side from the 3D crease curve and that side's surface normal;
(b) any pattern: kappa_g = a(D_T T, N) from Christoffel symbols of the programmed metric a(x), obtained
    by finite differences of ``metric(...)``;
(c) angle deficits of a triangulation conforming to the interface, with actuated edge lengths by Gauss
    quadrature of the region's metric (private helpers below).

Conventions under test: kappa_g > 0 when the curve turns left w.r.t. the push-forward orientation;
pattern1 is the region on the LEFT of the interface traversed in point order.

Paper formulas found wrong or ambiguous (derivation + these tests win):

* eq. 4.5 prints ``-l_par l_perp / (t.a1 t) xi'``; with ``xi`` = angle from n1 to n2 (= phi1 - phi2 = 2 phi1,
  the paper's own ``phi = xi/2`` of section 4.3) the sign is ``+`` -- routes (a), (b) agree with ``+`` and
  reject ``-`` (``test_eq_4_5_sign_of_xi_term``).  Eq. 4.9 as printed is consistent with ``+``.
* eq. 4.9 is stated for the "flat" spiral ``alpha = arctan(1/sqrt(l_par l_perp))``; that angle is wrong
  (``flat_spiral_alpha`` = ``arctan(sqrt(l_perp/l_par))``), but eq. 4.9 itself holds for every alpha of the
  pair (alpha, -alpha), which is how it is tested.
* eq. 4.10's sign depends on which spiral lies above the axis (not stated); it holds as printed when the
  spiral centred at (-c, 0) occupies y > 0 and flips otherwise.
* (aside, section 3.2) with c1 = (c, 0), r1 = c (cosh u - cos v), not c (cosh u + cos v).

Active/passive interfaces (eq. 2.10, ``crease_gc`` with a ``Passive`` side): the paper gives no closed
form; the prediction is eq. 4.3 with eq. 4.4 on the active side and the plane curvature on the passive
one.  It is checked by route (b) (the passive metric is the identity: no Christoffel symbols) on curved
compatible lines (log-spiral curves at the angle +-theta_c to a log-spiral director) and by route (c) on
the straight one (``test_active_passive_angle_deficit_route``).
"""
import math

import numpy as np
import pytest

import morphsim as ms
from morphsim.theory.cones import cone, flat_spiral_alpha, two_cone_isometry
from morphsim.theory.curvature import crease_gc, curve_frame, geodesic_curvature, interface_kind, spiral_continuous_gc_example, spiral_twinning_gc_example, total_gc

MAT_A = ms.LCE(0.8)
MAT_B = ms.LCE(0.6, 1.3)
MAT_C = ms.LCE(1.3, 0.75)


# ----------------------------------------------------------------------------------------------
# independent helpers
# ----------------------------------------------------------------------------------------------
def _derivs(curve, s, h=1e-3):
    """x, x', x'' of a parametrised curve by 5-point central differences."""
    f = [curve(s + k * h) for k in (-2, -1, 0, 1, 2)]
    d1 = (f[0] - 8 * f[1] + 8 * f[3] - f[4]) / (12 * h)
    d2 = (-f[0] + 16 * f[1] - 30 * f[2] + 16 * f[3] - f[4]) / (12 * h * h)
    return f[2], d1, d2


def _kg_christoffel(pattern, mat, curve, s, h=1e-5):
    """Route (b): kappa_g = a(D x'/ds, N) / |x'|_a^2 with D the Levi-Civita covariant derivative of the
    programmed metric a(x) (Christoffel symbols from finite differences of metric()), N the a-unit normal
    with det[x', N] > 0 (turning left = positive).  Returns (kappa_g, |x'|_a, |x'|)."""
    x, xd, xdd = _derivs(curve, s)
    a = ms.metric(pattern, mat, x)
    da = np.stack([(ms.metric(pattern, mat, x + h * e) - ms.metric(pattern, mat, x - h * e)) / (2 * h)
                   for e in np.eye(2)], 1)                   # da[n, l, i, j] = d_l a_ij
    ainv = np.linalg.inv(a)
    # Gamma^k_ij = 1/2 a^{kl} (d_i a_lj + d_j a_li - d_l a_ij)
    G = 0.5 * (np.einsum("nkl,nilj->nkij", ainv, da) + np.einsum("nkl,njli->nkij", ainv, da)
               - np.einsum("nkl,nlij->nkij", ainv, da))
    D = xdd + np.einsum("nkij,ni,nj->nk", G, xd, xd)
    Rv = np.stack([-xd[:, 1], xd[:, 0]], 1)
    N = np.einsum("nij,nj->ni", ainv, Rv)
    N /= np.sqrt(np.einsum("ni,nij,nj->n", N, a, N))[:, None]
    speed_a2 = np.einsum("ni,nij,nj->n", xd, a, xd)
    kg = np.einsum("ni,nij,nj->n", D, a, N) / speed_a2
    return kg, np.sqrt(speed_a2), np.linalg.norm(xd, axis=1)


def _crease_christoffel(p_left, p_right, mat, curve, s):
    kl, sa, sr = _kg_christoffel(p_left, mat, curve, s)
    kr, sa2, _ = _kg_christoffel(p_right, mat, curve, s)
    np.testing.assert_allclose(sa, sa2, rtol=1e-9)          # metric compatibility of the interface
    return (kl - kr) * sa / sr                                # per unit reference length


def _kg_3d(fmap, jac, curve, s):
    """kappa_g from an embedding: Y'' . (nu x Y') / |Y'|^3, nu = y_x x y_y / |...| (push-forward)."""
    Y, Yd, Ydd = _derivs(lambda q: fmap(curve(q)), s)
    J = jac(curve(s))
    nu = np.cross(J[:, :, 0], J[:, :, 1])
    nu /= np.linalg.norm(nu, axis=1)[:, None]
    sp = np.linalg.norm(Yd, axis=1)
    return np.einsum("ni,ni->n", Ydd, np.cross(nu, Yd)) / sp ** 3, sp


def _line(p0, d):
    p0, d = np.asarray(p0, float), np.asarray(d, float)
    return lambda s: p0 + np.asarray(s)[:, None] * d


def _rel_close(x, y, rtol):
    scale = np.max(np.abs(y))
    np.testing.assert_allclose(x, y, atol=rtol * scale, rtol=0)


# ----------------------------------------------------------------------------------------------
# geodesic curvature, eq. 4.4
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha,mat", [(math.pi / 2, MAT_A), (1.1, MAT_B), (0.2, MAT_A), (0.0, MAT_C)])
def test_geodesic_curvature_of_parallels_is_one_over_slant_radius(alpha, mat):
    """A circle r = R about a log-spiral centre develops to a circle of radius rho_tilde R (cone or
    anticone alike): kappa_g = 1 / (rho_tilde R) anticlockwise, -1 / (rho_tilde R) clockwise."""
    k = cone(ms.LogSpiral(alpha, (0.2, 0.1)), mat)
    R = 0.7
    th = np.linspace(0, 2 * np.pi, 201)
    pts = np.array([0.2, 0.1]) + R * np.stack([np.cos(th), np.sin(th)], 1)
    l, kg = geodesic_curvature(ms.LogSpiral(alpha, (0.2, 0.1)), mat, pts)
    assert l[-1] == pytest.approx(2 * np.pi * R, rel=1e-8)
    np.testing.assert_allclose(kg, 1 / (k.rho_tilde * R), rtol=1e-6)
    _, kg_cw = geodesic_curvature(ms.LogSpiral(alpha, (0.2, 0.1)), mat, pts[::-1])
    np.testing.assert_allclose(kg_cw, -1 / (k.rho_tilde * R), rtol=1e-6)


CURVES = {
    "offset_circle": lambda s: np.stack([0.9 + 0.6 * np.cos(s), -0.3 + 0.6 * np.sin(s)], 1),
    "wave": lambda s: np.stack([s, 0.5 + 0.3 * np.sin(2 * s)], 1),
}
PATTERNS = [ms.LogSpiral(1.2), ms.Circle((0.1, -0.2)), ms.Radial((0.0, 0.1)),
            ms.Axisymmetric(lambda r: r ** 2, (0.1, 0.0), dalpha_dr=lambda r: 2 * r), ms.Uniform(0.4)]


@pytest.mark.parametrize("pattern", PATTERNS, ids=lambda p: type(p).__name__)
@pytest.mark.parametrize("cname", sorted(CURVES))
@pytest.mark.parametrize("mat", [MAT_A, MAT_C])
def test_geodesic_curvature_matches_christoffel_route(pattern, cname, mat):
    curve = CURVES[cname]
    s = np.linspace(0.0, 1.6 * np.pi, 1201) if cname == "offset_circle" else np.linspace(-1.5, 1.5, 1201)
    pts = curve(s)
    _, kg = geodesic_curvature(pattern, mat, pts)
    ref, _, _ = _kg_christoffel(pattern, mat, curve, s[3:-3])
    _rel_close(kg[3:-3], ref, 1e-7)


@pytest.mark.parametrize("alpha,mat,up", [(1.2, MAT_A, True), (-1.3, MAT_B, False), (0.3, MAT_C, True)])
def test_geodesic_curvature_orientation_matches_3d_cone(alpha, mat, up):
    """On the exact cone embedding, kappa_g from the 3D curve and the push-forward normal agrees in
    value and sign with eq. 4.4 (so 'turning left' is w.r.t. nu = y_x x y_y, also for up=False)."""
    pat = ms.LogSpiral(alpha, (0.1, 0.2))
    k = cone(pat, mat, up=up)
    curve = CURVES["wave"]
    s = np.linspace(-1.5, 1.5, 1201)
    _, kg = geodesic_curvature(pat, mat, curve(s))
    ref, _ = _kg_3d(k.map, k.jacobian, curve, s[3:-3])
    _rel_close(kg[3:-3], ref, 1e-7)


# ----------------------------------------------------------------------------------------------
# eq. 4.9 (twinning, y axis) and eq. 4.10 (continuous, x axis)
# ----------------------------------------------------------------------------------------------
C = 0.8


@pytest.mark.parametrize("mat", [MAT_A, MAT_B, MAT_C])
@pytest.mark.parametrize("alpha", [1.25, 0.6, -0.4, "flat"])
def test_twinning_y_axis_matches_eq_4_9_and_christoffel(alpha, mat):
    alpha = flat_spiral_alpha(mat) if alpha == "flat" else alpha
    left, right = ms.LogSpiral(alpha, (-C, 0.0)), ms.LogSpiral(-alpha, (C, 0.0))
    y = np.linspace(-3, 3, 301)
    pts = np.stack([np.zeros_like(y), y], 1)                 # upward: x < 0 (left pattern) on the left
    assert interface_kind(left, right, mat, pts) == "twinning"
    l, g = crease_gc(left, right, mat, pts)
    np.testing.assert_allclose(l, y - y[0], atol=1e-12)
    _rel_close(g, spiral_twinning_gc_example(y, alpha, C, mat), 1e-12)
    _rel_close(g, _crease_christoffel(left, right, mat, _line((0, 0), (0, 1)), y), 1e-7)
    # reversing the traversal with the patterns swapped is the same crease
    _, g_rev = crease_gc(right, left, mat, pts[::-1])
    _rel_close(g_rev[::-1], g, 1e-12)


@pytest.mark.parametrize("mat", [MAT_A, MAT_B])
@pytest.mark.parametrize("alpha", [1.173, -0.5])
def test_continuous_x_axis_matches_eq_4_10_and_christoffel(alpha, mat):
    x = np.concatenate([np.linspace(-0.7 * C, 0.7 * C, 141)])
    pts = np.stack([x, np.zeros_like(x)], 1)                  # towards +x: y > 0 on the left
    upper, lower = ms.LogSpiral(alpha, (-C, 0.0)), ms.LogSpiral(alpha, (C, 0.0))
    assert interface_kind(upper, lower, mat, pts) == "continuous"
    _, g = crease_gc(upper, lower, mat, pts)
    _rel_close(g, spiral_continuous_gc_example(x, alpha, C, mat), 1e-12)
    _rel_close(g, _crease_christoffel(upper, lower, mat, _line((0, 0), (1, 0)), x), 1e-7)
    # the other assignment (spiral at (+c, 0) above) flips the sign -- the paper's figure is ambiguous
    _, g2 = crease_gc(lower, upper, mat, pts)
    _rel_close(g2, -spiral_continuous_gc_example(x, alpha, C, mat), 1e-12)
    # beyond the centres too
    xo = np.linspace(1.2 * C, 4 * C, 101)
    po = np.stack([xo, np.zeros_like(xo)], 1)
    _, go = crease_gc(upper, lower, mat, po)
    _rel_close(go, spiral_continuous_gc_example(xo, alpha, C, mat), 1e-12)
    # heating (l_par < l_perp), 0 < alpha < pi/2: negative between the centres, positive outside
    if alpha > 0:
        assert np.all(g < 0) and np.all(go > 0)


# ----------------------------------------------------------------------------------------------
# (a) circle-circle interfaces against the exact two-cone embedding
# ----------------------------------------------------------------------------------------------
C1, C2 = (1.0, 0.0), (-1.0, 0.0)


def _conic(family, through):
    """Parametrised hyperbola branch / ellipse with foci C1, C2 through `through` (e1 = +x)."""
    x0, y0 = through
    r1, r2 = math.hypot(x0 - 1, y0), math.hypot(x0 + 1, y0)
    if family == "hyperbolic":
        v = math.acos((r2 - r1) / 2)
        return lambda u: np.stack([np.cosh(u) * math.cos(v), np.sinh(u) * math.sin(v)], 1), (-1.2, 1.2)
    u0 = math.acosh((r1 + r2) / 2)
    return lambda v: np.stack([math.cosh(u0) * np.cos(v), math.sinh(u0) * np.sin(v)], 1), (0.0, 2 * np.pi)


@pytest.mark.parametrize("family,through,up2", [
    ("hyperbolic", (0.0, 1.0), None), ("hyperbolic", (0.4, 0.9), None), ("hyperbolic", (-0.5, 0.5), None),
    ("hyperbolic", (0.4, 0.9), False), ("elliptic", (0.3, 1.0), None), ("elliptic", (0.3, 1.0), True)])
@pytest.mark.parametrize("mat", [MAT_A, MAT_B])
def test_circle_circle_crease_matches_two_cone_embedding(family, through, up2, mat):
    iso = two_cone_isometry(C1, C2, mat, family, through, up2=up2)
    curve, (s0, s1) = _conic(family, through)
    s = np.linspace(s0, s1, 801)
    pts = curve(s)
    # which region is on the left of the traversal?
    d = np.gradient(pts, axis=0)[len(s) // 3]
    probe = pts[len(s) // 3] + 1e-3 * np.array([-d[1], d[0]]) / np.linalg.norm(d)
    left = int(iso.region_of(probe[None])[0])
    right = 3 - left
    pat = {1: ms.Circle(C1), 2: ms.Circle(C2)}
    l, g = crease_gc(pat[left], pat[right], mat, pts)
    kl, sp = _kg_3d(lambda q: iso.map(q, left), lambda q: iso.jacobian(q, left), curve, s)
    kr, _ = _kg_3d(lambda q: iso.map(q, right), lambda q: iso.jacobian(q, right), curve, s)
    ref = (kl - kr) * sp / np.linalg.norm(_derivs(curve, s)[1], axis=1)
    inner = slice(5, -5) if family == "hyperbolic" else slice(None)
    _rel_close(g[inner], ref[inner], 1e-7)
    if family == "elliptic":
        # Gauss-Bonnet on the cap (inside, region 2, on the left of the anticlockwise traversal):
        # deficit(cone-2 apex) + int kappa_g,in ds = 2 pi with kappa_g,in = kappa_g,out + dOmega/dl_A;
        # the same on cone 1 (whose disc has the same deficit) gives Omega_total = 0.
        assert left == 2
        xs = np.linalg.norm(_derivs(curve, s)[1], axis=1)
        out_turning = np.trapezoid(kr * sp, s)                 # periodic: spectrally accurate in s
        omega = np.trapezoid(g * xs, s)
        assert abs(omega) < 1e-8
        assert abs(total_gc(l, g)) < 1e-5                      # 2nd-order trapezoid in l
        assert out_turning + omega + iso.cone2.angle_deficit == pytest.approx(2 * np.pi, abs=1e-8)


def test_straight_circle_circle_crease_closed_form():
    """x = 0 between circles: dOmega/dl = -2 c l_par l_perp / (l_par^2 c^2 + l_perp^2 y^2) + 2 (l_par/l_perp) c / (c^2 + y^2)
    (eq. 4.9 at alpha = pi/2); negative (section 4: 'carries negative GC'), total -2 pi (1 - l_par/l_perp)."""
    mat = MAT_A
    y = np.linspace(-400, 400, 160001)
    pts = np.stack([np.zeros_like(y), y], 1)
    l, g = crease_gc(ms.Circle(C2), ms.Circle(C1), mat, pts)
    lp, lq = mat.lambda_par, mat.lambda_perp
    ref = -2 * lp * lq / (lp ** 2 + lq ** 2 * y ** 2) + 2 * (lp / lq) / (1 + y ** 2)
    _rel_close(g, ref, 1e-12)
    assert np.all(g < 0)
    assert total_gc(l, g) == pytest.approx(-2 * np.pi * (1 - lp / lq), abs=1e-4)


def test_eq_4_5_sign_of_xi_term():
    """The paper's '-xi'' (with xi = phi1 - phi2 = angle from n1 to n2) disagrees with route (a)."""
    iso = two_cone_isometry(C1, C2, MAT_A, "hyperbolic", (0.4, 0.9))
    curve, _ = _conic("hyperbolic", (0.4, 0.9))
    s = np.linspace(-1.0, 1.0, 401)
    pts = curve(s)
    l, g = crease_gc(ms.Circle(C2), ms.Circle(C1), MAT_A, pts)      # C2's side is on the left
    _, t, _ = curve_frame(pts)
    n1 = ms.Circle(C2).director(pts)                               # left pattern's director
    xi_p = np.sum(t * (ms.Circle(C1).angle_gradient(pts) - ms.Circle(C2).angle_gradient(pts)), 1)
    tat = MAT_A.lambda_par ** 2 * np.sum(n1 * t, 1) ** 2 + MAT_A.lambda_perp ** 2 * np.sum(
        np.stack([-n1[:, 1], n1[:, 0]], 1) * t, 1) ** 2
    g_paper = g - 2 * MAT_A.lambda_par * MAT_A.lambda_perp / tat * xi_p
    kl, sp = _kg_3d(lambda q: iso.map(q, 2), lambda q: iso.jacobian(q, 2), curve, s)
    kr, _ = _kg_3d(lambda q: iso.map(q, 1), lambda q: iso.jacobian(q, 1), curve, s)
    ref = (kl - kr) * sp / np.linalg.norm(_derivs(curve, s)[1], axis=1)
    _rel_close(g[5:-5], ref[5:-5], 1e-7)
    assert np.max(np.abs(g_paper - ref)) > 0.3 * np.max(np.abs(ref))


# ----------------------------------------------------------------------------------------------
# (b) generic spiral pairs (not conically consistent) against the Christoffel route
# ----------------------------------------------------------------------------------------------
def _spiral_twin_curve(a1, a2, c, v0, elliptic=False, u0=0.6):
    T = math.tan((a1 + a2) / 2)
    if elliptic:          # eq. 3.5 (paper's "elliptical" family)
        return lambda v: c * np.stack([np.cosh(-v * T + u0) * np.cos(v), np.sinh(-v * T + u0) * np.sin(v)], 1)
    return lambda u: c * np.stack([np.cosh(u) * np.cos(u * T + v0), np.sinh(u) * np.sin(u * T + v0)], 1)


@pytest.mark.parametrize("a1,a2,elliptic", [(5 * math.pi / 12, math.pi / 2, False), (1.0, 0.3, False),
                                            (5 * math.pi / 12, math.pi / 2, True), (0.4, -1.1, True)])
def test_generic_spiral_twinning_matches_christoffel(a1, a2, elliptic):
    mat = MAT_A
    p1, p2 = ms.LogSpiral(a1, (C, 0.0)), ms.LogSpiral(a2, (-C, 0.0))
    curve = _spiral_twin_curve(a1, a2, C, 1.1, elliptic)
    s = np.linspace(-1.0, 1.0, 2001) if not elliptic else np.linspace(0.3, 2.5, 2001)
    pts = curve(s)
    # which pattern is on the left is a choice here: p1 on the left
    assert interface_kind(p1, p2, mat, pts) == "twinning"
    _, g = crease_gc(p1, p2, mat, pts)
    ref = _crease_christoffel(p1, p2, mat, curve, s)
    _rel_close(g[5:-5], ref[5:-5], 1e-5)
    assert np.max(np.abs(ref)) > 0.05


@pytest.mark.parametrize("a1,a2", [(1.173, -1.249), (1.0, 0.4)])
def test_continuous_circle_between_different_spirals(a1, a2):
    """For a1 != a2 the continuous-metric interface is a circle of radius c/|sin(a1-a2)| through both
    centres (section 3.3); eq. 4.7 against the Christoffel route."""
    mat = MAT_B
    p1, p2 = ms.LogSpiral(a1, (C, 0.0)), ms.LogSpiral(a2, (-C, 0.0))
    R = C / abs(math.sin(a1 - a2))
    yc = -C / math.tan(a1 - a2)                    # (inscribed-angle theorem: n1 x n2 is constant on it)
    curve = lambda th: np.stack([R * np.cos(th), yc + R * np.sin(th)], 1)       # noqa: E731
    th_c1, th_c2 = math.atan2(-yc, C), math.atan2(-yc, -C)                      # the two centres
    span = (th_c2 - th_c1) % (2 * np.pi)
    th = np.linspace(th_c1 + 0.15, th_c1 + span - 0.15, 801)                   # arc between them
    pts = curve(th)
    assert interface_kind(p1, p2, mat, pts) == "continuous"
    _, g = crease_gc(p1, p2, mat, pts)
    ref = _crease_christoffel(p1, p2, mat, curve, th)
    _rel_close(g[5:-5], ref[5:-5], 1e-7)


# ----------------------------------------------------------------------------------------------
# (c) angle deficits of a conforming triangulation
# ----------------------------------------------------------------------------------------------
_GX4, _GW4 = np.polynomial.legendre.leggauss(4)


def _edge_length(pattern, mat, p, q):
    d = q - p
    x = p[:, None, :] + (0.5 + 0.5 * _GX4)[None, :, None] * d[:, None, :]
    a = ms.metric(pattern, mat, x.reshape(-1, 2)).reshape(len(p), len(_GX4), 2, 2)
    return np.sqrt(np.einsum("ni,nkij,nj->nk", d, a, d)) @ (0.5 * _GW4)


def _angle_deficits(verts, tris, region_patterns, tri_region, mat):
    total = np.zeros(len(verts))
    for reg, pat in region_patterns.items():
        T = tris[tri_region == reg]
        P = [verts[T[:, i]] for i in range(3)]
        L = [_edge_length(pat, mat, P[(i + 1) % 3], P[(i + 2) % 3]) for i in range(3)]   # opposite vertex i
        for i in range(3):
            a, b, c = L[i], L[(i + 1) % 3], L[(i + 2) % 3]
            ang = np.arccos(np.clip((b * b + c * c - a * a) / (2 * b * c), -1, 1))
            np.add.at(total, T[:, i], ang)
    return 2 * np.pi - total


def test_angle_deficit_route_for_spiral_twinning():
    import triangle

    mat, alpha = MAT_A, 1.25
    W, H, Y = 0.5, 1.5, 1.0
    yi = np.linspace(-H, H, 61)
    verts = np.concatenate([[[-W, -H], [W, -H], [W, H], [-W, H]], np.stack([np.zeros_like(yi), yi], 1)])
    segs = [[0, 1], [1, 2], [2, 3], [3, 0]] + [[4 + i, 5 + i] for i in range(len(yi) - 1)]
    mesh = triangle.triangulate({"vertices": verts, "segments": np.array(segs)}, "pq30a0.0012")
    V, T = mesh["vertices"], mesh["triangles"]
    reg = np.where(V[T].mean(1)[:, 0] < 0, 1, 2)
    pats = {1: ms.LogSpiral(alpha, (-C, 0.0)), 2: ms.LogSpiral(-alpha, (C, 0.0))}
    deficit = _angle_deficits(V, T, pats, reg, mat)
    interior = (np.abs(V[:, 0]) < W - 1e-9) & (np.abs(V[:, 1]) < H - 1e-9)
    band = interior & (np.abs(V[:, 1]) <= Y)
    measured = deficit[band].sum()
    y = np.linspace(-Y, Y, 2001)
    l, g = crease_gc(pats[1], pats[2], mat, np.stack([np.zeros_like(y), y], 1))
    expected = total_gc(l, g)
    assert abs(expected) > 0.1
    assert measured == pytest.approx(expected, rel=0.02)         # 0.7 % here, 0.13 % at 2.4x finer
    # the bulk (log spirals are flat away from their centres) carries no curvature
    far = interior & (np.abs(V[:, 0]) > 0.15)
    assert np.abs(deficit[far]).max() < 0.02 * np.abs(deficit[band & (np.abs(V[:, 0]) < 1e-12)]).max()


# ----------------------------------------------------------------------------------------------
# active/passive interfaces
# ----------------------------------------------------------------------------------------------
def _compatible_spiral_curve(alpha, center, mat, sign, r0=0.6, th0=0.3):
    """A compatible active/passive line of LogSpiral(alpha, center): its tangent makes the angle
    beta = alpha + sign theta_c with the radial direction, so it is the log-spiral curve
    r = r0 exp((theta - th0) cot beta) (tangent ~ cos(beta) e_r + sin(beta) e_theta, director
    cos(alpha) e_r + sin(alpha) e_theta: angle sign theta_c between them, |U t| = 1 exactly)."""
    from morphsim.theory.compat import active_passive_angle

    beta = alpha + sign * active_passive_angle(mat.lambda_par, mat.lambda_perp)
    cot = math.cos(beta) / math.sin(beta)
    c = np.asarray(center, float)
    return lambda th: c + r0 * np.exp((th - th0) * cot)[:, None] * np.stack([np.cos(th), np.sin(th)], 1)


@pytest.mark.parametrize("mat", [MAT_A, MAT_B, MAT_C])
@pytest.mark.parametrize("alpha,sign", [(1.0, 1), (1.0, -1), (math.pi / 2, 1), (-0.4, -1)])
def test_active_passive_crease_matches_christoffel(mat, alpha, sign):
    active = ms.LogSpiral(alpha, (0.1, -0.2))
    curve = _compatible_spiral_curve(alpha, (0.1, -0.2), mat, sign)
    th = np.linspace(0.3, 1.8, 1501)
    pts = curve(th)
    assert interface_kind(active, ms.Passive(), mat, pts) == "active_passive"
    ref = _crease_christoffel(active, ms.Passive(), mat, curve, th)     # asserts |U t| = 1 as well
    _, g = crease_gc(active, ms.Passive(), mat, pts)
    # same tolerance as the twinning routes above (spline tangents of 1501 points, 5-point differences)
    _rel_close(g[5:-5], ref[5:-5], 1e-5)
    assert np.max(np.abs(ref)) > 0.01       # a crease that carries curvature (0.031 - 1.4 on these curves)
    # the passive side on the left: the traversal reversed with the sides swapped gives the same profile
    _, g_rev = crease_gc(ms.Passive(), active, mat, pts[::-1])
    # (the spline through the reversed points differs in rounding: 6e-8 of the scale measured)
    np.testing.assert_allclose(g_rev[::-1], g, rtol=0, atol=1e-6 * np.max(np.abs(g)))
    # and the passive side's term really is the plane curvature: dropping it changes the result
    _, kg = geodesic_curvature(active, mat, pts)
    assert np.max(np.abs(kg - g)) > 0.1 * np.max(np.abs(g))


def test_active_passive_angle_deficit_route():
    """Route (c) on the scene's straight crease: LogSpiral(-theta_c) about the origin, whose compatible
    'plus' line is the radial x axis; active above (on the left of the traversal towards +x), passive
    below; the band x in [0.3, 0.9] away from the centre."""
    import triangle

    from morphsim.theory.compat import active_passive_angle

    mat = ms.LCE(0.9)
    active = ms.LogSpiral(-active_passive_angle(mat.lambda_par, mat.lambda_perp), (0.0, 0.0))
    X0, X1, H, A, B = 0.15, 1.05, 0.3, 0.3, 0.9
    xi = np.linspace(X0, X1, 46)
    verts = np.concatenate([[[X0, -H], [X1, -H], [X1, H], [X0, H]], np.stack([xi, np.zeros_like(xi)], 1)])
    segs = [[0, 1], [1, 2], [2, 3], [3, 0]] + [[4 + i, 5 + i] for i in range(len(xi) - 1)]
    mesh = triangle.triangulate({"vertices": verts, "segments": np.array(segs)}, "pq30a0.0006")
    V, T = mesh["vertices"], mesh["triangles"]
    reg = np.where(V[T].mean(1)[:, 1] > 0, 1, 2)
    deficit = _angle_deficits(V, T, {1: active, 2: ms.Passive()}, reg, mat)
    interior = (V[:, 0] > X0 + 1e-9) & (V[:, 0] < X1 - 1e-9) & (np.abs(V[:, 1]) < H - 1e-9)
    line = interior & (np.abs(V[:, 1]) < 1e-12)
    measured = deficit[line & (V[:, 0] >= A) & (V[:, 0] <= B)].sum()
    x = np.linspace(A, B, 2001)
    l, g = crease_gc(active, ms.Passive(), mat, np.stack([x, np.zeros_like(x)], 1))
    expected = total_gc(l, g)
    assert abs(expected) > 0.1
    # the interface vertices 0.31 .. 0.89 (spacing 0.02) have dual segments covering exactly [A, B];
    # measured relative difference 7.2e-5 (total 0.1683 rad), x4
    assert measured == pytest.approx(expected, rel=3e-4)
    # off the crease both metrics are flat (a log-spiral away from its centre, the identity): measured
    # 0.0097 of the largest crease deficit, x2
    off = interior & (np.abs(V[:, 1]) > 0.05)
    assert np.abs(deficit[off]).max() < 0.02 * np.abs(deficit[line]).max()


# ----------------------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------------------
def test_bad_input():
    pat1, pat2 = ms.LogSpiral(1.0, (-C, 0.0)), ms.LogSpiral(-1.0, (C, 0.0))
    line = np.stack([np.zeros(10), np.linspace(-1, 1, 10)], 1)
    with pytest.raises(ValueError, match="at least 3 points"):
        crease_gc(pat1, pat2, MAT_A, line[:2])
    with pytest.raises(ValueError, match="at least 3 points"):
        geodesic_curvature(pat1, MAT_A, line[:2])
    with pytest.raises(ValueError, match="not metric-compatible"):
        crease_gc(pat1, pat2, MAT_A, line + [0.3, 0.0])
    with pytest.raises(ValueError, match="material"):
        crease_gc(pat1, pat2, ms.Gel(1.1), line)
    with pytest.raises(ValueError, match="two passive regions"):
        crease_gc(ms.Passive(), ms.Passive(), MAT_A, line)
    with pytest.raises(ValueError, match=r"not metric-compatible: .*\|U t\|"):
        crease_gc(pat1, ms.Passive(), MAT_A, line)                  # x = 0 is no active/passive line of pat1
    with pytest.raises(ValueError, match="kind = 'twinning'"):
        crease_gc(pat1, ms.Passive(), MAT_A, line, kind="twinning")
    with pytest.raises(ValueError, match="pattern2"):
        crease_gc(pat1, "passive", MAT_A, line)
    with pytest.raises(ValueError, match="kind"):
        crease_gc(pat1, pat2, MAT_A, line, kind="smooth")
    with pytest.raises(ValueError, match="coincide"):
        crease_gc(pat1, pat2, MAT_A, np.concatenate([line[:3], line[2:]]))
    with pytest.raises(ValueError, match="interface"):
        crease_gc(pat1, pat2, MAT_A, np.zeros((5, 3)))
    with pytest.raises(ValueError, match="c = "):
        spiral_twinning_gc_example(0.1, 1.0, -1.0, MAT_A)

    class Iface:                                    # any object with .points is accepted
        points = line
    l, g = crease_gc(pat1, pat2, MAT_A, Iface())
    assert len(l) == len(g) == 10
