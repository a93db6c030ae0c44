"""Stability of the dynamic relaxation (issue: stability on stiff and extreme cases), on coarse meshes.

* the blow-up guard seen through ``run_scene``: an injected instability (``dt_safety`` 5, passed straight
  to the solver past the scene validation, which allows at most 2; undamped and FIRE; the solver-level
  check is in ``tests/test_simulation.py``) stops within a bounded number of steps
  with reason "blowup", a message saying what to change, and finite outputs (``summary.json``,
  ``final.vtu`` with the last good state);
* an abrupt ramp (``ramp_steps`` 0) and a strong contraction (lambda_par 0.5) converge to their cones;
* the stable-step estimate ``stable_dt`` against the *dynamic* limit: bisection on ``dt`` of undamped
  drift-kick dynamics from a fixed perturbed equilibrium (``tools/stability.py: measured_dt_limit``; the
  eigenvalue check by power iteration is in ``tests/test_simulation.py``).

The measured ratios limit / estimate are 1.66 / 1.59 (coarse cone, s = 0 / s = 1) and 1.61 (spirals mesh,
s = 0); the test asks for 1.25-2.5: above the default ``dt_safety`` 1.2 with a margin (the run is stable),
below 2.5 (the estimate is not needlessly small).
"""
import dataclasses
import importlib.util
import json
import math
import os

import numpy as np
import pytest
import yaml

import morphsim as ms
from morphsim.pipeline.assemble import assemble, scene_initial_shape
from morphsim.pipeline.run import make_backend, run_scene
from morphsim.scene.parse import parse_scene
from morphsim.solvers.relax import solve
from morphsim.sim.scales import stable_dt
from morphsim.validation.references import fit_cone_half_angle

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _stability_tool():
    spec = importlib.util.spec_from_file_location("stability_tool", os.path.join(ROOT, "tools", "stability.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def coarse(scene="cone", edge=0.1, material=None, **solver):
    raw = yaml.safe_load(open(os.path.join(ROOT, "scenes", f"{scene}.yaml")))
    raw["mesh"]["edge"] = edge
    raw["material"].update(material or {})
    raw["solver"] = dict(raw.get("solver") or {}, **solver)
    raw["output"] = {"every": 100, "record": False}
    return parse_scene(raw)


def cone_angle_error_deg(asm, x):
    (pat,) = asm.patterns.values()
    exact = ms.cone(pat, asm.material)
    fit = fit_cone_half_angle(asm.model.X, x, center=tuple(pat.center), r_min=0.25)
    return abs(math.degrees(fit["half_angle"] - exact.half_angle)), math.degrees(exact.half_angle)


@pytest.mark.parametrize("damping", [{"damping": "viscous", "viscous": 0.0}, {"damping": "fire"}],
                         ids=["undamped", "fire"])
def test_guard_through_run_scene_writes_blowup_and_finite_state(tmp_path, damping):
    scene = coarse(edge=0.1)
    # past the validation (dt_safety <= 2): the solver gets 5 x the estimated stable step (undamped: nothing
    # but the guard can stop it; FIRE: its step halving must not hide the instability)
    scene = dataclasses.replace(scene, solver=dict(scene.solver, dt_safety=5.0, **damping))
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    s = json.load(open(tmp_path / "summary.json"))
    assert s["reason"] == "blowup" and not s["converged"]
    assert s["steps"] < 50                                     # measured: 3 (undamped), 6 (FIRE)
    assert "unstable at step" in s["message"] and "dt_safety" in s["message"] and "last good state" in s["message"]
    import meshio

    m = meshio.read(tmp_path / "final.vtu")
    assert np.all(np.isfinite(m.points)) and m.points.shape == (s["vertices"], 3)
    np.testing.assert_allclose(m.points, res.x)
    assert all(math.isfinite(s["strain"]["all"][k]) for k in ("rms", "p95", "max"))
    # the state kept is the last checked one (here the start: the blow-up comes before step 100)
    np.testing.assert_allclose(res.x, scene_initial_shape(res.assembly))


def test_abrupt_ramp_converges():
    scene = coarse(edge=0.1, ramp_steps=0)
    asm = assemble(scene)
    be, _ = make_backend(asm.model, scene.solver)
    res = solve(be, asm.model, scene.solver, scene_initial_shape(asm), every=10 ** 9)
    assert res.converged, res.message
    err, _ = cone_angle_error_deg(asm, res.x)
    assert err < 0.5


def test_strong_contraction_converges():
    scene = coarse(edge=0.1, material={"lambda_par": 0.5})
    asm = assemble(scene)
    be, _ = make_backend(asm.model, scene.solver)
    res = solve(be, asm.model, scene.solver, scene_initial_shape(asm), every=10 ** 9)
    assert res.converged, res.message
    err, exact = cone_angle_error_deg(asm, res.x)
    assert exact == pytest.approx(20.7, abs=0.1)          # sin(phi) = 0.5 ** 1.5
    assert err < 1.0


@pytest.mark.parametrize("scene,edge", [("cone", 0.1), ("spirals", 0.08)])
def test_stable_step_estimate_against_dynamic_limit(scene, edge):
    """Flat reference (the equilibrium at s = 0) and, for the cone, its relaxed state at s = 1."""
    tool = _stability_tool()
    sc = coarse(scene, edge)
    asm = assemble(sc)
    M = asm.model
    be, _ = make_backend(M, sc.solver)
    flat = np.concatenate([M.X, np.zeros((M.n_vertices, 1))], axis=1)
    states = [(0.0, flat)]
    if scene == "cone":
        res = solve(be, M, sc.solver, scene_initial_shape(asm), every=10 ** 9)
        assert res.converged
        states.append((1.0, res.x))
    for s, x in states:
        m = tool.measured_dt_limit(be, M, x, s)
        assert m["estimate"] == pytest.approx(stable_dt(M))
        # a limit on undamped dynamics: the run's dt_safety 1.2 must stay below it, with a margin
        assert 1.25 < m["ratio"] < 2.5, (scene, s, m)


def test_fire_limit_cycle_is_rescued_by_viscous_damping(tmp_path):
    """scenes/stability/abrupt_ramp.yaml (actuation switched on at once, tip a mesh vertex): FIRE reaches
    the cone but keeps a mesh-scale crumple (residual ~0.3, kinetic ~8e-4 mu h area, unchanged over
    100000 steps at dt_safety 1.2, 1.0 and 0.8).  The driver detects the stall with a moving sheet and
    hands over to viscous damping, which converges (measured: switch at step 10000, converged at ~24000).
    The rescue belongs to the dynamic path (``finish: dynamic``); the default Newton finish takes over
    200 steps after the abrupt ramp and converges without it (``test_abrupt_ramp_converges``)."""
    from morphsim.pipeline.run import run_scene
    from morphsim.scene.parse import load_scene

    scene = load_scene(os.path.join(ROOT, "scenes", "stability", "abrupt_ramp.yaml"))
    scene = scene.with_overrides(solver={"max_steps": 40000, "finish": "dynamic"})
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    s = res.summary
    assert s["fire_rescue"] is not None and s["fire_rescue"]["kinetic"] > 2e-4
    assert "switched to viscous damping" in s["message"]
    assert s["converged"], s["message"]
    assert s["strain"]["outside"]["p95"] < 1e-3


def test_neo_hookean_strong_contraction_stays_stable_and_crumpled_is_not_success(tmp_path):
    """scenes/stability/extreme_nh_0.45.yaml (lambda_par 0.45, h 0.002, off-centre spiral in an ellipse,
    neo-Hookean): the dynamic phase stays finite with the neo-Hookean step bound (rest Hessian plus the state
    bound every 50 steps).  Measured at edge 0.04: the full run converges at residual 3e-10 with strain p95
    5.9e-3 -- an equilibrium above the 0.003 bar, which the summary must flag (strain_ok false, message)."""
    import numpy as np

    from morphsim.io.output import judge_strain
    from morphsim.pipeline.run import run_scene
    from morphsim.scene.parse import load_scene

    scene = load_scene(os.path.join(ROOT, "scenes", "stability", "extreme_nh_0.45.yaml"))
    scene = scene.with_overrides(solver={"finish": "dynamic", "max_steps": 5000})
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    assert res.summary["reason"] != "blowup", res.summary["message"]
    assert np.all(np.isfinite(res.x))
    # the strain judgement on an equilibrium summary above the bar
    summ = {"converged": True, "message": "", "strain": {"outside": {"p95": 5.9e-3, "count": 10}}}
    judge_strain(summ, scene)
    assert summ["strain_ok"] is False and "0.003" in summ["message"] and "mesh.edge" in summ["message"]
    # the edge the message suggests: 0.9 x 0.04 x (0.003 / 0.0059)^(1/1.4) = 0.022
    assert "about 0.022 should meet the bar" in summ["message"]
    # with the blunted zones the strain needs (Assembly.bar_zone) the message names them
    summ = {"converged": True, "message": "", "strain": {"outside": {"p95": 5.9e-3, "count": 10}},
            "strain_bar_zone": {"thicknesses": 19.53125, "assumed": 10.0}}
    judge_strain(summ, scene)
    assert "Outside 19.5 thicknesses of the pattern centres and interfaces (the blunted zones assumed: 10)" in summ["message"]
    # no zone within BAR_ZONE_MAX (bar_zone_factor None): the message says the sheet is too thick almost everywhere
    summ = {"converged": True, "message": "", "strain": {"outside": {"p95": 2.2e-2, "count": 10}},
            "strain_bar_zone": {"thicknesses": None, "assumed": 10.0, "searched": 100.0}}
    judge_strain(summ, scene)
    assert "Even outside 100 thicknesses" in summ["message"] and "Outside " not in summ["message"]
    summ = {"converged": True, "message": "", "strain": {"outside": {"p95": 1e-3, "count": 10}}}
    judge_strain(summ, scene)
    assert summ["strain_ok"] is True and summ["message"] == ""


def test_a_ramp_longer_than_the_step_limit_stops_at_once_and_says_why(tmp_path):
    """lambda_par 0.3 on the off-centre spiral of extreme_nh_0.45.yaml: the programmed metric turns some
    triangles into slivers (longest edge / height ~1e3), the stable step drops to ~1e-7 and the automatic
    ramp asks for ~2e7 steps.  The run stops before stepping (it used to spend its 60000 steps at s = 0.003
    and report 'still falling; raise max_steps') with a message naming the cause and what to change."""
    from morphsim.scene.parse import load_scene

    raw = yaml.safe_load(open(os.path.join(ROOT, "scenes", "stability", "extreme_nh_0.45.yaml")))
    raw["material"] = {"lambda_par": 0.3, "thickness": 0.01}
    raw["model"] = {"stretch": "springs"}
    raw["output"] = {"every": 500, "record": False, "vtu": False}
    raw["mesh"]["fit"] = "reference"             # the mesh as meshed (mesh.fit: auto flips the slivers away)
    res = run_scene(parse_scene(raw), out_dir=str(tmp_path), record=False)
    s = res.summary
    assert not s["converged"] and s["reason"] == "ramp_too_long" and s["steps"] == 0
    assert "mesh.fit: programmed" in s["message"]
    assert s["ramp_steps"] > s["steps"] and "solver.max_steps" in s["message"] and "slivers" in s["message"]
    assert "solver.ramp_steps" in s["message"]
