"""Scene validation: every user error names the key path, the value and what is allowed; the CLI
exits with status 2 and no traceback."""
import copy
import subprocess
import sys

import pytest
import yaml

from morphsim.base.errors import SceneError
from morphsim.scene.parse import load_scene, parse_scene

BASE = yaml.safe_load(open("scenes/spirals.yaml"))


def _with(path, value):
    raw = copy.deepcopy(BASE)
    d = raw
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[int(k)] if isinstance(d, list) else d.setdefault(k, {})
    if value is KeyError:
        del d[keys[-1]]
    elif isinstance(d, list):
        d[int(keys[-1])] = value
    else:
        d[keys[-1]] = value
    return raw


def test_shipped_scenes_are_valid():
    s = load_scene("scenes/spirals.yaml")
    assert s.name == "spirals" and set(s.patterns) == {"A", "B"}
    assert s.solver["backend"] == "warp" and s.model["metric"] == "edge"
    assert s.output["dir"].endswith("spirals")
    assert s.regions["A"] == (-0.8, 0.0)
    c = load_scene("scenes/cone.yaml")
    assert c.regions["A"] == (0.0, 0.0) and not c.interfaces


@pytest.mark.parametrize("path, value, expect", [
    ("material.lambda_par", -0.9, r"material.lambda_par = -0.9: must be > 0"),
    ("material.thickness", "thin", r"material.thickness = 'thin': expected a number"),
    ("material.colour", 3, r"material.colour: unknown key; allowed keys: lambda_par"),
    ("domain", {"square": {"side": 1}}, r"domain = .*expected exactly one of: disc, rectangle"),
    ("domain.disc.radius", 0, r"domain.disc.radius = 0: must be > 0"),
    ("mesh.edge", 5.0, r"mesh.edge = 5.0: must be well below the domain size"),
    ("patterns.A.kind", "hexagon", r"patterns.A.kind = 'hexagon': allowed: circle, radial, log_spiral"),
    ("patterns.A.alpha", KeyError, r"patterns.A.alpha: missing \(required for kind 'log_spiral'\)"),
    ("patterns.B.alpha", 1.0, r"patterns.B.alpha: not used by kind 'circle'"),
    ("patterns.A.buckle", "sideways", r"patterns.A.buckle = 'sideways': allowed: up, down"),
    ("interfaces.0.family", "diagonal", r"interfaces\[0\].family = 'diagonal': allowed: bisector"),
    ("interfaces.0.between", ["A", "C"], r"interfaces\[0\].between\[1\] = 'C': unknown pattern; defined: A, B"),
    ("interfaces.0.through", [3.0, 0.0], r"interfaces\[0\].through = \[3.0, 0.0\]: must lie inside the domain"),
    ("regions.A", [2.0, 2.0], r"regions.A = \[2.0, 2.0\]: the region seed must lie inside the domain"),
    ("solver.backend", "cuda", r"solver.backend = 'cuda': allowed: taichi, warp"),
    ("solver.precision", "f16", r"solver.precision = 'f16': allowed: f64, f32"),
    ("solver.max_steps", 1.5, r"solver.max_steps = 1.5: expected an integer"),
    ("solver.ramp_steps", "fast", r"solver.ramp_steps = 'fast': expected an integer, or auto"),
    ("solver.ramp_steps", -1, r"solver.ramp_steps = -1: must be >= 0, or auto"),
    ("output.every", 0, r"output.every = 0: must be >= 1"),
    ("output.record", "yes", r"output.record = 'yes': expected true or false"),
    ("model.metric", "vertex", r"model.metric = 'vertex': allowed: edge, centroid"),
])
def test_bad_values_name_key_value_and_allowed(path, value, expect):
    with pytest.raises(SceneError, match=expect):
        parse_scene(_with(path, value))


def test_axisymmetric_expression_checked():
    raw = _with("patterns.A", {"kind": "axisymmetric", "alpha_of_r": "r**1.5 + foo"})
    with pytest.raises(SceneError, match=r"patterns.A.alpha_of_r = 'r\*\*1.5 \+ foo': unknown name 'foo'"):
        parse_scene(raw)
    raw = _with("patterns.A", {"kind": "axisymmetric", "alpha_of_r": "1/r"})
    with pytest.raises(SceneError, match="finite angle"):
        parse_scene(raw)
    ok = parse_scene(_with("patterns.A", {"kind": "axisymmetric", "alpha_of_r": "r**1.5", "center": [-0.4, 0]}))
    assert ok.patterns["A"].alpha_of_r == "r**1.5"


def test_missing_interfaces_for_two_patterns():
    with pytest.raises(SceneError, match="interfaces: missing; 2 patterns need"):
        parse_scene(_with("interfaces", KeyError))


def test_cli_bad_scene_exit_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_with("material.lambda_par", 0)))
    r = subprocess.run([sys.executable, "-m", "morphsim.cli", "scene", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "material.lambda_par = 0: must be > 0" in r.stderr
    assert "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "morphsim.cli", "scene", str(tmp_path / "nope.yaml")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not found" in r.stderr
    bad.write_text("name: [unclosed\n")
    r = subprocess.run([sys.executable, "-m", "morphsim.cli", "validate", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "not valid YAML" in r.stderr


def test_cli_validate_is_lean():
    """Validating a scene imports neither a kernel framework nor rerun, scipy or the mesher."""
    code = ("import sys; from morphsim.cli import main; rc = main(['validate', 'scenes/spirals.yaml']); "
            "bad = [m for m in ('taichi', 'warp', 'rerun', 'scipy', 'triangle', 'matplotlib') if m in sys.modules]; "
            "print('LOADED', bad); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "LOADED []" in r.stdout


def test_with_overrides_replaces_any_key_and_validates_again():
    """Every kind of key of a scene file, by its dotted path; the original scene is unchanged."""
    import morphsim

    s = morphsim.load_scene("scenes/spirals.yaml")
    t = s.with_overrides({"material.thickness": 0.005, "material.lambda_par": 0.8, "domain.disc.radius": 1.2,
                          "mesh.edge": 0.05, "patterns.A.alpha": 1.1, "patterns.B.buckle": "down",
                          "interfaces.0.family": "bisector", "regions.A": [-0.7, 0.1], "model.stretch": "neo_hookean",
                          "solver.coarse": "off", "output.every": 50}, solver={"max_steps": 1234})
    assert (t.material.thickness, t.material.lambda_par, t.domain[1]["radius"], t.edge) == (0.005, 0.8, 1.2, 0.05)
    assert (t.patterns["A"].alpha, t.patterns["B"].buckle, t.interfaces[0].family) == (1.1, "down", "bisector")
    assert t.regions["A"] == (-0.7, 0.1) and t.model["stretch"] == "neo_hookean"
    assert (t.solver["coarse"], t.solver["max_steps"], t.output["every"]) == ("off", 1234, 50)
    assert s.material.thickness == 0.01 and s.patterns["A"].alpha == pytest.approx(1.309)


@pytest.mark.parametrize("changes, text", [
    ({"material.thicknes": 0.01}, "material.thicknes: unknown key; allowed keys: lambda_par, lambda_perp, thickness"),
    ({"mesh.edge": -1}, "mesh.edge = -1: must be > 0"),
    ({"interfaces.3.family": "plus"}, "interfaces.3: interfaces is a list of 1 entry; allowed indices 0 to 0"),
    ({"material.thickness.x": 1}, "material.thickness.x: material.thickness = 0.01 is a value, not a section"),
    ({"patterns.A.alpha": "steep"}, "patterns.A.alpha = 'steep': expected a number"),
])
def test_with_overrides_names_the_key_it_cannot_take(changes, text):
    import morphsim

    with pytest.raises(morphsim.SceneError) as err:
        morphsim.load_scene("scenes/spirals.yaml").with_overrides(changes)
    assert text in str(err.value)


def test_load_scene_takes_a_mapping():
    import yaml

    import morphsim

    raw = yaml.safe_load(open("scenes/cone.yaml"))
    assert morphsim.load_scene(raw).name == "cone"
    with pytest.raises(morphsim.SceneError, match="expected a scene file's path or a mapping"):
        morphsim.load_scene(42)


@pytest.mark.parametrize("value, text", [
    ([0.5, 0.4], "actuation[1] = 0.4: the levels must increase (after 0.5)"),
    ([0, 1], "actuation[0] = 0: must be > 0 and <= 1.0"),
    ([1.2], "actuation[0] = 1.2: must be <= 1.0"),
    ("half", "actuation = 'half': expected a list of increasing levels in (0, 1]"),
])
def test_bad_actuation_levels_are_named(value, text):
    import morphsim

    with pytest.raises(morphsim.SceneError) as err:
        morphsim.load_scene("scenes/cone.yaml").with_overrides({"actuation": value})
    assert text in str(err.value)
