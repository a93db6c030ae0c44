"""Programmed lengths: exactness, shared edges, interface mismatch, convergence, cone deficit, errors."""
import math

import numpy as np
import pytest

from morphsim.sim.measures import length_angle_deficits
from morphsim.geometry.domain import Disc, Rectangle
from morphsim.geometry.mesh import conforming_mesh
from morphsim.sim.programmed import pattern_metrics, programmed_lengths
from morphsim.theory.patterns import LCE, Circle, Uniform

MAT = LCE(0.8)
VERTICAL = [np.array([[0.0, -1.0], [0.0, 1.0]])]
SPLIT_EDGE = 0.05


@pytest.fixture(scope="module")
def split_rect():
    return conforming_mesh(Rectangle(2.0, 1.0), SPLIT_EDGE, curves=VERTICAL, seeds=[[-0.5, 0.0], [0.5, 0.0]])


@pytest.mark.parametrize("mode", ["edge", "centroid"])
def test_uniform_metric_is_reproduced_exactly(mode):
    a = np.array([[1.3, 0.2], [0.2, 0.7]])
    m = conforming_mesh(Disc(1.0), 0.1)
    pm = programmed_lengths(m, lambda p: np.broadcast_to(a, (len(p), 2, 2)), mode=mode)
    e = m.V[np.roll(m.T, -1, axis=1)] - m.V[m.T]
    assert np.allclose(pm.rest1, np.sqrt(np.einsum("mki,ij,mkj->mk", e, a, e)), rtol=1e-14, atol=0)
    assert np.abs(pm.abar - a).max() < 1e-13
    assert pm.triangle_inequality_ok and len(pm.violating) == 0
    assert pm.mode == mode and pm.interface.max == 0.0 and len(pm.interface.relative) == 0


def test_shared_edges_agree_exactly_within_a_region(split_rect):
    m = split_rect
    pm = programmed_lengths(m, pattern_metrics([Circle((-0.6, 0.0)), Circle((0.6, 0.0))], MAT))
    a, b = m.T.reshape(-1), np.roll(m.T, -1, axis=1).reshape(-1)
    t = np.repeat(np.arange(len(m.T)), 3)
    L = pm.rest1.reshape(-1)
    key = a.astype(np.int64) * len(m.V) + b
    twin = {k: i for i, k in enumerate(key)}
    pairs = np.array([(i, twin[bb * len(m.V) + aa]) for i, (aa, bb) in enumerate(zip(a, b))
                      if bb * len(m.V) + aa in twin])
    same = m.region[t[pairs[:, 0]]] == m.region[t[pairs[:, 1]]]
    assert same.sum() > 1000
    assert np.array_equal(L[pairs[same, 0]], L[pairs[same, 1]])          # bitwise
    # the centroid mode does not have this property
    pc = programmed_lengths(m, pattern_metrics([Circle((-0.6, 0.0)), Circle((0.6, 0.0))], MAT), mode="centroid")
    Lc = pc.rest1.reshape(-1)
    assert np.abs(Lc[pairs[same, 0]] - Lc[pairs[same, 1]]).max() > 1e-3


def test_compatible_straight_interface_vs_incompatible(split_rect):
    m = split_rect
    # two concentric-circle patterns mirrored in x = 0: compatible along x = 0 (equal angles)
    pm = programmed_lengths(m, pattern_metrics([Circle((-0.6, 0.0)), Circle((0.6, 0.0))], MAT), n_gauss=3)
    # the clipped curve x = 0, |y| <= 0.5 (length 1) is resampled at spacing <= edge and Triangle only
    # splits segments, so the interface edges cover it with edges <= edge: count >= length / edge; a
    # factor 2 above allows every segment to be split once (measured: 20 edges of length edge each)
    edge = SPLIT_EDGE
    elen = np.linalg.norm(m.V[m.interface_edges[:, 1]] - m.V[m.interface_edges[:, 0]], axis=1)
    assert elen.sum() == pytest.approx(1.0, rel=1e-12) and elen.max() <= edge * (1 + 1e-12)
    assert 1.0 / edge <= len(m.interface_edges) <= 2 * 1.0 / edge
    assert len(pm.interface.relative) == len(m.interface_edges)
    assert pm.interface.max < 1e-6
    assert pm.interface.per_curve()[0]["count"] == len(m.interface_edges)
    # circles against a uniform director along x: |U t| = lambda_perp on the right, between lambda_par
    # and lambda_perp on the left
    bad = programmed_lengths(m, pattern_metrics([Circle((-0.6, 0.0)), Uniform(0.0)], MAT))
    y = 0.5 * (m.V[m.interface_edges[:, 0], 1] + m.V[m.interface_edges[:, 1], 1])
    cos2 = 0.36 / (0.36 + y ** 2)                    # (t . n_left)^2 at the edge midpoint
    lp, lq = MAT.lambda_par, MAT.lambda_perp
    expect = np.abs(np.sqrt(lp ** 2 * cos2 + lq ** 2 * (1 - cos2)) - lq)
    expect /= 0.5 * (np.sqrt(lp ** 2 * cos2 + lq ** 2 * (1 - cos2)) + lq)
    assert bad.interface.max > 0.3
    assert np.allclose(bad.interface.relative, expect, rtol=0.02)
    # the reported sides are those of the oriented edge's left and right triangles
    # (the curve runs along +y, so the left side is x < 0: region 0)
    assert np.all(m.region[m.interface_tris[:, 0]] == 0) and np.all(m.region[m.interface_tris[:, 1]] == 1)
    elen = np.linalg.norm(m.V[m.interface_edges[:, 1]] - m.V[m.interface_edges[:, 0]], axis=1)
    assert np.allclose(bad.interface.right, lq * elen, rtol=1e-14)
    assert np.all(bad.interface.left < bad.interface.right) and np.all(bad.interface.left > lp * elen)


def test_compatible_hyperbola_mismatch_is_second_order():
    # |r1| - |r2| = 2a: a twinning interface between circle patterns about the foci (+-c, 0)
    c, a = 0.6, 0.3
    b = math.sqrt(c * c - a * a)
    y = np.linspace(-1.0, 1.0, 4001)
    curve = np.c_[a * np.sqrt(1 + y ** 2 / b ** 2), y]
    fns = pattern_metrics([Circle((-c, 0.0)), Circle((c, 0.0))], MAT)
    out = []
    for edge in (0.05, 0.025):
        m = conforming_mesh(Rectangle(2.0, 1.4), edge, curves=[curve], seeds=[[-0.5, 0.0], [0.9, 0.0]])
        out.append(programmed_lengths(m, fns).interface.max)
    assert out[0] < 2e-3 and out[1] < 0.3 * out[0]


def test_centroid_and_edge_modes_converge():
    fns = pattern_metrics([Circle((0.0, -2.0))], MAT)          # smooth: centre outside the domain
    diff = []
    for edge in (0.1, 0.05, 0.025):
        m = conforming_mesh(Rectangle(1.0, 1.0), edge)
        pe, pc = programmed_lengths(m, fns), programmed_lengths(m, fns, mode="centroid")
        diff.append(np.abs(pe.abar - pc.abar).max())
        if edge == 0.05:
            p8 = programmed_lengths(m, fns, n_gauss=8)
            assert np.abs(pe.rest1 / p8.rest1 - 1).max() < 1e-11         # Gauss-Legendre converged
    assert diff[0] > diff[1] > diff[2] and diff[2] < 0.4 * diff[0]


def test_cone_deficit_from_programmed_lengths():
    # concentric circles: a cone with sin(phi) = lambda_par / lambda_perp, deficit 2 pi (1 - sin phi)
    m = conforming_mesh(Disc(1.0), 0.05, points=[[0.0, 0.0]])
    pm = programmed_lengths(m, pattern_metrics([Circle()], MAT))
    d = length_angle_deficits(pm.rest1, m.T, len(m.V))
    r = np.hypot(*m.V.T)
    target = 2 * math.pi * (1 - MAT.lambda_par / MAT.lambda_perp)
    assert np.nansum(d[r < 0.3]) == pytest.approx(target, rel=5e-3)
    assert np.nanmax(np.abs(d[r > 0.3])) < 2e-3
    assert d[m.point_vertex[0]] > 0.9 * target


def test_bad_inputs(split_rect):
    m = split_rect
    fns = pattern_metrics([Circle((-0.6, 0.0)), Circle((0.6, 0.0))], MAT)
    with pytest.raises(ValueError, match=r"mode = 'vertex': allowed 'edge' or 'centroid'"):
        programmed_lengths(m, fns, mode="vertex")
    with pytest.raises(ValueError, match=r"n_gauss = 0: allowed an integer number of quadrature points, 1 <= n_gauss <= 20"):
        programmed_lengths(m, fns, n_gauss=0)
    with pytest.raises(ValueError, match=r"region_metric: 1 metric\(s\) given but the mesh has 2 regions"):
        programmed_lengths(m, fns[:1])
    with pytest.raises(ValueError, match=r"region_metric\[1\]: expected an \(N, 2, 2\) array"):
        programmed_lengths(m, [fns[0], lambda p: np.zeros((len(p), 3))])
    with pytest.raises(ValueError, match=r"region_metric\[0\]: not positive definite"):
        programmed_lengths(m, [lambda p: -np.broadcast_to(np.eye(2), (len(p), 2, 2)), fns[1]])
    un = conforming_mesh(Rectangle(2.0, 1.0), 0.1, curves=VERTICAL, seeds=[[-0.5, 0.0]])
    with pytest.raises(ValueError, match=r"triangles not reached by any region seed: add a seed in the region containing \(0\."):
        programmed_lengths(un, fns)


def test_invalid_integrated_triangles_fall_back_to_the_centroid_metric():
    """Strong contraction next to a circle pattern's centre on a coarse mesh: some triangles' three
    edge-integrated lengths make no triangle; those take the centroid metric, all others keep theirs."""
    from morphsim import Circle, LCE, metric as metric_of
    from morphsim.geometry.domain import Disc
    from morphsim.geometry.mesh import conforming_mesh

    mesh = conforming_mesh(Disc(1.0), 0.04, seeds=[(0.013, 0.021)])
    mat = LCE(0.3)
    pat = Circle((0.013, 0.021))
    fn = lambda p: metric_of(pat, mat, p)
    pm = programmed_lengths(mesh, [fn], mode="edge")
    cm = programmed_lengths(mesh, [fn], mode="centroid")
    assert pm.triangle_inequality_ok and len(pm.violating) == 0
    assert len(pm.fallback) >= 1
    np.testing.assert_allclose(pm.rest1[pm.fallback], cm.rest1[pm.fallback], rtol=1e-14)
    keep = np.setdiff1d(np.arange(len(mesh.T)), pm.fallback)
    assert np.all(np.linalg.eigvalsh(pm.abar) > 0)
    assert np.max(np.abs(pm.rest1[keep] - cm.rest1[keep]) / cm.rest1[keep]) > 1e-4   # edge mode kept elsewhere
