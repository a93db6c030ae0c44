"""Materials per pattern (issue 11): gels of any swelling field, LCEs of different stretches side by side,
passive regions by material, the interface families of each pair, their errors, and ``with_overrides`` on
every kind of key.

Measured (Intel Xeon, 2 cores, the default solver), for the bounds below:

* gel_cap.yaml (h 0.005) with swelling 1.2 / (1 + r^2 / (4 0.9^2)), the sphere R = 1.08, at edge 0.04: RMS
  distance to the exact spherical cap 6.7e-4, least-squares sphere radius 1.0803; the shipped scene (R = 1,
  edge 0.02): 3.0e-4.  The issue's bar is 0.005 R.
* lce_two_stretches.yaml at edge 0.03: strain p95 outside the blunted zones 1.69e-3 (the bar 0.003); the
  interface's length mismatch 9e-16.
"""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from morphsim.base.errors import SceneError
from morphsim.scene.parse import load_scene, parse_scene

GEL = {"name": "g", "material": {"kind": "gel", "swelling": 1.2, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
       "mesh": {"edge": 0.1}, "patterns": {"G": {}}}


def _gel(**over):
    import copy

    raw = copy.deepcopy(GEL)
    raw.update(over)
    return raw


# ----------------------------------------------------------------------------------------------
# a gel with the stereographic swelling is a spherical cap
# ----------------------------------------------------------------------------------------------
def _stereographic(R):
    """The stereographic projection's inverse onto the sphere of radius R touching the plane at the origin
    (from its north pole): reference point -> 3D point; its pull-back metric is (1 + r^2 / 4R^2)^-2 |dX|^2."""
    def f(X):
        r = np.hypot(X[:, 0], X[:, 1])
        th = np.arctan2(X[:, 1], X[:, 0])
        chi = 2.0 * np.arctan(r / (2.0 * R))
        return np.stack([R * np.sin(chi) * np.cos(th), R * np.sin(chi) * np.sin(th), R * (1.0 - np.cos(chi))], -1)
    return f


def test_stereographic_swelling_is_the_spheres_metric():
    """First principles for gel_cap.yaml's header: the pull-back of the sphere by the map above, by central
    differences, equals swelling^2 I with swelling = 1 / (1 + r^2 / 4R^2); and the metric's Gaussian
    curvature -Laplacian(ln swelling) / swelling^2 (by differences) is 1 / R^2."""
    R, h = 1.3, 1e-5
    f = _stereographic(R)
    rng = np.random.default_rng(1)
    X = rng.uniform(-1.0, 1.0, (50, 2))
    Fx = (f(X + [h, 0]) - f(X - [h, 0])) / (2 * h)
    Fy = (f(X + [0, h]) - f(X - [0, h])) / (2 * h)
    lam = 1.0 / (1.0 + np.sum(X ** 2, 1) / (4 * R * R))
    for a, b, want in ((Fx, Fx, lam ** 2), (Fx, Fy, 0 * lam), (Fy, Fy, lam ** 2)):
        assert np.max(np.abs(np.sum(a * b, 1) - want)) < 1e-9          # differences: error ~h^2 = 1e-10
    H = 1e-3
    ln = lambda P: -np.log(1.0 + np.sum(P ** 2, 1) / (4 * R * R))      # noqa: E731
    lap = (ln(X + [H, 0]) + ln(X - [H, 0]) + ln(X + [0, H]) + ln(X - [0, H]) - 4 * ln(X)) / H ** 2
    assert np.max(np.abs(-lap / lam ** 2 - 1 / R ** 2)) < 1e-5          # 5-point stencil, error ~H^2


def test_gel_disc_with_stereographic_swelling_is_a_spherical_cap(tmp_path):
    from morphsim.pipeline.run import run_scene
    from morphsim.validation.references import shape_rms

    # "up to a constant": c / (1 + r^2 / 4 R0^2) is the sphere of radius R = c R0, mapped from c X (the metric
    # c^2 (1 + c^2 r^2 / 4 R^2)^-2 |dX|^2 of the map X -> stereographic_R(c X))
    c, R0 = 1.2, 0.9
    R = c * R0
    scene = load_scene("scenes/gel_cap.yaml").with_overrides(
        {"material.swelling": f"{c} / (1 + r**2 / (4 * {R0}**2))", "mesh.edge": 0.04}, output={"dir": str(tmp_path)})
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    assert res.summary["converged"] and res.summary["strain_ok"], res.summary["message"]
    X = res.assembly.model.X
    dist = shape_rms(res.x, _stereographic(R)(c * X))
    assert dist <= 0.005 * R                      # the issue's bar; measured 6.7e-4
    # and it is a sphere of that radius: least-squares sphere through the vertices
    x = res.x
    sol = np.linalg.lstsq(np.c_[2 * x, np.ones(len(x))], np.sum(x * x, 1), rcond=None)[0]
    radius = math.sqrt(sol[3] + sol[:3] @ sol[:3])
    assert abs(radius - R) <= 0.005 * R           # measured 3.1e-4


def test_a_gels_thickness_swells_with_it():
    """Bending weights at full actuation use the actuated thickness: lambda h for a gel (isotropic swelling
    in 3D), not the volume-conserving h / lambda^2 of an LCE: the weights differ by (lambda^3)^3."""
    from morphsim.pipeline.assemble import assemble
    from morphsim.sim.model import build_model

    asm = assemble(parse_scene(_gel()))
    m = asm.model
    conserving = build_model(m.X, m.T, m.rest1, m.thickness)
    assert np.allclose(m.hinge_w1 / conserving.hinge_w1, 1.2 ** 9, rtol=1e-12)
    assert np.allclose(m.hinge_w0, conserving.hinge_w0, rtol=0)


# ----------------------------------------------------------------------------------------------
# two LCEs of different stretch along a compatible interface
# ----------------------------------------------------------------------------------------------
def test_two_stretch_interface_is_compatible_from_first_principles():
    """lce_two_stretches.yaml's alpha from its header: e_r . a e_r agrees on both sides of every radial line."""
    from morphsim.theory.patterns import LCE, Circle, LogSpiral, metric

    scene = load_scene("scenes/lce_two_stretches.yaml")
    alpha = scene.patterns["A"].alpha
    assert alpha == pytest.approx(math.asin(math.sqrt((1 / 0.9 - 0.64) / (1.25 - 0.64))), abs=1e-15)
    th = np.linspace(0, 2 * np.pi, 13)
    P = np.stack([0.7 * np.cos(th), 0.7 * np.sin(th)], -1)
    er = P / 0.7
    qa = np.einsum("ni,nij,nj->n", er, metric(LogSpiral(alpha), LCE(0.8), P), er)
    qb = np.einsum("ni,nij,nj->n", er, metric(Circle(), LCE(0.9), P), er)
    assert np.max(np.abs(qa - qb)) < 1e-14


def test_lce_of_two_stretches_converges_within_the_strain_bar(tmp_path):
    from morphsim.pipeline.run import run_scene

    scene = load_scene("scenes/lce_two_stretches.yaml").with_overrides({"mesh.edge": 0.03},
                                                                       output={"dir": str(tmp_path)})
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    asm = res.assembly
    assert asm.material_of("A").lambda_par == 0.8 and asm.material_of("B").lambda_par == 0.9
    assert asm.programmed.interface.max < 1e-12          # exactly compatible (measured 9e-16)
    assert res.summary["converged"], res.summary["message"]
    assert res.summary["strain"]["outside"]["p95"] <= 0.003   # measured 1.69e-3


# ----------------------------------------------------------------------------------------------
# interface families of each pair of materials
# ----------------------------------------------------------------------------------------------
def test_gel_gel_interface_is_the_continuous_line():
    """Swellings 1 + 0.3 x and 1 - 0.3 x agree on x = 0: the continuous family traces it."""
    from morphsim.pipeline.assemble import assemble

    raw = _gel(patterns={"L": {"material": {"kind": "gel", "swelling": "1 - 0.3 * x"}},
                         "R": {"material": {"kind": "gel", "swelling": "1 + 0.3 * x"}}},
               interfaces=[{"between": ["L", "R"], "family": "continuous", "through": [0.005, 0.2]}],
               regions={"L": [-0.5, 0.0], "R": [0.5, 0.0]})
    asm = assemble(parse_scene(raw))
    assert np.max(np.abs(asm.interfaces[0].points[:, 0])) < 1e-8
    assert asm.programmed.interface.max < 1e-12
    with pytest.raises(SceneError, match=r"interfaces\[0\].*not available for gel/gel or gel/passive; allowed: continuous"):
        assemble(parse_scene(dict(raw, interfaces=[dict(raw["interfaces"][0], family="bisector")])))


def test_passive_material_region_and_lce_gel_pair():
    from morphsim.pipeline.assemble import assemble
    from morphsim.theory.patterns import Gel, Passive

    base = {"name": "ap", "material": {"lambda_par": 0.9, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
            "mesh": {"edge": 0.1}, "regions": {"A": [0.0, 0.5], "P": [0.0, -0.5]}}
    raw = dict(base, patterns={"A": {"kind": "log_spiral", "alpha": -0.9179413472132695},
                               "P": {"material": {"kind": "passive"}}},
               interfaces=[{"between": ["A", "P"], "family": "plus", "through": [0.5, 0.0]}])
    asm = assemble(parse_scene(raw))
    assert isinstance(asm.patterns["P"], Passive)
    assert asm.programmed.interface.max < 1e-6            # the straight diameter of active_passive.yaml
    raw = dict(base, patterns={"A": {"kind": "circle"}, "P": {"material": {"kind": "gel", "swelling": 1.05}}},
               interfaces=[{"between": ["A", "P"], "family": "first", "through": [0.5, 0.0]}])
    with pytest.raises(SceneError, match=r"not available for a general pair.*allowed: first, second"):
        assemble(parse_scene(dict(raw, interfaces=[dict(raw["interfaces"][0], family="plus")])))
    asm = assemble(parse_scene(raw))
    assert isinstance(asm.material_of("P"), Gel) and asm.programmed.interface.max < 1e-2


# ----------------------------------------------------------------------------------------------
# errors: the key, the value, what is allowed
# ----------------------------------------------------------------------------------------------
BAD = [
    ({"material": {"kind": "gel", "thickness": 0.01}}, r"material\.swelling: missing \(required for material kind 'gel'\)"),
    ({"material": {"kind": "rubber", "thickness": 0.01}}, r"material\.kind = 'rubber': allowed: lce, gel, passive"),
    ({"material": {"kind": "gel", "swelling": -1, "thickness": 0.01}}, r"material\.swelling = -1: must be > 0"),
    ({"material": {"kind": "gel", "swelling": "1 + z", "thickness": 0.01}},
     r"material\.swelling = '1 \+ z': unknown name 'z'; allowed: x, y, r"),
    ({"material": {"kind": "gel", "swelling": 1.1, "lambda_par": 0.9, "thickness": 0.01}},
     r"material\.lambda_par: not used by material kind 'gel' \(it takes swelling\)"),
    ({"patterns": {"G": {"kind": "circle"}}}, r"patterns\.G\.kind = 'circle': a gel region has no director"),
    ({"patterns": {"G": {"material": {"kind": "gel", "swelling": 1.1, "thickness": -0.02}}}},
     r"patterns\.G\.material\.thickness = -0\.02: must be > 0"),
    ({"patterns": {"G": {"material": {"kind": "gel", "swelling": 1.1, "mu": "stiff"}}}},
     r"patterns\.G\.material\.mu = 'stiff'"),
    ({"patterns": {"G": {"kind": "passive", "material": {"lambda_par": 0.9}}}},
     r"patterns\.G\.material\.lambda_par: not used by material kind 'passive' \(a passive material takes only "
     r"thickness, mu and density\)"),
    ({"patterns": {"G": {"kind": "passive", "material": {"kind": "lce", "lambda_par": 0.9}}}},
     r"patterns\.G\.material\.kind = 'lce': a region of kind passive is of passive material"),
    ({"patterns": {"G": {"kind": "isotropic", "material": {"lambda_par": 0.9}}}},
     r"patterns\.G\.kind = 'isotropic': a region without a director needs a gel or passive material"),
    ({"material": {"lambda_par": 0.9, "thickness": 0.01}}, r"patterns\.G\.kind: missing \(required for an LCE region"),
]


@pytest.mark.parametrize("over, message", BAD)
def test_bad_materials_name_the_key(over, message):
    with pytest.raises(SceneError, match=message):
        parse_scene(_gel(**over))


def test_swelling_that_is_not_positive_on_the_sheet_exits_2(tmp_path):
    import yaml

    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_gel(material={"kind": "gel", "swelling": "1 - 2 * r", "thickness": 0.01})))
    r = subprocess.run([sys.executable, "-m", "morphsim", "scene", str(f), "--out", str(tmp_path / "o"), "--no-record"],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=os.getcwd()))
    assert r.returncode == 2, r.stderr
    assert "material.swelling = '1 - 2 * r': the swelling must be finite and > 0 on the sheet" in r.stderr
    assert "Traceback" not in r.stderr


# ----------------------------------------------------------------------------------------------
# with_overrides on every kind of key
# ----------------------------------------------------------------------------------------------
def test_with_overrides_on_every_kind_of_key():
    s = load_scene("scenes/spirals.yaml")
    t = s.with_overrides({
        "material.thickness": 0.005,                         # a number in a section
        "patterns.A.material": {"lambda_par": 0.8},         # a whole new section
        "patterns.B.kind": "radial",                         # a choice
        "interfaces.0.through": [0.0, 0.1],                  # a point in a list entry
        "regions": {"A": [-0.5, 0.0]},                       # a mapping at the top
        "actuation": [0.5, 1.0],                             # a list at the top
        "model.stretch": "neo_hookean",                      # a section with defaults
        "description": "overridden",                         # text
    }, solver={"coarse": "off"}, output={"record": False})
    assert t.material.thickness == 0.005 and t.patterns["A"].material.lambda_par == 0.8
    assert t.patterns["B"].material.lambda_par == s.material.lambda_par and t.patterns["B"].kind == "radial"
    assert t.interfaces[0].through == (0.0, 0.1) and t.regions["A"] == (-0.5, 0.0)
    assert t.actuation == (0.5, 1.0) and t.model["stretch"] == "neo_hookean" and t.description == "overridden"
    assert t.solver["coarse"] == "off" and t.output["record"] is False
    assert s.material.thickness == 0.01 and s.patterns["A"].material.lambda_par == s.material.lambda_par  # unchanged
    g = load_scene("scenes/gel_cap.yaml").with_overrides({"material.swelling": "1 + 0.1 * x", "patterns.cap.center": [0.1, 0]})
    assert g.material.swelling == "1 + 0.1 * x" and g.patterns["cap"].center == (0.1, 0.0)
    with pytest.raises(SceneError, match=r"patterns\.A\.material\.swelling: not used by material kind 'lce'"):
        s.with_overrides({"patterns.A.material.swelling": 1.2})
    with pytest.raises(SceneError, match=r"interfaces\.0\.family: the scene has no list interfaces to index"):
        load_scene("scenes/cone.yaml").with_overrides({"interfaces.0.family": "plus"})
