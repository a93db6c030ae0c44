"""Conforming meshes: validity, interfaces as chains of edges, regions from seeds, snapping, errors."""
import math

import numpy as np
import pytest

from morphsim.geometry.domain import Disc, Polygon, Rectangle
from morphsim.geometry.mesh import AREA_FACTOR, check_regions, conforming_mesh, mesh_quality


def signed_areas(m):
    a, b, c = m.V[m.T[:, 0]], m.V[m.T[:, 1]], m.V[m.T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def circle(r, n=801, center=(0.0, 0.0)):
    t = np.linspace(0, 2 * np.pi, n)
    return np.asarray(center) + r * np.c_[np.cos(t), np.sin(t)]


def interface_length(m, cid=None):
    ie = m.interface_edges if cid is None else m.interface_edges[m.curve_id == cid]
    return float(np.linalg.norm(m.V[ie[:, 1]] - m.V[ie[:, 0]], axis=1).sum())


def piece_length(p, closed):
    q = np.vstack([p, p[:1]]) if closed else p
    return float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum())


# ----------------------------------------------------------------------------------------------
def test_disc_mesh_is_valid():
    edge = 0.02
    m = conforming_mesh(Disc(1.0), edge)
    assert m.V.dtype == np.float64 and m.T.dtype == np.int32 and m.region.dtype == np.int32
    assert np.all(signed_areas(m) > 0)
    # a disc: Euler characteristic 1, total area = that of the boundary polygon
    assert len(m.V) - len(m.edges) + len(m.T) == 1
    n = len(Disc(1.0).boundary(edge))
    area = 0.5 * n * math.sin(2 * math.pi / n)
    assert signed_areas(m).sum() == pytest.approx(area, rel=1e-12)
    # boundary vertices on the circle (Triangle adds no Steiner points off it here)
    rb = np.hypot(*m.V[np.unique(m.boundary_edges)].T)
    assert np.all(rb <= 1 + 1e-12) and np.all(rb >= math.cos(math.pi / n) - 1e-12)
    q = mesh_quality(m)
    assert q.min_angle >= 30.0 - 1e-6
    assert 0.9 * edge < q.mean_edge < 1.1 * edge and q.max_edge < 1.75 * edge   # mean edge ~ mesh.edge
    assert np.all(m.region == 0) and len(m.interface_edges) == 0
    # triangle count from the area and the mesher's two constraints (measured 19797 at edge 0.02):
    # * no triangle exceeds the area cap AREA_FACTOR * sqrt(3)/4 edge^2 (Triangle's "a" switch is a hard
    #   cap), so len(T) >= area / cap (12508);
    # * every angle >= 30 deg gives area_t >= K30 * s_t^2 with s_t the triangle's mean side and K30 that of
    #   the 30-30-120 triangle, (sqrt(3)/4) / ((2 + sqrt(3))/3)^2 = 0.2798; with the mean of s_t >= 0.9 edge
    #   (measured 0.986 edge) Cauchy-Schwarz gives len(T) <= area / (K30 (0.9 edge)^2) (34652)
    cap = AREA_FACTOR * math.sqrt(3.0) / 4.0 * edge ** 2
    assert signed_areas(m).max() <= cap * (1 + 1e-12)
    s_t = np.linalg.norm(m.V[np.roll(m.T, -1, axis=1)] - m.V[m.T], axis=-1).mean(axis=1)
    assert s_t.mean() >= 0.9 * edge
    k30 = (math.sqrt(3.0) / 4.0) / ((2.0 + math.sqrt(3.0)) / 3.0) ** 2
    assert area / cap <= len(m.T) <= area / (k30 * (0.9 * edge) ** 2)


def test_deterministic():
    kw = dict(curves=[np.array([[0.0, -2.0], [0.0, 2.0]])], seeds=[[-0.5, 0.0], [0.5, 0.0]])
    a = conforming_mesh(Disc(1.0), 0.05, **kw)
    b = conforming_mesh(Disc(1.0), 0.05, **kw)
    for f in ("V", "T", "region", "interface_edges", "curve_id", "interface_tris"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_straight_interface_clipped_and_regions():
    # the curve overshoots the domain at both ends: clipped at the boundary polygon
    m = conforming_mesh(Disc(1.0), 0.04, curves=[np.array([[0.0, -1.5], [0.0, 1.5]])],
                        seeds=[[-0.5, 0.2], [0.5, -0.2]])
    x = m.V[:, 0]
    # interface edges lie on x = 0 and cover the clipped chord
    assert np.abs(x[m.interface_edges]).max() < 1e-15
    assert np.all(m.curve_id == 0)
    assert len(m.pieces) == 1 and not m.piece_closed[0]
    assert interface_length(m) == pytest.approx(piece_length(m.pieces[0], False), rel=1e-13)
    ends = m.pieces[0][[0, -1]]
    assert np.all(np.abs(np.abs(ends[:, 1]) - 1.0) < 2e-3)          # on the boundary polygon
    # no triangle straddles x = 0; region follows the side
    xt = x[m.T]
    assert np.all((xt.max(1) <= 1e-15) | (xt.min(1) >= -1e-15))
    c = m.centroids
    assert np.array_equal(m.region, (c[:, 0] > 0).astype(np.int32))
    # each interface edge: left triangle on the left of its direction
    d = m.V[m.interface_edges[:, 1]] - m.V[m.interface_edges[:, 0]]
    cl, cr = c[m.interface_tris[:, 0]], c[m.interface_tris[:, 1]]
    p0 = m.V[m.interface_edges[:, 0]]
    crs = lambda u, v: u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    assert np.all(crs(d, cl - p0) > 0) and np.all(crs(d, cr - p0) < 0)
    assert np.all(d[:, 1] > 0)                                      # oriented along the curve (+y)
    assert m.component.max() == 1


def test_circle_interface_inside():
    R = 0.5
    m = conforming_mesh(Disc(1.0), 0.04, curves=[circle(R)], seeds=[[0.0, 0.0], [0.8, 0.0]])
    assert m.piece_closed.tolist() == [True]
    r = np.hypot(*m.V.T)
    rv = r[m.interface_edges]
    sag = 0.04 ** 2 / (8 * R)
    assert np.all(rv <= R + 1e-12) and np.all(rv >= R - sag)
    rt = r[m.T]
    inner = m.region == 0
    assert np.all(rt[inner].max(1) <= R + 1e-12)
    assert np.all(rt[~inner].min(1) >= R - sag)
    assert np.array_equal(inner, np.hypot(*m.centroids.T) < R)
    assert interface_length(m) == pytest.approx(piece_length(m.pieces[0], True), rel=1e-13)
    assert interface_length(m) == pytest.approx(2 * math.pi * R, rel=2e-3)


def test_crossing_curves_four_regions():
    curves = [np.array([[-2.0, 0.0], [2.0, 0.0]]), np.array([[-2.0, -2.0], [2.0, 2.0]])]
    seeds = [[0.5, 0.1], [0.1, 0.5], [-0.5, -0.1], [-0.1, -0.5]]
    m = conforming_mesh(Disc(1.0), 0.05, curves=curves, seeds=seeds)
    # the crossing is a vertex shared by both curves' edges
    o = int(np.argmin(np.hypot(*m.V.T)))
    assert np.hypot(*m.V[o]) < 1e-15
    for cid in (0, 1):
        assert np.any(m.interface_edges[m.curve_id == cid] == o)
        assert interface_length(m, cid) == pytest.approx(
            sum(piece_length(p, False) for p, c in zip(m.pieces, m.piece_curve) if c == cid), rel=1e-13)
    c = m.centroids
    above_x = c[:, 1] > 0
    above_diag = c[:, 1] > c[:, 0]
    expect = np.where(above_x & ~above_diag, 0, np.where(above_x & above_diag, 1,
                      np.where(~above_x & ~above_diag, 3, 2)))
    assert np.array_equal(m.region, expect)
    # no triangle straddles either line
    for f in (m.V[:, 1], m.V[:, 1] - m.V[:, 0]):
        ft = f[m.T]
        assert np.all((ft.max(1) <= 1e-14) | (ft.min(1) >= -1e-14))


def test_t_junction_three_regions_with_snapping():
    # the second curve starts 1e-6 from the first (snapped onto it) and overshoots the boundary
    curves = [np.array([[0.0, -2.0], [0.0, 2.0]]), np.array([[1e-6, 0.0], [2.0, 0.0]])]
    m = conforming_mesh(Disc(1.0), 0.05, curves=curves, seeds=[[-0.5, 0.0], [0.5, 0.5], [0.5, -0.5]])
    c = m.centroids
    expect = np.where(c[:, 0] < 0, 0, np.where(c[:, 1] > 0, 1, 2))
    assert np.array_equal(m.region, expect)
    j = m.interface_edges[m.curve_id == 1]
    assert np.abs(m.V[j, 1]).max() < 1e-15
    assert np.min(np.abs(m.V[j, 0])) < 1e-15                         # starts on the line x = 0


def test_endpoint_just_short_of_boundary_is_snapped():
    edge = 0.05
    chord = np.array([[0.0, -0.99995], [0.0, 0.99995]])     # 5e-5 < edge / 1000 inside the circle
    m = conforming_mesh(Disc(1.0), edge, curves=[chord], seeds=[[-0.5, 0.0], [0.5, 0.0]])
    ends = m.pieces[0][[0, -1]]
    bverts = m.V[np.unique(m.boundary_edges)]
    for e in ends:
        assert np.min(np.linalg.norm(bverts - e, axis=1)) < 1e-15     # the end is a boundary vertex
    assert np.array_equal(m.region, (m.centroids[:, 0] > 0).astype(np.int32))
    # a gap larger than the tolerance leaves one region: two seeds there are an error
    with pytest.raises(ValueError, match=r"seeds\[0\] = \(-0\.5, 0\) and seeds\[1\] = \(0\.5, 0\).*same region"):
        conforming_mesh(Disc(1.0), edge, curves=[np.array([[0.0, -0.9], [0.0, 0.9]])],
                        seeds=[[-0.5, 0.0], [0.5, 0.0]])


def test_curve_along_boundary_is_dropped():
    rect = Rectangle(2.0, 1.0)
    curve = np.array([[-1.2, -0.5], [0.0, -0.5], [0.0, 0.5], [0.0, 0.8]])
    m = conforming_mesh(rect, 0.05, curves=[curve], seeds=[[-0.5, 0.0], [0.5, 0.0]])
    assert np.abs(m.V[m.interface_edges, 0]).max() < 1e-15
    assert interface_length(m) == pytest.approx(1.0, rel=1e-13)
    assert np.array_equal(m.region, (m.centroids[:, 0] > 0).astype(np.int32))
    # corners of the rectangle survive
    for corner in rect.corners():
        assert np.min(np.linalg.norm(m.V - corner, axis=1)) < 1e-15
    assert mesh_quality(m).min_angle >= 30.0 - 1e-6


def test_wiggly_curve_leaving_and_reentering():
    x = np.linspace(-1.2, 1.2, 2001)
    curve = np.c_[x, 0.95 * np.sin(3 * x)]
    m = conforming_mesh(Disc(1.0), 0.03, curves=[curve])
    assert len(m.pieces) == 3 and m.component.max() + 1 == 4
    r = np.hypot(*m.V[m.interface_edges].reshape(-1, 2).T)
    assert r.max() <= 1.0 + 1e-12
    f = m.V[:, 1] - 0.95 * np.sin(3 * m.V[:, 0])
    assert np.abs(f[m.interface_edges]).max() < 1e-3


def test_polygon_domain_and_extra_points():
    dom = Polygon(((0, 0), (2, 0), (2, 1), (1, 1.5), (0, 1)))
    m = conforming_mesh(dom, 0.05, points=[[0.5, 0.5], [1.0, 0.0], [3.0, 3.0]])
    assert m.point_vertex[2] == -1
    assert np.allclose(m.V[m.point_vertex[:2]], [[0.5, 0.5], [1.0, 0.0]], atol=1e-15)
    assert np.all(signed_areas(m) > 0)
    assert signed_areas(m).sum() == pytest.approx(2.5, rel=1e-12)


def test_unreached_component_reported():
    m = conforming_mesh(Disc(1.0), 0.05, curves=[circle(0.5)], seeds=[[0.0, 0.0]])
    assert np.all(m.region[np.hypot(*m.centroids.T) > 0.5] == -1)
    with pytest.raises(ValueError, match=r"triangles not reached by any region seed: add a seed in the region "
                                         r"containing \(") as e:
        check_regions(m)
    x, y = map(float, str(e.value).split("containing (")[1].split(")")[0].split(","))
    assert 0.5 < math.hypot(x, y) < 1.0


@pytest.mark.parametrize("edge, match", [
    (0.0, r"edge = 0\.0: the target edge length must be a finite number > 0"),
    (-0.1, r"edge = -0\.1: the target edge length must be a finite number > 0"),
    (float("nan"), r"edge = nan"),
    ("big", r"edge = 'big'"),
    (1.5, r"edge = 1\.5 is larger than the domain \(diameter 1\.99988\): allowed 0 < edge <= 0\.99994"),
])
def test_bad_edge(edge, match):
    with pytest.raises(ValueError, match=match):
        conforming_mesh(Disc(1.0), edge)


def test_bad_inputs():
    line = [np.array([[0.0, -2.0], [0.0, 2.0]])]
    with pytest.raises(ValueError, match=r"seeds\[1\] = \(1\.5, 0\): outside the domain"):
        conforming_mesh(Disc(1.0), 0.1, curves=line, seeds=[[-0.5, 0.0], [1.5, 0.0]])
    with pytest.raises(ValueError, match=r"seeds\[1\] = \(0, 0\.3\): lies on curves\[0\]"):
        conforming_mesh(Disc(1.0), 0.1, curves=line, seeds=[[-0.5, 0.0], [0.0, 0.3]])
    with pytest.raises(ValueError, match=r"min_angle = 40: allowed 0 <= min_angle <= 34"):
        conforming_mesh(Disc(1.0), 0.1, min_angle=40)
    with pytest.raises(ValueError, match=r"curves\[1\]: expected an \(N, 2\) polyline"):
        conforming_mesh(Disc(1.0), 0.1, curves=[line[0], np.zeros((3, 3))])
    with pytest.raises(ValueError, match=r"max_area = -1"):
        conforming_mesh(Disc(1.0), 0.1, max_area=-1)
    with pytest.raises(ValueError, match=r"domain = 3"):
        conforming_mesh(3, 0.1)


def test_boundary_stays_evenly_spaced_at_crossings():
    edge = 0.04
    rng = np.random.default_rng(1)
    for _ in range(6):
        a = rng.uniform(0, np.pi)
        off = rng.uniform(-0.8, 0.8)
        n = np.array([np.cos(a), np.sin(a)])
        t = np.array([-n[1], n[0]])
        line = np.array([off * n - 2 * t, off * n + 2 * t])
        m = conforming_mesh(Disc(1.0), edge, curves=[line], seeds=[(off - 0.1) * n, (off + 0.1) * n])
        L = np.linalg.norm(m.V[m.boundary_edges[:, 1]] - m.V[m.boundary_edges[:, 0]], axis=1)
        assert L.min() >= 0.34 * edge and L.max() <= 1.4 * edge
        assert np.array_equal(m.region, (m.centroids @ n > off).astype(np.int32))


def test_points_on_a_curve_are_snapped_onto_it():
    # pattern centres on a continuous-metric interface (the x axis): cone tips on the crease
    m = conforming_mesh(Disc(1.0), 0.05, curves=[np.array([[-1.5, 0.0], [1.5, 0.0]])],
                        seeds=[[0.0, 0.5], [0.0, -0.5]], points=[[-0.5, 1e-6], [0.5, 0.0]])
    pv = m.point_vertex
    assert np.all(pv >= 0) and np.allclose(m.V[pv], [[-0.5, 0.0], [0.5, 0.0]], atol=1e-15)
    assert all(np.any(m.interface_edges == v) for v in pv)


def test_closed_curve_left_side_is_inside():
    m = conforming_mesh(Disc(1.0), 0.05, curves=[circle(0.5)], seeds=[[0.0, 0.0], [0.8, 0.0]])
    assert np.all(m.region[m.interface_tris[:, 0]] == 0) and np.all(m.region[m.interface_tris[:, 1]] == 1)
    m = conforming_mesh(Disc(1.0), 0.05, curves=[circle(0.5)[::-1]], seeds=[[0.0, 0.0], [0.8, 0.0]])
    assert np.all(m.region[m.interface_tris[:, 0]] == 1) and np.all(m.region[m.interface_tris[:, 1]] == 0)
