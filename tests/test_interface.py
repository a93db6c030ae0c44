"""Interface tracing (eq. 2.3-2.10) and the closed forms of section 3 (eq. 3.1-3.4), each closed form checked
against the general tracer.  Where a derivation disagrees with the paper, the test says so and the
derivation wins:

* focal distances: ``r1 = |x - (c, 0)| = c (cosh u - cos v)`` (the paper's ``c (cos v + cosh u)`` is ``r2``);
* eq. 3.1, orthogonal family: ``dv/du = -cot((alpha1 + alpha2)/2)`` (the paper prints ``+cot``);
* eq. 3.2: ``(sinh^2 u - sin^2 v) sin(d) + 2 sinh u sin v cos(d) = 0`` for pattern 1 at ``(c, 0)`` (the paper's
  first term has the opposite sign);
* the acute-angle rule (flip ``n2`` so that ``n1.n2 >= 0``) does not make two-circle bisectors ellipses: the
  labels use each pattern's own director sign.

Tolerances: closed form vs tracer 1e-7 or tighter (tracer run at rtol = 1e-11 there), identities along
traced curves 1e-8, boundary ends 1e-9.
"""
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe

import morphsim as ms
from morphsim.theory.compat import active_passive_angle, compatibility
from morphsim.theory.interface import allowed_families, axisymmetric_twinning_ode, cartesian_from_elliptic, concentric_twinning, continuous_condition, elliptic_coordinates, focal_distances, interface_net, log_spiral_continuous_circle, log_spiral_twinning, trace_interface

C = 0.5
MAT = ms.LCE(0.8)
CIRCLES = (ms.Circle((C, 0.0)), ms.Circle((-C, 0.0)))


def _r12(p, c=C):
    return np.linalg.norm(p - [c, 0], axis=1), np.linalg.norm(p + [c, 0], axis=1)


def _tangents(itf, s, h=1e-6):
    """Unit tangents of the traced curve from its dense output (central differences)."""
    t = (itf.at(s + h) - itf.at(s - h)) / (2 * h)
    return t / np.linalg.norm(t, axis=1)[:, None]


def _inner_s(itf, h=1e-6):
    s = itf.s
    return s[(s > s[0] + h) & (s < s[-1] - h)]


# ----------------------------------------------------------------------------------------------
# elliptic coordinates
# ----------------------------------------------------------------------------------------------
def test_elliptic_coordinates_round_trip_and_focal_distances():
    p = np.random.default_rng(3).uniform(-2, 2, size=(300, 2))
    u, v = elliptic_coordinates(p, C)
    assert np.all(u >= 0) and np.all(np.abs(v) <= math.pi)
    assert np.abs(cartesian_from_elliptic(u, v, C) - p).max() < 1e-12
    r1, r2 = focal_distances(u, v, C)
    d1, d2 = _r12(p)
    assert np.abs(r1 - d1).max() < 1e-12 and np.abs(r2 - d2).max() < 1e-12
    # the paper's "r1 = c (cos v + cosh u)" is the distance to (-c, 0), i.e. r2: it is printed swapped
    paper_r1 = C * (np.cos(v) + np.cosh(u))
    assert np.abs(paper_r1 - d2).max() < 1e-12 and np.abs(paper_r1 - d1).max() > 0.5


# ----------------------------------------------------------------------------------------------
# two circle patterns: ellipses and hyperbolae with foci at the centres
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("start", [(0.1, 0.1), (0.25, 0.45), (-0.9, 0.8)])
def test_circle_bisectors_are_ellipses_and_orthogonals_hyperbolae(start):
    """Also from (0.1, 0.1), inside the circle |x| = c where n1.n2 < 0: the labels do not depend on it."""
    dom = ms.Disc(2.0)
    e = trace_interface(*CIRCLES, MAT, start, "bisector", domain=dom)
    h = trace_interface(*CIRCLES, MAT, start, "orthogonal", domain=dom)
    r1, r2 = _r12(e.points)
    assert np.ptp(r1 + r2) < 1e-8 and np.ptp(r1 - r2) > 0.1
    r1, r2 = _r12(h.points)
    assert np.ptp(np.abs(r1 - r2)) < 1e-8 and np.ptp(r1 + r2) > 0.1
    assert e.closed and h.reason == h.start_reason == "boundary"


def test_acute_bisector_rule_would_label_the_hyperbola():
    """At (0.1, 0.1) the directors (own signs) have n1.n2 < 0; flipping n2 to make n1.n2 >= 0 before forming
    n1 + n2 gives the hyperbola's tangent there, so that rule cannot make all bisectors ellipses."""
    x = np.array([[0.1, 0.1]])
    n1, n2 = CIRCLES[0].director(x)[0], CIRCLES[1].director(x)[0]
    assert n1 @ n2 < 0
    acute = n1 - n2                                       # n1 + (-n2)
    grad_diff = (x[0] - [C, 0]) / np.linalg.norm(x[0] - [C, 0]) - (x[0] + [C, 0]) / np.linalg.norm(x[0] + [C, 0])
    assert abs(acute @ grad_diff) < 1e-12                 # tangent to r1 - r2 = const (a hyperbola)


def test_ellipse_closes_with_the_exact_perimeter():
    b = 0.6
    a = math.hypot(b, C)
    itf = trace_interface(*CIRCLES, MAT, (0.0, b), "bisector", domain=ms.Disc(3.0))
    assert itf.reason == itf.start_reason == "closed" and itf.closed
    assert np.array_equal(itf.points[0], itf.points[-1])
    assert abs(itf.length - 4 * a * ellipe(C ** 2 / a ** 2)) < 1e-8


# ----------------------------------------------------------------------------------------------
# rotationally symmetric patterns: eq. 3.1 and 3.2
# ----------------------------------------------------------------------------------------------
A1, DA1 = (lambda r: r ** 1.5), (lambda r: 1.5 * np.sqrt(r))       # fig. elliptic_coordinates (c)
A2, DA2 = (lambda r: -r ** 2), (lambda r: -2 * r)
AXI = (ms.Axisymmetric(A1, (C, 0.0), DA1), ms.Axisymmetric(A2, (-C, 0.0), DA2))


@pytest.mark.parametrize("family", ["bisector", "orthogonal"])
def test_axisymmetric_twinning_ode_matches_tracer(family):
    start, length = (0.1, 0.2), 1.5
    itf = trace_interface(*AXI, MAT, start, family, max_length=length, direction="forward", rtol=1e-11)
    s = np.linspace(0, length, 301)
    ode = axisymmetric_twinning_ode(A1, A2, C, start, family, length, s=s)
    assert itf.reason == "max_length" and len(ode) == len(s)
    assert np.abs(itf.at(s) - ode).max() < 1e-7


def test_eq_3_1_orthogonal_slope_is_minus_cot():
    """The traced orthogonal tangent, written in (u, v), has dv/du = -cot(beta), not the paper's +cot(beta)."""
    for x in [(0.1, 0.2), (-0.3, 0.7), (0.8, -0.4)]:
        itf = trace_interface(*AXI, MAT, x, "orthogonal", max_length=1e-3, rtol=1e-11)
        t = _tangents(itf, np.array([0.0]))[0]
        u, v = elliptic_coordinates([x], C)
        eu = np.array([math.sinh(u[0]) * math.cos(v[0]), math.cosh(u[0]) * math.sin(v[0])])
        eu /= np.linalg.norm(eu)
        ev = np.array([-eu[1], eu[0]])
        r1, r2 = focal_distances(u, v, C)
        beta = 0.5 * (A1(r1[0]) + A2(r2[0]))
        slope = (t @ ev) / (t @ eu)
        assert abs(slope + 1 / math.tan(beta)) < 1e-6 * (1 + abs(slope))
        assert abs(slope - 1 / math.tan(beta)) > 0.1


CA1, CDA1 = (lambda r: r ** 2), (lambda r: 2 * r)                   # fig. elliptic_coordinates (d)
CA2, CDA2 = (lambda r: -r), (lambda r: -np.ones_like(r))


def test_continuous_condition_zero_set_is_the_traced_continuous_line():
    P = (ms.Axisymmetric(CA1, (C, 0.0), CDA1), ms.Axisymmetric(CA2, (-C, 0.0), CDA2))
    y0 = brentq(lambda y: continuous_condition([[0.0, y]], CA1, CA2, C)[0], 0.0, 0.5, xtol=1e-15)
    itf = trace_interface(*P, MAT, (0.003, y0), "continuous", domain=ms.Disc(1.0))
    p = itf.points
    assert len(p) > 100 and itf.reason == itf.start_reason == "lost"      # it runs into both centres
    assert np.abs(continuous_condition(p, CA1, CA2, C)).max() < 1e-8
    assert np.abs(np.sin(P[0].angle(p) - P[1].angle(p))).max() < 1e-8      # n1 = +-n2 along it
    # the residual changes sign across the curve
    s = _inner_s(itf)[::20]
    t = _tangents(itf, s)
    normal = np.stack([-t[:, 1], t[:, 0]], axis=1)
    plus = continuous_condition(itf.at(s) + 1e-4 * normal, CA1, CA2, C)
    minus = continuous_condition(itf.at(s) - 1e-4 * normal, CA1, CA2, C)
    assert np.all(plus * minus < 0)
    # the paper's sign of the first term does not vanish on the curve
    u, v = elliptic_coordinates(p, C)
    r1, r2 = focal_distances(u, v, C)
    d = CA1(r1) - CA2(r2)
    paper = (np.sin(v) ** 2 - np.sinh(u) ** 2) * np.sin(d) + 2 * np.sin(v) * np.sinh(u) * np.cos(d)
    assert np.abs(paper).max() > 1e-2


# ----------------------------------------------------------------------------------------------
# log-spirals: eq. 3.3, 3.4 and the continuous circle
# ----------------------------------------------------------------------------------------------
def _on_closed_form(points, family, k, a1, a2, c):
    """Distance of each point to the closed-form curve: the point is on it iff it equals the closed form
    at its own u (bisector) / v (orthogonal) coordinate, up to (u, v) -> (-u, -v) and v + 2 pi k."""
    u, v = elliptic_coordinates(points, c)
    out = []
    for x, uu, vv in zip(points, u, v):
        if family == "bisector":
            q = [uu, -uu]
        else:
            ks = 2 * math.pi * np.arange(-2, 3)
            q = np.concatenate([vv + ks, -vv + ks])
        with np.errstate(over="ignore", invalid="ignore"):
            cand = log_spiral_twinning(a1, a2, c, k, family, q)
        out.append(np.nanmin(np.linalg.norm(cand - x, axis=1)))
    return np.array(out)


@pytest.mark.parametrize("family, k", [("bisector", 0.7), ("orthogonal", 0.3)])
def test_log_spiral_closed_forms_match_tracer(family, k):
    a1, a2, c = 5 * math.pi / 12, math.pi / 2, 0.4                     # fig. spirals (a)-(b)
    start = log_spiral_twinning(a1, a2, c, k, family, [0.2])[0]
    itf = trace_interface(ms.LogSpiral(a1, (c, 0)), ms.Circle((-c, 0)), MAT, start, family, domain=ms.Disc(1.0),
                          rtol=1e-11)
    assert len(itf.points) > 100 and itf.reason == itf.start_reason == "boundary"
    assert _on_closed_form(itf.points, family, k, a1, a2, c).max() < 1e-7


def test_log_spiral_closed_form_degenerates_to_coordinate_lines_for_circles():
    q = np.linspace(-3, 3, 50)
    r1, r2 = _r12(log_spiral_twinning(math.pi / 2, math.pi / 2, C, 0.4, "bisector", q))
    assert np.abs(r1 + r2 - 2 * C * math.cosh(0.4)).max() < 1e-12
    r1, r2 = _r12(log_spiral_twinning(math.pi / 2, math.pi / 2, C, 1.0, "orthogonal", q))
    assert np.abs(np.abs(r2 - r1) - 2 * C * abs(math.cos(1.0))).max() < 1e-12


def test_log_spiral_continuous_circle_matches_tracer():
    a1, a2 = 1.173, -1.249                                              # fig. spirals (e)
    P = (ms.LogSpiral(a1, (C, 0)), ms.LogSpiral(a2, (-C, 0)))
    centre, radius = log_spiral_continuous_circle(a1, a2, C)
    assert abs(radius - C / abs(math.sin(a1 - a2))) < 1e-15
    start = centre + [0.0, -radius]                                     # on the circle, inside the disc
    itf = trace_interface(*P, MAT, start + [0.004, 0.0], "continuous", domain=ms.Disc(1.0))
    p = itf.points
    assert itf.reason == itf.start_reason == "lost" and np.ptp(p[:, 0]) > 0.9
    assert np.abs(np.linalg.norm(p - centre, axis=1) - radius).max() < 1e-8
    assert np.abs(np.sin(P[0].angle(p) - P[1].angle(p))).max() < 1e-8
    assert np.abs(continuous_condition(p, a1, a2, C)).max() < 1e-8
    mirrored = centre * [1, -1]                                         # the other sign of the centre is wrong
    assert np.abs(np.linalg.norm(p - mirrored, axis=1) - radius).max() > 0.1
    # identical spirals: the x axis
    assert log_spiral_continuous_circle(a1, a1, C) == (None, math.inf)
    line = trace_interface(P[0], ms.LogSpiral(a1, (-C, 0)), MAT, (0.1, 0.002), "continuous", domain=ms.Disc(1.0))
    assert np.abs(line.points[:, 1]).max() < 1e-12


@pytest.mark.parametrize("family", ["bisector", "orthogonal"])
def test_concentric_spirals_give_log_spiral_interfaces(family):
    a1, a2, start = 1.0, math.pi / 2, (0.5, 0.1)                         # fig. spirals (c)-(d)
    itf = trace_interface(ms.LogSpiral(a1), ms.Circle(), MAT, start, family, domain=ms.Disc(1.0), rtol=1e-11)
    assert {itf.reason, itf.start_reason} == {"lost", "boundary"}        # into the centre, out to the rim
    end = itf.points[0] if itf.start_reason == "lost" else itf.points[-1]
    assert abs(np.linalg.norm(end) - 1e-6) < 1e-9
    p = itf.points[np.linalg.norm(itf.points, axis=1) > 0.05]
    th = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    i0 = np.argmin(np.linalg.norm(p - start, axis=1))
    th += 2 * math.pi * round((math.atan2(start[1], start[0]) - th[i0]) / (2 * math.pi))
    assert np.abs(concentric_twinning(a1, a2, start, family, th) - p).max() < 1e-8


# ----------------------------------------------------------------------------------------------
# other pairs: active/passive, gels, general metrics
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("family, expect", [("plus", 1), ("minus", -1)])
def test_active_passive_interface_keeps_the_critical_angle(family, expect):
    P = ms.LogSpiral(1.0, (0.1, 0.0))
    theta_c = active_passive_angle(MAT.lambda_par, MAT.lambda_perp)
    cases = [((P, ms.Passive()), MAT), ((ms.Passive(), P), MAT), ((P, ms.Uniform()), (MAT, ms.PassiveMaterial()))]
    for pair, mat in cases:
        itf = trace_interface(*pair, mat, (0.3, 0.2), family, domain=ms.Rectangle(2.0, 1.5), rtol=1e-11)
        s = _inner_s(itf)
        s = s[np.linalg.norm(itf.at(s) - [0.1, 0.0], axis=1) > 0.05]
        t, n = _tangents(itf, s), P.director(itf.at(s))
        ang = np.mod(np.arctan2(t[:, 1], t[:, 0]) - np.arctan2(n[:, 1], n[:, 0]), math.pi)
        want = theta_c if expect > 0 else math.pi - theta_c
        assert len(s) > 100 and np.abs(ang - want).max() < 1e-7
        a = ms.metric(P, MAT, itf.at(s))
        assert np.abs(np.einsum("ni,nij,nj->n", t, a, t) - 1).max() < 1e-7   # unchanged length (eq. 2.10)


def test_gel_continuous_lines_have_equal_stretch():
    g1 = ms.Gel(lambda p: 1 + 0.2 * p[:, 0] + 0.3 * p[:, 1] ** 2)
    g2 = ms.Gel(lambda p: 1 + 0.1 * p[:, 1])
    dom = ms.Disc(1.0)
    itf = trace_interface(ms.Uniform(), ms.Uniform(), (g1, g2), (0.04, 0.22), "continuous", domain=dom)
    assert itf.reason == itf.start_reason == "boundary"
    assert np.abs(g1.stretch(itf.points) - g2.stretch(itf.points)).max() < 1e-8
    assert np.abs(dom.level(itf.points[[0, -1]])).max() < 1e-9
    gp = trace_interface(ms.Uniform(), ms.Passive(), (g1, ms.PassiveMaterial()), (-0.13, -0.3), "continuous",
                         domain=dom)
    assert np.abs(g1.stretch(gp.points) - 1).max() < 1e-8 and gp.length > 1.5
    assert np.abs(gp.points[:, 0] + 1.5 * gp.points[:, 1] ** 2).max() < 1e-8          # x = -1.5 y^2


def test_general_pair_is_lost_where_the_two_directions_merge():
    """Case 2 (partially overlapping stretch ranges): a uniform director against circles; compatibility is
    lost where the angle between the lambda_par axes falls to the critical angle of eq. 2.5."""
    m1, m2 = ms.LCE(0.8, 1.2), ms.LCE(0.7, 1.1)
    P = (ms.Uniform(0.0), ms.Circle())
    assert allowed_families(*P, (m1, m2)) == ("first", "second")
    traced = {f: trace_interface(*P, (m1, m2), (0.5, 0.0), f, domain=ms.Disc(1.0)) for f in ("first", "second")}
    for itf in traced.values():
        assert itf.start_reason == "lost" and itf.reason == "boundary"
        s = _inner_s(itf)
        t, x = _tangents(itf, s), itf.at(s)
        d = ms.metric(P[0], m1, x) - ms.metric(P[1], m2, x)
        assert np.abs(np.einsum("ni,nij,nj->n", t, d, t)).max() < 1e-7          # eq. 2.3 along the curve
        end = itf.points[0]
        comp = compatibility(ms.metric(P[0], m1, end[None])[0], ms.metric(P[1], m2, end[None])[0])
        assert abs(comp.xi - comp.critical_xi) < 1e-6
    assert np.abs(traced["first"].points * [1, -1] - traced["second"].points).max() < 1e-7   # mirror images


# ----------------------------------------------------------------------------------------------
# stop reasons, sampling, orientation
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("domain", [ms.Disc(1.0), ms.Rectangle(2.0, 1.2), ms.Ellipse(1.2, 0.8),
                                    ms.Polygon(((-1, -1), (1.1, -0.9), (0.2, 1.0)))])
def test_boundary_ends_lie_on_the_boundary(domain):
    itf = trace_interface(*CIRCLES, MAT, (0.2, 0.1), "orthogonal", domain=domain)
    assert itf.reason == itf.start_reason == "boundary"
    assert np.abs(domain.level(itf.points[[0, -1]])).max() < 1e-9
    assert np.all(domain.level(itf.points) > -1e-9)


def test_max_length_and_directions():
    both = trace_interface(*CIRCLES, MAT, (0.2, 0.3), "orthogonal", max_length=2.5)
    assert both.reason == both.start_reason == "max_length" and abs(both.length - 5.0) < 1e-12
    fwd = trace_interface(*CIRCLES, MAT, (0.2, 0.3), "orthogonal", max_length=2.5, direction="forward")
    assert fwd.start_reason is None and fwd.start_index == 0 and abs(fwd.length - 2.5) < 1e-12
    assert np.abs(fwd.points - both.points[both.start_index:]).max() < 1e-12
    t0 = fwd.points[1] - fwd.points[0]
    assert t0[0] > 0                                                           # default heading: +x
    back = trace_interface(*CIRCLES, MAT, (0.2, 0.3), "orthogonal", max_length=2.5, heading=(-1, 0),
                           direction="forward")
    assert np.abs(back.points[::-1] - both.points[:both.start_index + 1]).max() < 1e-12
    assert trace_interface(*CIRCLES, MAT, (0.2, 0.3), "bisector", max_length=1.0, domain=None).length == 2.0


def test_lost_at_pattern_centres():
    """The continuous line of two circle patterns is the x axis; between the centres it ends at both."""
    itf = trace_interface(*CIRCLES, MAT, (0.1, 0.001), "continuous", domain=ms.Disc(1.0))
    assert itf.reason == itf.start_reason == "lost"
    assert abs(np.linalg.norm(itf.points[0] - [-C, 0]) - 1e-6) < 1e-9
    assert abs(np.linalg.norm(itf.points[-1] - [C, 0]) - 1e-6) < 1e-9
    assert np.abs(itf.points[:, 1]).max() < 1e-12


def test_points_are_ordered_and_dense():
    itf = trace_interface(*AXI, MAT, (0.1, 0.2), "bisector", domain=ms.Disc(1.0))
    gaps = np.linalg.norm(np.diff(itf.points, axis=0), axis=1)
    assert gaps.max() <= 0.005 * (1 + 1e-9) and gaps.min() > 0
    assert np.all(np.diff(itf.s) > 0) and itf.s[itf.start_index] == 0.0
    assert np.array_equal(itf.start, [0.1, 0.2])
    assert abs(itf.length - (itf.s[-1] - itf.s[0])) < 1e-15
    assert np.abs(itf.at(itf.s) - itf.points).max() < 1e-12
    assert abs(np.sum(gaps) - itf.length) < 1e-4                              # chords vs arc length


# ----------------------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("args, kwargs, match", [
    ((*CIRCLES, MAT, (0.2, 0.1), "diagonal"), {},
     r"family = 'diagonal': not available for LCE/LCE with equal stretches; allowed: bisector, orthogonal, continuous"),
    ((CIRCLES[0], ms.Passive(), MAT, (0.2, 0.1), "bisector"), {}, r"family = 'bisector'.*allowed: plus, minus"),
    ((*CIRCLES, (ms.Gel(1.1), ms.Gel(1.2)), (0.2, 0.1), "plus"), {}, r"family = 'plus'.*allowed: continuous$"),
    ((*CIRCLES, MAT, (2.0, 0.0), "bisector"), {"domain": ms.Disc(1.0)}, r"start = \[2.0, 0.0\]: outside the domain"),
    ((*CIRCLES, MAT, (0.5, 0.0), "bisector"), {}, r"start = \[0.5, 0.0\]: at the pattern centre"),
    ((ms.Uniform(0.0), ms.Circle(), (ms.LCE(0.8, 1.2), ms.LCE(0.7, 1.1)), (0.0, 0.5), "first"), {},
     r"start = \[0.0, 0.5\]: no pair of compatible directions there \(case 2"),
    ((ms.Uniform(0.0), ms.Circle(), (ms.LCE(0.9, 1.1), ms.LCE(0.5, 0.6)), (0.5, 0.0), "first"), {},
     r"no pair of compatible directions there \(case 3"),
    ((CIRCLES[0], ms.Passive(), ms.LCE(0.8, 0.9), (0.2, 0.1), "plus"), {}, r"no compatible direction with passive"),
    ((*CIRCLES, MAT, (0.2, 0.1), "continuous"), {}, r"start = \[0.2, 0.1\]: not on .*continuous-metric line"),
    ((*CIRCLES, MAT, (0.2, 0.1), "bisector"), {"max_length": 0}, r"max_length = 0: must be a finite number > 0"),
    ((*CIRCLES, MAT, (0.2, 0.1), "bisector"), {"max_length": -1.0}, r"max_length = -1.0: must be"),
    ((*CIRCLES, MAT, (0.2, 0.1), "bisector"), {"direction": "up"}, r"direction = 'up': allowed: both, forward"),
    ((*CIRCLES, MAT, (0.2, 0.1, 3.0), "bisector"), {}, r"start: expected an \(N, 2\) array"),
    ((*CIRCLES, ms.PassiveMaterial(), (0.2, 0.1), "bisector"), {}, r"both sides are passive"),
    ((*CIRCLES, "LCE", (0.2, 0.1), "bisector"), {}, r"material \(side 1\) = 'LCE': expected morphsim.LCE"),
])
def test_bad_input_messages(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        trace_interface(*args, **kwargs)


def test_closed_form_bad_input():
    with pytest.raises(ValueError, match=r"family = 'ellipse': allowed: bisector, orthogonal"):
        log_spiral_twinning(1.0, 1.0, C, 0.0, "ellipse", [0.0])
    with pytest.raises(ValueError, match=r"c = -1: must be a finite number > 0"):
        elliptic_coordinates([[0.0, 0.0]], -1)
    with pytest.raises(ValueError, match=r"alpha1 = 'a': expected a constant angle"):
        log_spiral_continuous_circle("a", 1.0, C)


# ----------------------------------------------------------------------------------------------
# net, plotting and the CLI (smoke tests, Agg canvas)
# ----------------------------------------------------------------------------------------------
def test_net_and_plots():
    from matplotlib.figure import Figure

    from morphsim.viz.reference import draw_interface_net, draw_reference

    dom = ms.Disc(1.0)
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    net = draw_interface_net(ax2, *CIRCLES, MAT, dom, n=3)
    assert set(net) == {"bisector", "orthogonal"} and all(net.values())
    for e in net["bisector"]:
        r1, r2 = _r12(e.points)
        assert np.ptp(r1 + r2) < 1e-5                                          # net at rtol 1e-7
    itf = trace_interface(*CIRCLES, MAT, (0.0, 0.0), "orthogonal", domain=dom)
    draw_reference(ax1, {"A": CIRCLES[0], "B": CIRCLES[1]}, dom, interfaces=[itf],
                   regions=lambda p: np.where(p[:, 0] > 0, "A", "B"), net=net, density=10)
    assert len(ax1.collections) >= 4
    fig.savefig(__import__("io").BytesIO(), format="png")
    with pytest.raises(ValueError, match=r"n = 0: expected an integer >= 1"):
        interface_net(*CIRCLES, MAT, dom, n=0)


def test_import_morphsim_does_not_import_matplotlib():
    code = ("import sys, morphsim, morphsim.theory.interface, morphsim.viz.reference; morphsim.trace_interface; "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=__import__("os").path.dirname(
        __import__("os").path.dirname(__file__)))


def test_draw_domain_cli(tmp_path):
    import os

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = tmp_path / "c.png"
    r = subprocess.run([sys.executable, "tools/draw_domain.py", "--preset", "circles", "--out", str(out),
                        "--net", "3", "--density", "8", "--dpi", "40"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 1000 and "closed" in r.stdout
    r = subprocess.run([sys.executable, "tools/draw_domain.py", "--preset", "hexagon", "--out", str(out)],
                       cwd=root, capture_output=True, text=True)
    assert r.returncode == 2 and "invalid choice: 'hexagon'" in r.stderr
