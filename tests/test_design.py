"""Inverse design (issue 13): the forward and inverse maps of surfaces of revolution checked from first
principles (pull-back of the predicted surface against the programmed metric by finite differences,
closed forms derived independently, the exact cones), the error messages, the crease design, and
simulations of designed sheets against their targets."""
import math
import tempfile

import numpy as np
import pytest

from morphsim.theory import revolution as rv
from morphsim.theory.cones import cone, cone_factors
from morphsim.base.errors import DesignError
from morphsim.theory.targets import parse_target, revolution
from morphsim.theory.patterns import LCE, Axisymmetric, Gel, LogSpiral, metric

MAT = LCE(0.85)                       # lambda_perp = 0.85 ** -0.5 = 1.0847


def pulled_back(mapping, points, h=1e-5):
    """``J^T J`` of ``mapping`` (N, 2) -> (N, 3) by central differences (error O(h^2) ~ 1e-10 here)."""
    jx = (mapping(points + [h, 0.0]) - mapping(points - [h, 0.0])) / (2 * h)
    jy = (mapping(points + [0.0, h]) - mapping(points - [0.0, h])) / (2 * h)
    J = np.stack([jx, jy], -1)
    return np.einsum("nki,nkj->nij", J, J)


def disc_points(radius, n=300, seed=0, center=(0.0, 0.0)):
    rng = np.random.default_rng(seed)
    r = radius * np.sqrt(rng.uniform(0.0025, 1.0, n))
    t = rng.uniform(-math.pi, math.pi, n)
    return np.stack([center[0] + r * np.cos(t), center[1] + r * np.sin(t)], -1)


# ----------------------------------------------------------------------------------------------
# the forward map
# ----------------------------------------------------------------------------------------------
def test_polar_components_of_the_metric():
    """The hint's A, B, C (orthonormal polar frame) against morphsim.metric, and det a = (l_par l_perp)^2."""
    pat = Axisymmetric(lambda r: 1.1 + 0.3 * r - 0.2 * r ** 2, (0.2, -0.1))
    p = disc_points(1.0, center=(0.2, -0.1))
    a = metric(pat, MAT, p)
    d = p - [0.2, -0.1]
    r = np.hypot(*d.T)
    er = d / r[:, None]
    et = np.stack([-er[:, 1], er[:, 0]], -1)
    A, B, C = rv._abc(pat.alpha(r), MAT.lambda_par, MAT.lambda_perp)
    assert np.allclose(np.einsum("ni,nij,nj->n", er, a, er), A, atol=1e-14, rtol=0)
    assert np.allclose(np.einsum("ni,nij,nj->n", er, a, et), B, atol=1e-14, rtol=0)
    assert np.allclose(np.einsum("ni,nij,nj->n", et, a, et), C, atol=1e-14, rtol=0)
    assert np.allclose(A * C - B * B, (MAT.lambda_par * MAT.lambda_perp) ** 2, atol=1e-14, rtol=0)


@pytest.mark.parametrize("alpha_of_r, dalpha", [
    (lambda r: 1.2 + 0.25 * r ** 2, lambda r: 0.5 * r),            # B(0) != 0: a log-spiral twist at the centre
    (lambda r: math.pi / 2 - 0.4 * r ** 2, lambda r: -0.8 * r),    # circles at the centre, no twist there
    (lambda r: -1.3 + 0.2 * np.sin(3 * r), lambda r: 0.6 * np.cos(3 * r)),
])
def test_forward_map_pulls_back_to_the_programmed_metric(alpha_of_r, dalpha):
    """f = r sqrt(C), rho' = l_par l_perp / sqrt(C), twist' = B / (C r), z' = -sqrt(1 - f_rho^2) rho': the
    surface's metric, by finite differences, is the programmed one (measured 1e-9, the FD error)."""
    pat = Axisymmetric(alpha_of_r, (0.1, 0.2), dalpha)
    s = rv.forward_lce(pat, MAT, 0.9)
    p = disc_points(0.85, center=(0.1, 0.2))
    err = np.abs(pulled_back(s.map, p) - metric(pat, MAT, p)).max()
    assert err < 1e-8, err
    # the finite-difference derivative of alpha (no dalpha_dr given) gives the same surface
    s2 = rv.forward_lce(Axisymmetric(alpha_of_r, (0.1, 0.2)), MAT, 0.9)
    r = np.linspace(0.0, 0.9, 50)
    assert np.abs(s2.z(r) - s.z(r)).max() < 1e-6


@pytest.mark.parametrize("alpha", [0.3, 1.2, -1.0, math.pi / 2, 1.45])
@pytest.mark.parametrize("lp", [0.85, 1.2])
def test_constant_alpha_gives_the_exact_cone(alpha, lp):
    mat = LCE(lp)
    pat = LogSpiral(alpha, (0.3, 0.0))
    c = cone(pat, mat)
    if c.kind == "anticone":
        with pytest.raises(rv.ProfileError, match="df/drho"):
            rv.forward_lce(pat, mat, 1.0)
        return
    s = rv.forward_lce(pat, mat, 1.0)
    p = disc_points(1.0, center=(0.3, 0.0))
    assert np.abs(s.map(p) - c.map(p)).max() < 1e-10          # the same twist origin r0 = 1: no alignment (1e-15)


def test_excess_length_has_no_surface_of_revolution():
    with pytest.raises(rv.ProfileError, match=r"\|df/drho\| = 1.07.* > 1 at reference radius r = 0"):
        rv.forward_lce(LogSpiral(0.7), MAT, 1.0)


# ----------------------------------------------------------------------------------------------
# the inverse map
# ----------------------------------------------------------------------------------------------
TARGETS = [{"sphere": {"radius": 1.5}}, {"paraboloid": {"curvature": 1.0}},
           {"gaussian": {"height": 0.3, "width": 0.4}}, {"cone": {"half_angle": 1.2}},
           {"sphere": {"radius": 0.7}, "handedness": -1}]


def _target_rho_f(d, r):
    """The target's own (rho, f) at the parameter the design assigns to radius r."""
    t = d.t_of_r(r)
    return d.rho_of_t(t), d.profile.f(t)


@pytest.mark.parametrize("target", TARGETS)
def test_inverse_composed_with_forward_returns_the_target(target):
    """Forward map of the designed pattern: f(rho) and z(rho) of the target, to 1e-6 (measured 7e-14 to 5e-10)
    over 0.98 of the reachable radius (alpha has a square-root end where f/r meets a stretch)."""
    d = revolution(target, MAT)
    R = 0.98 * min(d.reachable_radius, 2.0)
    s = d.predicted(R)
    r = np.linspace(0.0, R, 400)
    rho_t, f_t = _target_rho_f(d, r)
    assert np.abs(s.rho(r) - rho_t).max() < 1e-6
    assert np.abs(s.f(r) - f_t).max() < 1e-6
    assert np.abs(s.z(r) - d.profile.z(d.t_of_r(r))).max() < 1e-6


@pytest.mark.parametrize("target", TARGETS)
def test_designed_metric_is_the_target_surfaces_metric(target):
    """First principles for the inverse: the target surface placed at the reference points (its own f, z
    at the design's t(r), with the designed pattern's twist) pulls back to the designed programmed metric
    (measured 1.2e-9 to 2.4e-8: the finite differences' error h^2 |y'''| / 6, largest for the small sphere
    near the centre, where the twist's log r is steep; a wrong formula errs by more than 1e-3)."""
    d = revolution(target, MAT, center=(-0.2, 0.1))
    R = 0.95 * min(d.reachable_radius, 2.0)
    p = disc_points(R, center=(-0.2, 0.1))
    err = np.abs(pulled_back(d.target_map, p) - metric(d.pattern, MAT, p)).max()
    assert err < 1e-7, err


def test_sphere_closed_form():
    """Derived by hand: f = R sin(rho/R), int f = R^2 (1 - cos(rho/R)), so r = 2R sin(rho/2R) / sqrt(m),
    f / r = sqrt(m) cos(rho / 2R) = sqrt(m (1 - m r^2 / 4R^2)) (m = l_par l_perp); reachable until
    f / r = min stretch = l_par.  Checks the design's alpha(r) (measured 4e-13) and reachable radius."""
    R = 1.5
    lp, lq = MAT.lambda_par, MAT.lambda_perp
    m = lp * lq
    d = revolution({"sphere": {"radius": R}}, MAT)
    r_reach = 2 * R * math.sin(math.acos(lp / math.sqrt(m))) / math.sqrt(m)
    assert d.reachable_radius == pytest.approx(r_reach, rel=1e-9)
    r = np.linspace(0.0, 0.99 * r_reach, 300)
    C = m * (1 - m * r ** 2 / (4 * R ** 2))
    alpha = np.arcsin(np.sqrt((C - lq ** 2) / (lp ** 2 - lq ** 2)))
    assert np.abs(d.pattern.alpha(r) - alpha).max() < 1e-9
    assert d.pattern.alpha(np.array([r_reach]))[0] == pytest.approx(math.pi / 2, abs=1e-6)   # circles at the edge
    assert "lambda_par = 0.85" in d.limit


def test_paraboloid_closed_form():
    """Derived by hand: f = s, drho = sqrt(1 + k^2 s^2) ds, int f drho = ((1 + k^2 s^2)^{3/2} - 1) / (3 k^2),
    so s(r)^2 = ((1 + 1.5 m k^2 r^2)^{2/3} - 1) / k^2 and C = s^2 / r^2."""
    k = 1.0
    lp, lq = MAT.lambda_par, MAT.lambda_perp
    m = lp * lq
    d = revolution({"paraboloid": {"curvature": k}}, MAT)
    r = np.linspace(1e-3, 0.99 * d.reachable_radius, 300)
    C = ((1 + 1.5 * m * k * k * r * r) ** (2 / 3) - 1) / (k * k * r * r)
    alpha = np.arcsin(np.sqrt((C - lq ** 2) / (lp ** 2 - lq ** 2)))
    assert np.abs(d.pattern.alpha(r) - alpha).max() < 1e-9
    # reachable where C = l_par^2
    g = lambda x: ((1 + 1.5 * m * k * k * x * x) ** (2 / 3) - 1) / (k * k * x * x) - lp * lp
    from scipy.optimize import brentq
    assert d.reachable_radius == pytest.approx(brentq(g, 0.1, 5.0, xtol=1e-14), rel=1e-9)


def test_cone_target_returns_the_constant_alpha():
    """A cone of the half-angle of a log spiral alpha0 (sin phi = rho^2 / (l_par l_perp), cones.py) designs
    back to alpha0 everywhere, reachable at every radius."""
    alpha0 = 1.2
    phi = math.asin(cone_factors(alpha0, MAT)[2])
    d = revolution({"cone": {"half_angle": phi}}, MAT)
    r = np.linspace(0.0, 5.0, 200)
    assert np.abs(d.pattern.alpha(r) - alpha0).max() < 1e-9
    assert d.reachable_radius > 100


def test_points_profile_matches_the_named_one():
    """A sphere given as 200 samples (rho, f) designs the same alpha as the named sphere to the cubic
    spline's interpolation error (h^4 f'''' ~ 1e-9 here)."""
    R = 1.5
    rho = np.linspace(0.0, 1.6, 200)
    d1 = revolution(np.stack([rho, R * np.sin(rho / R)], -1), MAT)
    d2 = revolution({"sphere": {"radius": R}}, MAT)
    r = np.linspace(0.0, 0.95 * d2.reachable_radius, 100)
    assert abs(d1.reachable_radius - d2.reachable_radius) < 1e-6
    assert np.abs(d1.pattern.alpha(r) - d2.pattern.alpha(r)).max() < 1e-6


def test_points_profile_steeper_than_its_arc_length_is_refused():
    rho = np.linspace(0.0, 1.0, 20)
    with pytest.raises(DesignError, match=r"\|df/drho\| = 1\.[0-9]+ > 1 at rho = .*no surface of revolution"):
        revolution(np.stack([rho, 1.3 * rho], -1), MAT)


def test_unreachable_target_names_the_reachable_radius():
    with pytest.raises(DesignError, match=r"profile: a sphere of radius 1.5 with lambda_par 0.85, lambda_perp 1.085 "
                                          r"is reachable out to reference radius 1.453, where .*; radius = 1.6 exceeds it"):
        revolution({"sphere": {"radius": 1.5}}, MAT, radius=1.6)
    revolution({"sphere": {"radius": 1.5}}, MAT, radius=1.45)


@pytest.mark.parametrize("target, match", [
    ({"sphere": {"radius": -1}}, r"profile.sphere.radius = -1.0: must be > 0"),
    ({"sphere": {"r": 1}}, r"profile.sphere.r: unknown key; allowed keys: radius"),
    ({"gaussian": {"height": 0.2}}, r"profile.gaussian.width: missing"),
    ({"torus": {}}, r"expected exactly one of sphere, paraboloid, gaussian, cone, catenoid, points"),
    ({"sphere": {"radius": 1}, "handedness": 2}, r"profile.handedness = 2: allowed: 1 or -1"),
    ({"cone": {"half_angle": 2.0}}, r"half_angle = 2.0: must be in \(0, pi/2\]"),
    ("sphere", r"expected a mapping"),
])
def test_bad_targets_name_the_key(target, match):
    with pytest.raises(DesignError, match=match):
        parse_target(target)


def test_isotropic_lce_is_refused():
    with pytest.raises(DesignError, match="isotropic stretch: its metric is flat"):
        revolution({"sphere": {"radius": 1.0}}, LCE(1.1, 1.1))


def test_catenoid_on_an_annulus():
    """No pole: r^2 = r_in^2 + (2/m) int f; the pull-back of the target on the annulus is the metric."""
    d = revolution({"catenoid": {"neck": 0.5}}, MAT)
    assert d.inner_radius == pytest.approx(0.5 / math.sqrt(MAT.lambda_par * MAT.lambda_perp))
    p = disc_points(0.98 * d.reachable_radius, 400)
    p = p[np.hypot(*p.T) > d.inner_radius * 1.01]
    err = np.abs(pulled_back(d.target_map, p) - metric(d.pattern, MAT, p)).max()
    assert err < 1e-8, err


# ----------------------------------------------------------------------------------------------
# gels
# ----------------------------------------------------------------------------------------------
def test_gel_sphere_is_the_stereographic_projection():
    """lam = lam0 / (1 + (lam0 r / 2R)^2) (derived: r = 2R tan(rho/2R) / lam0); reachable radius for
    lam_range [0.8, 1.2] with lam0 = 1: lam = 0.8 at r = 2R sqrt(0.25) = R."""
    R = 1.5
    for lam0 in (1.0, 1.3):
        d = revolution({"sphere": {"radius": R}}, Gel(lam0))
        r = np.linspace(0.0, 4.0, 300)
        assert np.abs(d.lam(r) - lam0 / (1 + (lam0 * r / (2 * R)) ** 2)).max() < 1e-9
    d = revolution({"sphere": {"radius": R}}, Gel(1.0), lam_range=(0.8, 1.2))
    assert d.reachable_radius == pytest.approx(R, rel=1e-9)
    assert "lower bound 0.8" in d.limit


@pytest.mark.parametrize("target", [{"sphere": {"radius": 1.0}}, {"paraboloid": {"curvature": 1.5}},
                                    {"gaussian": {"height": -0.2, "width": 0.5}}])
def test_gel_design_pulls_back_to_lam_squared(target):
    d = revolution(target, Gel(1.0))
    R = min(d.reachable_radius, 1.2)
    p = disc_points(R)
    err = np.abs(pulled_back(d.target_map, p) - metric(None, d.gel, p)).max()
    assert err < 1e-8, err
    s = d.predicted(R)                               # forward map of the gel: its own check
    assert np.abs(pulled_back(s.map, p) - metric(None, d.gel, p)).max() < 1e-8
    r = np.linspace(0.0, R, 200)
    rho_t = d.profile.f(d.t_of_r(r))
    assert np.abs(s.f(r) - rho_t).max() < 1e-6


def test_gel_cannot_make_a_cone_tip():
    with pytest.raises(DesignError, match="no smooth pole"):
        revolution({"cone": {"half_angle": 1.0}}, Gel(1.0))


# ----------------------------------------------------------------------------------------------
# kind: designed in a scene, and simulations against the target
# ----------------------------------------------------------------------------------------------
def _designed_scene(target, disc=0.8, lambda_par=0.85, edge=0.02):
    return {"name": "designed_test", "material": {"lambda_par": lambda_par, "thickness": 0.005},
            "domain": {"disc": {"radius": disc}}, "mesh": {"edge": edge},
            "patterns": {"A": {"kind": "designed", "target": target}}, "output": {"record": False, "vtu": False}}


def test_designed_scene_errors_name_the_key():
    from morphsim import SceneError, load_scene

    sc = load_scene(_designed_scene({"sphere": {"radius": 1.5}}))
    assert sc.patterns["A"].target == {"sphere": {"radius": 1.5}}
    with pytest.raises(SceneError, match=r"patterns.A.target.sphere.radius = -1.0: must be > 0"):
        sc.with_overrides({"patterns.A.target.sphere.radius": -1})
    with pytest.raises(SceneError, match=r"patterns.A.target: a sphere of radius 1.5 with lambda_par 0.85, lambda_perp "
                                         r"1.085 is reachable out to reference radius 1.453, where the parallel stretch "
                                         r"f/r reaches lambda_par = 0.85.*domain.disc.radius = 1.6 reaches 1.6 from the "
                                         r"pattern centre.*shrink the domain to within 1.453"):
        sc.with_overrides({"domain.disc.radius": 1.6})
    with pytest.raises(SceneError, match=r"patterns.A.target: missing \(required for kind 'designed'\)"):
        load_scene(dict(_designed_scene(None), patterns={"A": {"kind": "designed"}}))
    with pytest.raises(SceneError, match=r"patterns.A.alpha: not used by kind 'designed' \(it takes target\)"):
        sc.with_overrides({"patterns.A.alpha": 1.0})
    # an off-centre pattern: the farthest point of the disc counts
    with pytest.raises(SceneError, match=r"reaches 1.5 from the pattern centre \[0.7, 0.0\]"):
        sc.with_overrides({"patterns.A.center": [0.7, 0.0]})


def _simulated(target, sphere_radius=None):
    from morphsim import load_scene, run_scene
    from morphsim.scene.designed import scene_design
    from morphsim.validation.targets import surface_distance

    sc = load_scene(_designed_scene(target))
    with tempfile.TemporaryDirectory() as tmp:
        res = run_scene(sc, out_dir=tmp, record=False)
    assert res.summary["converged"]
    d = scene_design(sc.patterns["A"])
    return d, surface_distance(d, res.assembly.model.X, res.x, sphere_radius=sphere_radius)


@pytest.mark.slow
def test_designed_sphere_cap_simulated_lies_on_the_sphere():
    """R = 1.5, lambda_par 0.85, disc 0.8 (reachable 1.453), edge 0.02, h 0.005: every vertex (the tip
    included) within 0.005 R of the sphere after rigid alignment (measured 3.6e-3 = 0.0024 R; 1.7e-3
    outside the tip's blunted zone), point-to-point rms 3.4e-4 (0.0002 R)."""
    R = 1.5
    d, sd = _simulated({"sphere": {"radius": R}}, sphere_radius=R)
    assert d.reachable_radius > 0.8
    assert sd.normal_max < 0.005 * R, sd
    assert sd.rms < 1e-3 * R, sd


@pytest.mark.slow
def test_designed_paraboloid_simulated_lies_on_the_paraboloid():
    """Apex curvature 1 (radius of curvature 1), disc 0.8 (reachable 1.342): distance to the paraboloid
    (tangent plane of the nearest of 288k target points) within 0.005 (measured 3.4e-3 max, rms 2.6e-4)."""
    d, sd = _simulated({"paraboloid": {"curvature": 1.0}})
    assert sd.normal_max < 0.005, sd
    assert sd.rms < 1e-3, sd


def test_designed_gel_swelling_in_a_scene(tmp_path):
    """A gel whose swelling is designed in the scene file (material.swelling: {target: ...}): the simulated
    sheet at edge 0.04 lies on the paraboloid (measured at the shipped edge 0.02, h 0.01: max 1.5e-3,
    designed_gel_paraboloid.yaml; at edge 0.04: max 2.5e-3, rms 5.0e-4), and its bad keys and an
    unreachable range name the key."""
    from morphsim import SceneError, load_scene, run_scene
    from morphsim.scene.designed import pattern_design
    from morphsim.validation.targets import surface_distance

    sc = load_scene("scenes/designed_gel_paraboloid.yaml").with_overrides({"mesh.edge": 0.04})
    d = pattern_design(sc.patterns["cap"])
    assert d.lam(0.0) == pytest.approx(1.0) and float(d.lam(1.0)) < 1.0      # shrinks outward
    res = run_scene(sc, out_dir=str(tmp_path), record=False)
    assert res.summary["converged"], res.summary["message"]
    sd = surface_distance(d, res.assembly.model.X, res.x)
    assert sd.normal_max < 0.005, sd
    with pytest.raises(SceneError, match=r"material\.swelling\.shape: unknown key; allowed keys: target, at_center, range"):
        sc.with_overrides({"material.swelling.shape": 1})
    with pytest.raises(SceneError, match=r"material\.swelling\.target\.paraboloid\.curvature = -1.0: must be > 0"):
        sc.with_overrides({"material.swelling.target.paraboloid.curvature": -1})
    with pytest.raises(SceneError, match=r"material\.swelling\.target: a paraboloid of apex curvature 1 with a gel of "
                                         r"central stretch 1 and stretches in \[0.9, 1.1\] is reachable out to reference "
                                         r"radius 0\.\d+, where the stretch lam reaches the lower bound 0.9.*"
                                         r"domain\.disc\.radius = 1.0 reaches 1"):
        sc.with_overrides({"material.swelling.range": [0.9, 1.1]})


# ----------------------------------------------------------------------------------------------
# crease design
# ----------------------------------------------------------------------------------------------
CREASE_MAT = LCE(0.9)


def test_crease_total_is_the_integral_of_eq_4_9():
    """crease_gc on x = 0 (A: alpha at (-c, 0) on the left of the upward traversal) is eq. 4.9 as derived in
    morphsim.theory.curvature; its total by scipy quad of the closed form (independent integration) agrees."""
    from scipy.integrate import quad

    from morphsim.theory.crease_design import crease_profile_of, crease_total
    from morphsim.theory.curvature import spiral_twinning_gc_example

    for alpha, c in ((1.25, 0.4), (math.pi / 2, 0.3), (-1.0, 0.5)):
        y = np.linspace(-0.6, 0.6, 101)
        assert np.abs(crease_profile_of(alpha, c, CREASE_MAT, y)
                      - spiral_twinning_gc_example(y, alpha, c, CREASE_MAT)).max() < 1e-9
        ref = quad(lambda t: float(spiral_twinning_gc_example(np.array([t]), alpha, c, CREASE_MAT)[0]), -0.6, 0.6,
                   epsabs=1e-12)[0]
        assert crease_total(alpha, c, CREASE_MAT, -0.6, 0.6) == pytest.approx(ref, abs=1e-5)   # trapezoid, 401 points
        assert crease_total(-alpha, c, CREASE_MAT, -0.6, 0.6) == pytest.approx(crease_total(alpha, c, CREASE_MAT, -0.6, 0.6),
                                                                         abs=1e-12)


def test_crease_design_reaches_its_total():
    from morphsim.theory.crease_design import crease, crease_total

    d = crease(CREASE_MAT, total=-0.6)
    assert d.total == pytest.approx(-0.6, abs=1e-9)
    assert crease_total(d.alpha, d.spacing, CREASE_MAT, -0.6, 0.6) == pytest.approx(-0.6, abs=1e-9)
    assert d.alpha_range[0] <= d.alpha <= math.pi / 2          # both centres make cones
    assert d.reachable[0] <= -0.6 <= d.reachable[1]
    # a free spacing reaches a total the default spacing cannot (circles give the extreme at each spacing)
    far = d.reachable[0] - 0.05
    d2 = crease(CREASE_MAT, total=far, spacing=None)
    assert d2.total == pytest.approx(far, abs=1e-9) and d2.spacing != pytest.approx(0.4)


def test_unreachable_crease_total_says_why():
    from morphsim.base.errors import CreaseDesignError
    from morphsim.theory.crease_design import crease

    with pytest.raises(CreaseDesignError, match=r"crease.total = 0.5: not reachable by twinned log-spiral pairs .*"
                                                r"cone-making angles \(\|alpha\| in \[0.8249, 1.571\]\), spacing 0.4.*"
                                                r"between -0.8568 and -0.03178 rad on \|y\| <= 0.6; free the spacing"):
        crease(CREASE_MAT, total=0.5)
    # anticone centres reach positive totals
    assert crease(CREASE_MAT, total=0.5, cones_only=False).alpha < 0.8249


def test_crease_profile_target_recovers_the_pair():
    """A profile made by (alpha 1.3, c 0.35) is fitted back (spacing free) to 1e-6; a constant profile is
    not in the family, and the design says so."""
    from morphsim.theory.crease_design import crease, crease_profile_of

    y = np.linspace(-0.6, 0.6, 41)
    d = crease(CREASE_MAT, profile=np.stack([y, crease_profile_of(1.3, 0.35, CREASE_MAT, y)], -1), spacing=None)
    assert d.alpha == pytest.approx(1.3, abs=1e-6) and d.spacing == pytest.approx(0.35, abs=1e-6)
    assert d.residual < 1e-8
    bad = crease(CREASE_MAT, profile=np.stack([y, np.full_like(y, -0.5)], -1), spacing=None)
    assert bad.residual > 0.05 and "not reachable exactly" in bad.why


@pytest.mark.slow
def test_designed_crease_pair_reaches_its_target_in_simulation():
    """Target -0.6 rad on |y| <= 0.6 (lambda_par 0.9, spacing 0.4 -> alpha 1.1797); disc 1, edge 0.03,
    h 0.005: the angle deficits in the crease strip (validation.crease_profile) over the 12 bins tiling
    |y| <= 0.6 sum to within 10 % of the target (measured -0.624, 4.0 %; 3.3 % at edge 0.02)."""
    from morphsim import load_scene, run_scene
    from morphsim.theory.crease_design import crease
    from morphsim.validation.targets import measured_total

    d = crease(CREASE_MAT, total=-0.6)
    sc = load_scene(d.scene("designed_crease_test", edge=0.03))
    with tempfile.TemporaryDirectory() as tmp:
        res = run_scene(sc, out_dir=tmp, record=False)
    assert res.summary["converged"]
    m = measured_total(res.assembly, res.x, d)
    assert m.y0 == pytest.approx(-0.6, abs=1e-3) and m.y1 == pytest.approx(0.6, abs=1e-3)
    assert m.target == pytest.approx(-0.6, abs=1e-3)
    assert m.relative_error < 0.10, m


# ----------------------------------------------------------------------------------------------
# morphsim design FILE
# ----------------------------------------------------------------------------------------------
def _write(tmp_path, text, name="d.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("text, match", [
    ("design: surface\nname: x\nmaterial: {lambda_par: 0.85, thickness: 0.005}\ntarget: {sphere: {radius: 1.5}}\n"
     "disc: 1.6\nmesh: {edge: 0.04}\n", r"target: a sphere of radius 1.5 .* reachable out to reference radius 1.453.*"
                                        r"disc = 1.6 exceeds it: give disc <= 1.453"),
    ("design: surface\nname: x\nmaterial: {lambda_par: 0.85, thickness: 0.005}\ntarget: {sphere: {radius: 1.5}}\n"
     "colour: red\n", r"colour: unknown key; allowed keys: design, name"),
    ("design: torus\nname: x\nmaterial: {lambda_par: 0.85}\ntarget: {}\n", r"design = 'torus': allowed: surface, crease"),
    ("design: crease\nname: x\nmaterial: {lambda_par: 0.9, thickness: 0.005}\ntarget: {total: 0.5}\n",
     r"target.total = 0.5: not reachable .* between -0.8568 and -0.03178 rad"),
    ("design: surface\nname: x\nmaterial: {lambda_par: 0.85, thickness: 0.005}\ntarget: {sphere: {radius: 0}}\n",
     r"target.sphere.radius = 0.0: must be > 0"),
])
def test_design_cli_bad_input_exits_2_naming_the_key(tmp_path, capsys, text, match):
    import re

    from morphsim.cli import main

    assert main(["design", _write(tmp_path, text), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err


def test_design_cli_runs_writes_and_reports(tmp_path, capsys):
    """A coarse run (edge 0.04) of the shipped paraboloid design: the scene, the picture and design.json are
    written (measured at edge 0.04: max distance 4.0e-3 outside the tip's blunted zone, 8.8e-3 at the
    coarse tip; the issue's 0.005 R is checked at edge 0.02 above)."""
    import json
    import os

    from morphsim.cli import main
    from morphsim.scene.parse import load_scene

    out = tmp_path / "o"
    assert main(["design", "scenes/design/paraboloid.yaml", "--out", str(out), "--edge", "0.04"]) == 0
    text = capsys.readouterr().out
    assert "distance to the target surface after rigid alignment: max" in text
    rep = json.loads((out / "design.json").read_text())
    assert rep["converged"] and rep["edge"] == 0.04
    assert rep["surfaces"][0]["outside_blunted"]["surface_max"] < 0.01
    assert rep["surfaces"][0]["all"]["surface_rms"] < 0.002
    assert os.path.getsize(out / "design.png") > 10000
    sc = load_scene(str(out / "design_paraboloid.yaml"))           # the written scene is a valid designed scene
    assert sc.patterns["A"].kind == "designed"


def test_designed_alpha_derivative_matches_finite_differences():
    """alpha'(r) of a designed pattern (the spline's derivative; bend and splay use it) against central
    differences of alpha (step 1e-5: truncation h^2 |alpha'''| / 6 < 1e-8; measured 3.2e-10)."""
    d = revolution({"gaussian": {"height": 0.3, "width": 0.4}}, MAT)
    r = np.linspace(0.01, 0.95 * min(d.reachable_radius, 2.0), 200)
    h = 1e-5
    fd = (d.pattern.alpha(r + h) - d.pattern.alpha(r - h)) / (2 * h)
    assert np.abs(d.pattern.dalpha(r) - fd).max() < 1e-8
