"""Analysis: deformed metric, strain measure, blunted zones, summaries, rigid fits, angle deficits, crease profile."""
import math

import numpy as np
import pytest

from morphsim.sim.measures import bar_zone_factor, blunted_mask, closest_on_polyline, feature_distance, crease_curvature_profile, interior_vertices, length_angle_deficits, principal_strains, profile_along_curve, strain, strain_summary, triangle_metric, vertex_angle_deficits
from morphsim.geometry.align import rigid_align
from morphsim.geometry.domain import Disc, Rectangle
from morphsim.geometry.mesh import conforming_mesh


def polar_mesh(N=24, rings=8, R=1.0):
    """Structured disc: an apex and ``rings`` rings of N vertices on common rays (anticlockwise)."""
    V = [(0.0, 0.0)]
    for j in range(1, rings + 1):
        r = R * j / rings
        V += [(r * math.cos(2 * math.pi * k / N), r * math.sin(2 * math.pi * k / N)) for k in range(N)]
    idx = lambda j, k: 1 + (j - 1) * N + k % N
    T = [(0, idx(1, k), idx(1, k + 1)) for k in range(N)]
    for j in range(1, rings):
        for k in range(N):
            T += [(idx(j, k), idx(j + 1, k), idx(j + 1, k + 1)), (idx(j, k), idx(j + 1, k + 1), idx(j, k + 1))]
    return np.array(V), np.array(T, dtype=np.int32)


def dinv(V, T):
    D = np.stack([V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]], axis=-1)
    return np.linalg.inv(D)


def rot3(ax, ang):
    ax = np.asarray(ax, float) / np.linalg.norm(ax)
    K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K


def rot2(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


@pytest.fixture(scope="module")
def disc():
    return conforming_mesh(Disc(1.0), 0.1)


# ----------------------------------------------------------------------------------------------
def test_triangle_metric_of_affine_map(disc):
    A = np.array([[1.2, 0.3], [-0.1, 0.9], [0.4, 0.2]])
    g = triangle_metric(disc.V @ A.T, disc.T, dinv(disc.V, disc.T))
    assert np.abs(g - A.T @ A).max() < 1e-13


def test_strain_of_known_deformation(disc):
    V, T = disc.V, disc.T
    Q = rot3([1, 2, 3], 0.7)[:, :2]                     # isometric embedding of the plane
    U = rot2(0.4) @ np.diag([1.3, 0.8]) @ rot2(-0.4)   # programmed spontaneous deformation: abar = U^T U
    abar = np.broadcast_to(U.T @ U, (len(T), 2, 2))
    for e1, e2 in [(0.1, -0.05), (3e-7, 1e-7), (0.0, 0.0)]:
        S = rot2(1.1) @ np.diag([1 + e1, 1 + e2]) @ rot2(-1.1)   # strain relative to the programmed metric
        F = Q @ S @ U
        g = triangle_metric(V @ F.T + [0.3, -1.0, 2.0], T, dinv(V, T))
        ps = principal_strains(g, abar)
        assert np.abs(ps - [max(e1, e2), min(e1, e2)]).max() < 1e-12
        assert np.abs(strain(g, abar) - math.sqrt(0.5 * (e1 ** 2 + e2 ** 2))).max() < 1e-12
    # a gross compression: stretch 0.5 along one axis
    g = np.broadcast_to(np.diag([0.25, 1.0]), (3, 2, 2))
    assert strain(g, np.broadcast_to(np.eye(2), (3, 2, 2))) == pytest.approx(np.full(3, math.sqrt(0.125)), abs=1e-15)
    with pytest.raises(ValueError, match=r"abar\[0\] = .*positive definite"):
        strain(g, -np.broadcast_to(np.eye(2), (3, 2, 2)))
    with pytest.raises(ValueError, match=r"g and abar: expected the same shape"):
        strain(g, np.broadcast_to(np.eye(2), (2, 2, 2)))


def test_blunted_mask():
    x, y = np.meshgrid(np.linspace(-1, 1, 81), np.linspace(-1, 1, 81))
    C = np.c_[x.ravel(), y.ravel()]
    C = C[np.hypot(*C.T) < 0.999]
    h, f = 0.01, 10
    line = np.array([[-1.0, 0.5], [1.0, 0.5]])             # one long segment: exact distances
    centres = [np.array([0.0, 0.0]), np.array([1.05, 0.0])]
    m = blunted_mask(C, centres, [line], h, factor=f, domain=Disc(1.0))
    expect = (np.hypot(*C.T) > 0.1) & (np.abs(C[:, 1] - 0.5) > 0.1)
    assert np.array_equal(m, expect)
    # without a domain the centre outside the disc counts too
    m2 = blunted_mask(C, centres, [line], h, factor=f)
    assert np.array_equal(m2, expect & (np.hypot(C[:, 0] - 1.05, C[:, 1]) > 0.1))
    assert (m & ~m2).sum() > 0
    # a closed curve: the square's closing edge counts
    sq = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    m3 = blunted_mask(C, [], [sq], 0.02, factor=5, closed=[True])
    d = np.abs(np.maximum(np.abs(C[:, 0]), np.abs(C[:, 1])) - 0.5)
    inside = np.maximum(np.abs(C[:, 0]), np.abs(C[:, 1])) <= 0.5
    exact = np.where(inside, d, np.hypot(np.maximum(np.abs(C[:, 0]) - 0.5, 0), np.maximum(np.abs(C[:, 1]) - 0.5, 0)))
    assert np.array_equal(m3, exact > 0.1)
    with pytest.raises(ValueError, match=r"thickness = 0: must be a finite number > 0"):
        blunted_mask(C, centres, [line], 0)


def test_bar_zone_factor_against_the_annulus_formula():
    """A strain ``c (h / r)^2`` about one centre on a uniformly sampled disc of radius R (the far field of a blunted
    tip).  Outside ``k h`` the largest 5 % of the strain lie in the annulus from ``k h`` to ``r95`` holding 5 % of
    the outside area, ``r95^2 = 0.95 k^2 h^2 + 0.05 R^2``, and the p95 is ``c h^2 / r95^2``: the bar ``b`` is met
    from ``k* = sqrt((c h^2 / b - 0.05 R^2) / (0.95 h^2))`` on.  The factor returned is the first of the
    search's steps (10 x 1.25^j) at or beyond ``k*``."""
    rng = np.random.default_rng(3)
    R, h, bar, kstar = 1.0, 0.01, 3e-3, 17.0
    c = bar * (0.95 * kstar ** 2 * h ** 2 + 0.05 * R ** 2) / h ** 2
    n = 400_000
    r, t = R * np.sqrt(rng.random(n)), 2 * np.pi * rng.random(n)
    C = np.c_[r * np.cos(t), r * np.sin(t)]
    d = feature_distance(C, [np.zeros(2)], [], 100 * h)
    assert np.allclose(d[np.isfinite(d)], r[np.isfinite(d)]) and np.all(np.isinf(d[r > 100 * h]))
    eps = c * (h / r) ** 2
    grid = 10.0 * 1.25 ** np.arange(12)
    assert bar_zone_factor(eps, d, h, bar) == pytest.approx(grid[grid >= kstar][0])     # 19.53
    # the sampled p95 at the step below k* (15.6) is above the bar by (r95(k*) / r95(15.6))^2 - 1 = 5.8 %, far beyond
    # the sampling error of a 95th percentile of 4e5 points (~0.1 %)
    assert bar_zone_factor(eps, d, h, bar, start=20.0) == 20.0
    assert bar_zone_factor(eps * 0.1, d, h, bar) == 10.0          # within the bar at the assumed zones already
    # a strain that needs more than is left outside: None
    assert bar_zone_factor(np.full(n, 1e-2), d, h, bar) is None
    with pytest.raises(ValueError, match="distance: expected one value per strain value"):
        bar_zone_factor(eps, d[:-1], h, bar)


def test_strain_summary():
    s = np.arange(100, dtype=float) / 100
    mask = s >= 0.5
    out = strain_summary(s, mask)
    assert out["all"]["max"] == 0.99 and out["all"]["rms"] == pytest.approx(math.sqrt(np.mean(s ** 2)), rel=1e-15)
    assert out["all"]["p95"] == pytest.approx(np.percentile(s, 95), rel=1e-15)
    assert out["outside"]["count"] == 50 and out["outside"]["max"] == 0.99
    assert out["outside"]["rms"] == pytest.approx(math.sqrt(np.mean(s[50:] ** 2)), rel=1e-15)
    w = np.where(s < 0.9, 1.0, 0.0)
    ow = strain_summary(s, mask, weights=w)
    assert ow["outside"]["rms"] == pytest.approx(math.sqrt(np.mean(s[50:90] ** 2)), rel=1e-15)
    assert ow["all"]["p95"] == pytest.approx(0.85, abs=1e-15)
    empty = strain_summary(s, np.zeros(100, bool))
    assert empty["outside"]["count"] == 0 and math.isnan(empty["outside"]["rms"])


def test_rigid_align():
    rng = np.random.default_rng(0)
    P = rng.normal(size=(50, 3))
    R0, t0 = rot3([0.3, -1, 0.5], 2.0), np.array([1.0, -2.0, 0.5])
    R, t, rms = rigid_align(P, P @ R0.T + t0)
    assert np.abs(R - R0).max() < 1e-13 and np.abs(t - t0).max() < 1e-13 and rms < 1e-13
    # a mirror image: proper rotations only, unless reflections are allowed
    M = np.diag([1.0, 1.0, -1.0])
    Q = P @ (R0 @ M).T + t0
    R, t, rms = rigid_align(P, Q)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12) and rms > 0.1
    R, t, rms = rigid_align(P, Q, allow_reflection=True)
    assert np.linalg.det(R) == pytest.approx(-1.0, abs=1e-12) and rms < 1e-13
    # a zero-weight outlier is ignored
    Q = P @ R0.T + t0
    Q[0] += 10.0
    w = np.ones(50)
    w[0] = 0.0
    R, t, rms = rigid_align(P, Q, weights=w)
    assert np.abs(R - R0).max() < 1e-13 and rms < 1e-13


def test_flat_and_gauss_bonnet_deficits(disc):
    V, T = disc.V, disc.T
    d = vertex_angle_deficits(np.c_[V, np.zeros(len(V))], T)
    inner = interior_vertices(T, len(V))
    assert np.all(np.isnan(d[~inner])) and np.abs(d[inner]).max() < 1e-13
    # any embedding of a disc: sum of interior deficits + boundary turning = 2 pi (discrete Gauss-Bonnet)
    z = 0.3 * np.sin(3 * V[:, 0]) * np.cos(2 * V[:, 1]) + 0.2 * V[:, 0] * V[:, 1]
    x3d = np.c_[V, z]
    d = vertex_angle_deficits(x3d, T)
    assert np.nanmax(np.abs(d)) > 1e-3
    u = x3d[np.roll(T, -1, 1)] - x3d[T]
    v = x3d[np.roll(T, -2, 1)] - x3d[T]
    ang = np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.einsum("mkd,mkd->mk", u, v))
    tot = np.bincount(T.ravel(), ang.ravel(), len(V))
    assert np.nansum(d) + np.sum(math.pi - tot[~inner]) == pytest.approx(2 * math.pi, abs=1e-11)
    # the same from edge lengths alone
    L = np.linalg.norm(u, axis=-1)
    assert np.nanmax(np.abs(length_angle_deficits(L, T, len(V)) - d)) < 1e-12


@pytest.mark.parametrize("phi", [0.6, 1.2])
def test_polyhedral_cone_deficit(phi):
    N = 24
    V, T = polar_mesh(N=N)
    r, th = np.hypot(*V.T), np.arctan2(V[:, 1], V[:, 0])
    x3d = np.c_[r * math.sin(phi) * np.cos(th), r * math.sin(phi) * np.sin(th), -r * math.cos(phi)]
    d = vertex_angle_deficits(x3d, T)
    gamma = math.acos(math.sin(phi) ** 2 * math.cos(2 * math.pi / N) + math.cos(phi) ** 2)
    assert d[0] == pytest.approx(2 * math.pi - N * gamma, abs=1e-12)
    assert d[0] == pytest.approx(2 * math.pi * (1 - math.sin(phi)), rel=1e-2)     # the smooth cone (N = 24)
    assert np.nanmax(np.abs(d[1:])) < 1e-12
    # profile along a straight crease through the tip: all the curvature in the tip's bin
    line = np.array([[-1.0, 0.0], [1.0, 0.0]])
    lc, dOdl = crease_curvature_profile(V, x3d, T, line, strip=0.05, bins=21)
    w = 2.0 / 21
    assert lc[10] == pytest.approx(1.0, abs=1e-15)
    assert dOdl[10] * w == pytest.approx(d[0], abs=1e-12)
    assert np.abs(np.delete(dOdl, 10)).max() < 1e-10


def test_straight_fold_has_no_concentrated_curvature():
    m = conforming_mesh(Rectangle(2.0, 1.0), 0.05, curves=[np.array([[0.0, -1.0], [0.0, 1.0]])])
    V = m.V
    beta = 0.7
    x3d = np.c_[V[:, 0] * math.cos(beta), V[:, 1], np.abs(V[:, 0]) * math.sin(beta)]   # a V-shaped fold
    lc, dOdl = crease_curvature_profile(V, x3d, m.T, np.array([[0.0, -0.5], [0.0, 0.5]]), strip=0.1, bins=10)
    assert np.allclose(lc, np.linspace(0.05, 0.95, 10), atol=1e-15)
    assert np.abs(dOdl).max() < 1e-11
    # the fold is real: dihedral angles along it are large, the deficits are not
    assert np.nanmax(np.abs(vertex_angle_deficits(x3d, m.T))) < 1e-12


def test_profile_binning_and_caps():
    delta = 0.01
    y = (np.arange(100) + 0.5) * delta
    pts = np.c_[np.full(100, 0.02), y]                        # within the strip, beside the curve
    vals = delta * (1.0 + y)
    extra = np.array([[0.5, 0.5], [0.0, -0.02], [0.0, 1.03]])  # beyond the strip; in the two end caps
    lc, per = profile_along_curve(np.vstack([pts, extra]), np.r_[vals, 7.0, 7.0, 7.0],
                                  np.array([[0.0, 0.0], [0.0, 1.0]]), strip=0.05, bins=10)
    assert np.allclose(per, 1.0 + lc, rtol=1e-12)
    lc2, per2 = profile_along_curve(pts, vals, np.array([[0.0, 0.0], [0.0, 1.0]]), 0.05, bins=[0.0, 0.5, 1.0])
    assert np.allclose(per2, [1.25, 1.75], rtol=1e-12)
    d, arc, end = closest_on_polyline(extra, np.array([[0.0, 0.0], [0.0, 1.0]]))
    assert np.allclose(d, [0.5, 0.02, 0.03]) and np.allclose(arc, [0.5, 0.0, 1.0]) and end.tolist() == [False, True, True]
    with pytest.raises(ValueError, match=r"bins = 0: expected a positive integer"):
        profile_along_curve(pts, vals, np.array([[0.0, 0.0], [0.0, 1.0]]), 0.05, bins=0)
    with pytest.raises(ValueError, match=r"strip = -1: must be a finite number > 0"):
        profile_along_curve(pts, vals, np.array([[0.0, 0.0], [0.0, 1.0]]), -1, bins=3)
