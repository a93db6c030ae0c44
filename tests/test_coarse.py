"""The multilevel start (``solver.coarse``, morphsim/pipeline/coarse.py): ramp and Newton on a coarser mesh, the shape
carried onto the scene's mesh, Newton there.

* On a small stitched scene (spirals.yaml at edge 0.08, ramped on edge 0.16) it reaches the residual target
  and the same minimum as the single-level path (``coarse: off``): same tips, same energy, same shape.
* The recording holds the coarse frames on the coarse mesh and the finish on the scene's mesh (the triangles
  are logged twice).
* A coarse level that stops short hands over to the single-level path and says so.
* Scene errors name the key, the value and what is allowed.
"""
import os
import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
import yaml

from morphsim.pipeline.coarse import (COARSE_FACTOR, COARSE_MIN_FACTOR, COARSE_TRIANGLES, LEVEL_EDGE_H, Level,
                                      auto_factors, coarse_levels)
from morphsim.pipeline.run import run_scene
from morphsim.base.errors import SceneError
from morphsim.validation.references import shape_rms
from scene_helpers import small_spirals


def thick_spirals(**solver):
    """small_spirals at h 0.016: its coarse mesh of edge 0.16 is 10 thicknesses, so not thickened (the two-level
    path as it was before coarse levels thickened thin sheets)."""
    return small_spirals(**solver).with_overrides({"material.thickness": 0.016})


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("coarse")
    # one row per chunk in the recording (rerun's batcher otherwise merges rows by time and size), so that
    # the chunks that carry triangles can be counted
    old = os.environ.get("RERUN_FLUSH_NUM_ROWS")
    os.environ["RERUN_FLUSH_NUM_ROWS"] = "1"
    try:
        two = run_scene(thick_spirals(record=True, coarse=0.16), out_dir=str(out / "two"))
    finally:
        if old is None:
            del os.environ["RERUN_FLUSH_NUM_ROWS"]
        else:
            os.environ["RERUN_FLUSH_NUM_ROWS"] = old
    one = run_scene(thick_spirals(coarse="off"), out_dir=str(out / "one"))
    return two, one


def test_two_level_reaches_the_target_and_the_single_level_minimum(runs):
    two, one = runs
    s = two.summary
    assert s["converged"], s["message"]
    assert s["residual"] <= 1e-8
    ph = s["phases"]
    assert ph["coarse"]["edge"] == 0.16 and ph["coarse"]["triangles"] < s["triangles"] / 3
    assert ph["dynamic"]["mesh"] == "coarse" and ph["coarse_newton"]["reason"] == "converged"
    assert ph["newton"]["iterations"] >= 1 and ph["newton"]["terms_residual"] <= 1e-8
    assert one.summary["converged"] and "coarse" not in one.summary["phases"]
    ea = s["stretch_energy"] + s["bend_energy"]
    eb = one.summary["stretch_energy"] + one.summary["bend_energy"]
    # measured: relative energy difference 1e-15 and shape difference 8e-9: one minimum, reached to residual
    # 1e-8 from two sides; the bounds are the benchmark's "same minimum" (0.1 % energy, 1e-3 of the size)
    # tightened to a few hundred times the measurement
    assert abs(ea - eb) <= 1e-12 * eb
    X = two.assembly.model.X
    assert shape_rms(two.x, one.x, np.ones(len(X), bool)) < 1e-6 * 2.0      # domain size: the unit disc's diameter
    for c in two.assembly.centers:                                             # buckle: up, both tips
        i = int(np.argmin(np.hypot(*(X - c).T)))
        for run in runs:
            assert run.x[i, 2] - run.x[:, 2].mean() > 0


def test_recording_shows_both_meshes(runs):
    rrd = os.path.join(runs[0].out_dir, "recording.rrd")
    rerun = shutil.which("rerun", path=os.path.dirname(sys.executable)) or shutil.which("rerun")
    assert rerun, "the rerun CLI (from rerun-sdk) is not on PATH nor next to sys.executable"
    r = subprocess.run([rerun, "rrd", "print", rrd], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    chunks = [ln for ln in r.stdout.splitlines() if "/world/sheet" in ln and "triangle_indices" in ln]
    assert len(chunks) == 2, r.stdout[-2000:]           # the coarse mesh's triangles, then the scene's


def test_a_coarse_level_that_stops_short_falls_back_and_says_so(tmp_path):
    # a ramp longer than the step limit: the coarse level stops at max_steps, the single-level path runs
    res = run_scene(thick_spirals(coarse=0.16, ramp_steps=3000, max_steps=50), out_dir=str(tmp_path))
    s = res.summary
    assert "coarse" not in (s["phases"] or {})
    assert s["reason"] == "max_steps"
    assert "coarse mesh (edge 0.16) stopped (max_steps" in s["message"]
    assert "ramped again on the scene's mesh" in s["message"]
    assert res.x.shape == (s["vertices"], 3)


def test_a_strained_coarse_equilibrium_ramps_again_and_the_lower_energy_one_is_carried(runs, tmp_path, monkeypatch):
    """COARSE_RETRY_P95 set to 0 forces the second coarse ramp on the small spirals scene: the log says so,
    the summary records both energies and which was kept (the lower), the run reaches the residual
    target and the same minimum as the run without the retry (the module's ``runs``)."""
    import morphsim.pipeline.coarse as coarse

    monkeypatch.setattr(coarse, "COARSE_RETRY_P95", 0.0)
    lines = []
    res = run_scene(thick_spirals(coarse=0.16), out_dir=str(tmp_path), log=lines.append)
    s = res.summary
    retry = s["phases"]["dynamic"]["retry"]
    assert any("ramps again over" in ln for ln in lines) and any("coarse equilibria: energy" in ln for ln in lines)
    assert retry["ramp_steps"][1] == int(coarse.COARSE_RETRY_RAMP * retry["ramp_steps"][0])
    e1, e2 = retry["energies"]
    assert retry["kept"] == ("second" if e2 < e1 else "first")
    assert s["converged"] and s["residual"] < 1e-8
    e_ref = runs[0].summary["stretch_energy"] + runs[0].summary["bend_energy"]
    # measured: 0 (both coarse equilibria agree to 1e-15 here and the first is kept); 1e-12 as above
    assert abs(s["stretch_energy"] + s["bend_energy"] - e_ref) <= 1e-12 * e_ref


def test_a_thin_sheet_hands_over_through_thickened_levels(tmp_path, monkeypatch):
    """Three levels (edges 0.16, 0.12, then the scene's 0.08) of the small spirals at h 0.008: the coarse
    levels' sheets are 2 and 1.5 times as thick (a tenth of their edges), the scene's mesh ends at the sheet's own
    thickness at the residual target, within the strain bar; the log and the summary name every level."""
    import morphsim.pipeline.coarse as coarse

    def levels(scene, model):
        return [coarse.Level(0.16, 2.0), coarse.Level(0.12, 1.5)]

    monkeypatch.setattr(coarse, "coarse_levels", levels)
    lines = []
    res = run_scene(small_spirals(coarse="auto").with_overrides({"material.thickness": 0.008}),
                    out_dir=str(tmp_path), log=lines.append)
    s = res.summary
    assert s["converged"] and s["residual"] <= 1e-8 and s["strain_ok"], s["message"]
    c = s["phases"]["coarse"]
    assert c["levels"] == [0.16, 0.12] and c["thickening"] == 2.0
    (finer,) = c["finer_levels"]
    assert finer["edge"] == 0.12 and finer["thickening"] == 1.5 and finer["newton_iterations"] >= 1
    assert res.assembly.model.thickness == 0.008                      # the scene's mesh: the sheet as given
    assert any("sheet 2 times as thick" in ln for ln in lines)
    assert any("coarse mesh of edge 0.12" in ln and "sheet 1.5 times as thick" in ln for ln in lines)


class _M:
    """What coarse_levels reads of a model: its size, thickness, and whether loads or contact act."""

    def __init__(self, n, h, loaded=False):
        self.n_triangles, self.thickness = n, h
        self.f_ext, self.pressure, self.has_contact = (np.zeros((1, 3)) if loaded else None), 0.0, False


def test_auto_uses_a_coarse_mesh_only_for_large_scenes_with_a_newton_finish():
    sc = small_spirals()
    e, h = sc.edge, 0.03                                       # thick: no thickening here
    n_min = COARSE_TRIANGLES * COARSE_MIN_FACTOR ** 2          # the smallest scene mesh with a coarse level
    assert coarse_levels(sc, _M(int(n_min) - 1, h)) == []
    (lv,) = coarse_levels(sc, _M(int(n_min) + 1, h))
    assert lv.edge == pytest.approx(COARSE_MIN_FACTOR * e, rel=1e-3) and lv.thickening == 1.0
    assert coarse_levels(sc, _M(4 * COARSE_TRIANGLES, h)) == [Level(pytest.approx(2 * e), 1.0)]
    assert coarse_levels(sc, _M(20 * COARSE_TRIANGLES, h)) == [Level(pytest.approx(3 * e), 1.0)]  # F 4.47
    # beyond F = sqrt(n / COARSE_TRIANGLES) = 3: levels of 3, 9, 27 ... edges up to F, and F itself where it is
    # 1.5 times the largest power or more; coarsest first, the coarsest with COARSE_TRIANGLES triangles or more,
    # each level's edge at most COARSE_FACTOR times the next one's
    for n, factors in ((80 * COARSE_TRIANGLES, [80 ** 0.5, 3]), (81 * COARSE_TRIANGLES, [9, 3]),
                       (500 * COARSE_TRIANGLES, [500 ** 0.5, 9, 3]), (729 * COARSE_TRIANGLES, [27, 9, 3])):
        lv = coarse_levels(sc, _M(n, 1.0))
        assert [x.edge for x in lv] == pytest.approx([f * e for f in factors])
        assert n / (lv[0].edge / e) ** 2 >= COARSE_TRIANGLES * (1 - 1e-9)
        edges = [x.edge for x in lv] + [e]
        assert all(a / b <= COARSE_FACTOR * (1 + 1e-9) for a, b in zip(edges, edges[1:]))
    m = _M(10 ** 6, h)
    assert coarse_levels(small_spirals(coarse="off"), m) == []
    assert coarse_levels(small_spirals(finish="dynamic"), m) == []
    assert coarse_levels(small_spirals(ramp_steps=0), m) == []
    assert coarse_levels(small_spirals(coarse=0.3), _M(10, 0.1)) == [Level(0.3, 1.0)]


def test_a_thin_sheet_keeps_its_coarse_levels_thickened_to_a_tenth_of_their_edge():
    sc = small_spirals()
    e = sc.edge
    for h in (0.04, 0.001):
        lv = coarse_levels(sc, _M(16 * COARSE_TRIANGLES, h))                # F = 4: one level
        assert [x.edge for x in lv] == pytest.approx([3 * e])
        assert lv[0].thickening == pytest.approx(max(1.0, 3 * e / (LEVEL_EDGE_H * h)))
    lv = coarse_levels(sc, _M(500 * COARSE_TRIANGLES, 0.004))            # levels 22.4 e, 9 e and 3 e
    assert [x.thickening for x in lv] == pytest.approx([500 ** 0.5 * e / 0.04, 9 * e / 0.04, 3 * e / 0.04])
    assert coarse_levels(small_spirals(coarse=0.3), _M(10, 0.01)) == [Level(0.3, pytest.approx(3.0))]


def test_the_finest_coarse_level_has_the_sheets_own_thickness_where_ten_thicknesses_lie_in_its_range():
    """Where LEVEL_EDGE_H thicknesses are COARSE_MIN_FACTOR to COARSE_FACTOR times the scene's edge, the finest
    level sits there, unthickened, and the coarser ones at 3, 9 ... times it (up to F); elsewhere the powers of 3."""
    sc = small_spirals()
    e = sc.edge
    for own, n in ((2.0, 27.7), (2.0, 40.0), (2.9, 81.0), (1.5, 300.0)):
        h = own * e / LEVEL_EDGE_H
        F = n ** 0.5
        lv = coarse_levels(sc, _M(int(n * COARSE_TRIANGLES), h))
        factors = [x.edge / e for x in lv][::-1]                         # finest first
        assert factors[0] == pytest.approx(own) and lv[-1].thickening == pytest.approx(1.0)
        assert all(b / a <= COARSE_FACTOR * (1 + 1e-9) for a, b in zip(factors, factors[1:]))
        assert factors[-1] <= F * (1 + 1e-6) and F / factors[-1] < COARSE_MIN_FACTOR   # the ramp on ~2000 or more
        assert [x.thickening for x in lv] == pytest.approx([max(1.0, f / own) for f in factors[::-1]])
    for own in (1.4, 3.0, 10.0):                                           # outside: the powers of 3
        h = own * e / LEVEL_EDGE_H
        assert [x.edge / e for x in coarse_levels(sc, _M(81 * COARSE_TRIANGLES, h))] == pytest.approx([9, 3])
    assert [x.edge / e for x in coarse_levels(sc, _M(4 * COARSE_TRIANGLES, 2.0 * e / LEVEL_EDGE_H))] == \
        pytest.approx([2.0])                                               # F <= 3: one level of F, as before
    # F below 1.5 times the own-thickness factor (the shipped h 0.005 scenes at edge 0.02: 2.5 and F 3.1): the
    # one level of 3 edges, thickened
    assert [x.edge / e for x in coarse_levels(sc, _M(int(3.1 ** 2 * COARSE_TRIANGLES), 2.5 * e / LEVEL_EDGE_H))] \
        == pytest.approx([3.0])


def test_with_loads_the_coarse_edge_stays_within_ten_thicknesses():
    """Loads and contact balance bending as the thickness says (a weight deflects a sheet as 1/h^2): there the
    coarse levels keep the sheet's thickness and their edge its cap of LEVEL_EDGE_H thicknesses."""
    sc = small_spirals()
    e = sc.edge
    for h, edges in ((0.01, []), (0.016, [LEVEL_EDGE_H * 0.016]), (1.0, [50 ** 0.5 * e, 3 * e])):
        lv = coarse_levels(sc, _M(50 * COARSE_TRIANGLES, h, loaded=True))
        assert [x.edge for x in lv] == pytest.approx(edges) and all(x.thickening == 1.0 for x in lv)
    assert auto_factors(729 * COARSE_TRIANGLES, e, 9.5 * e / LEVEL_EDGE_H) == [3, 9]     # 27 e is beyond the cap


def test_a_thickened_model_is_the_model_of_the_thicker_sheet():
    """Model.thickened(f) against build_model at thickness f h: every term's energy and gradient the same (the
    springs', membrane's and mass's h, the hinges' h^3), for both membrane models."""
    from morphsim.pipeline.assemble import assemble
    from morphsim.sim.terms import assembly

    for stretch in ("springs", "neo_hookean"):
        sc = small_spirals().with_overrides({"model.stretch": stretch, "mesh.edge": 0.16})
        thin = assemble(sc).model
        thick = assemble(sc.with_overrides({"material.thickness": 0.025})).model
        t = thin.thickened(2.5)
        assert t.thickness == pytest.approx(thick.thickness) and thin.thickened(1.0) is thin
        assert np.allclose(t.mass, thick.mass, rtol=1e-14, atol=0)
        x = np.c_[thin.X[:, :2] * 0.97, 0.05 * np.sin(3 * thin.X[:, 0])]
        for s_ in (0.4, 1.0):
            ea, eb = assembly.energy(t, x, s_), assembly.energy(thick, x, s_)
            assert abs(ea - eb) <= 1e-13 * abs(eb)                  # (f h)^3 against f^3 h^3: round-off
            ga, gb = assembly.gradient(t, x, s_), assembly.gradient(thick, x, s_)
            assert np.max(np.abs(ga - gb)) <= 1e-13 * np.max(np.abs(gb))
    with pytest.raises(ValueError, match="thickness factor = 0: must be > 0"):
        thin.thickened(0)


@pytest.mark.parametrize("value, text", [
    (0.05, "solver.coarse = 0.05: the ramp's mesh must be coarser than mesh.edge = 0.08"),
    (-1, "solver.coarse = -1: must be > 0, or auto, or off"),
    ("fine", "solver.coarse = 'fine': expected a number, or auto, or off"),
])
def test_bad_coarse_values_are_named(value, text):
    with pytest.raises(SceneError) as err:
        small_spirals(coarse=value)
    assert text in str(err.value)


def test_yaml_off_and_on_read_as_off_and_auto():
    raw = yaml.safe_load("solver: {coarse: off}")          # YAML 1.1: a boolean
    assert raw["solver"]["coarse"] is False
    assert small_spirals(coarse=False).solver["coarse"] == "off"
    assert small_spirals(coarse=True).solver["coarse"] == "auto"


def test_coarse_with_the_dynamic_finish_is_refused():
    with pytest.raises(SceneError) as err:
        small_spirals(coarse=0.16, finish="dynamic")
    assert "solver.coarse = 0.16: a coarse ramp needs solver.finish: newton" in str(err.value)


def test_two_level_on_taichi_reaches_the_same_minimum(runs, tmp_path):
    """The coarse ramp on the other backend (Taichi) ends in the same minimum: the ramp runs on different
    kernels, the finish on the same NumPy terms (measured: relative energy difference ~1e-15)."""
    two = runs[0]
    t = run_scene(thick_spirals(coarse=0.16, backend="taichi"), out_dir=str(tmp_path))
    assert t.summary["converged"] and t.summary["backend"] == "taichi"
    ea = two.summary["stretch_energy"] + two.summary["bend_energy"]
    et = t.summary["stretch_energy"] + t.summary["bend_energy"]
    assert abs(et - ea) <= 1e-12 * ea
    assert shape_rms(t.x, two.x, np.ones(len(t.x), bool)) < 1e-6 * 2.0


def test_a_finer_level_finishes_on_the_kernels_with_capped_steps_to_the_same_minimum(runs):
    """finish_only (each finer level's Newton): on the run's float64 kernels (``backend``) and on the NumPy
    terms, from a shape pushed off the minimum by a smooth bump of up to 2 edges, the steps are capped at
    STEP_CAP of the local edge (newton.py) and both reach the converged energy: the kernels' energies are
    the terms' (measured: equal to the last bit at a million triangles), so the bound is the residual target's
    energy error, 1e-12 relative (measured here: ~1e-15)."""
    from morphsim.pipeline.run import make_backend
    from morphsim.sim.scales import scales
    from morphsim.solvers.relax import finish_only

    two, _ = runs
    model = two.assembly.model
    solver = two.assembly.scene.solver
    edge = scales(model)["edge"]
    X = model.X
    x0 = two.x.copy()
    x0[:, 2] += 2.0 * edge * (1.0 - np.hypot(*(X - X.mean(axis=0)).T) ** 2)
    be = make_backend(model, solver)[0]
    assert be.precision == "f64"
    kern = finish_only(model, solver, x0, backend=be)
    terms = finish_only(model, solver, x0)
    E0 = two.summary["stretch_energy"] + two.summary["bend_energy"]
    for r in (kern, terms):
        nw = r.phases["newton"]
        assert r.converged and nw["capped_steps"] >= 1, nw
        assert abs(nw["energy"] - E0) <= 1e-12 * E0
    assert kern.phases["newton"]["backend_residual"] <= 1e-8
    assert terms.phases["newton"]["backend_residual"] is None


def test_a_finish_that_frees_its_kernels_while_it_factorises_reaches_the_same_state(runs, monkeypatch):
    """On large meshes (REUSE_DOFS, lowered here to this mesh's) Newton frees the kernels' arrays while it
    factorises (BackendEnergy.release) and the next evaluation makes them again (finish_only's ``remake``):
    the kernels are deterministic, so the iterations and the final state are bit for bit those of a finish
    that keeps one backend, and more than one backend was made."""
    import morphsim.solvers.newton as nt
    from morphsim.pipeline.run import make_backend
    from morphsim.solvers.relax import finish_only

    two, _ = runs
    model = two.assembly.model
    solver = two.assembly.scene.solver
    x0 = two.x.copy()
    x0[:, 2] += 0.01 * np.sin(3.0 * model.X[:, 0])
    monkeypatch.setattr(nt, "REUSE_DOFS", 0)
    made = [0]

    def remake():
        made[0] += 1
        return make_backend(model, solver)[0]

    kept = finish_only(model, solver, x0, backend=make_backend(model, solver)[0])
    freed = finish_only(model, solver, x0, remake=remake)
    assert made[0] >= 2
    assert freed.phases["newton"]["iterations"] == kept.phases["newton"]["iterations"]
    assert freed.phases["newton"]["factorisations"] >= 1
    np.testing.assert_array_equal(freed.x, kept.x)
    assert freed.phases["newton"]["backend_residual"] == kept.phases["newton"]["backend_residual"]
