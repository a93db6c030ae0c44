"""The two-level start (``solver.coarse``, morphsim/pipeline/coarse.py): ramp and Newton on a coarser mesh, the shape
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

from morphsim.pipeline.coarse import COARSE_FACTOR, COARSE_MAX_EDGE_H, COARSE_MIN_FACTOR, COARSE_TRIANGLES, coarse_edge
from morphsim.pipeline.run import run_scene
from morphsim.base.errors import SceneError
from morphsim.validation.references import shape_rms
from scene_helpers import small_spirals


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("coarse")
    # one row per chunk in the recording (rerun's batcher otherwise merges rows by time and size), so that
    # the chunks that carry triangles can be counted
    old = os.environ.get("RERUN_FLUSH_NUM_ROWS")
    os.environ["RERUN_FLUSH_NUM_ROWS"] = "1"
    try:
        two = run_scene(small_spirals(record=True, coarse=0.16), out_dir=str(out / "two"))
    finally:
        if old is None:
            del os.environ["RERUN_FLUSH_NUM_ROWS"]
        else:
            os.environ["RERUN_FLUSH_NUM_ROWS"] = old
    one = run_scene(small_spirals(coarse="off"), out_dir=str(out / "one"))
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
    res = run_scene(small_spirals(coarse=0.16, ramp_steps=3000, max_steps=50), out_dir=str(tmp_path))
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
    res = run_scene(small_spirals(coarse=0.16), out_dir=str(tmp_path), log=lines.append)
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


def test_auto_uses_a_coarse_mesh_only_for_large_scenes_with_a_newton_finish():
    sc = small_spirals()
    sc = replace(sc, material=replace(sc.material, thickness=0.03))    # thick: no cap from the thickness here
    n_min = COARSE_TRIANGLES * COARSE_MIN_FACTOR ** 2          # the smallest scene mesh with a coarse level
    assert coarse_edge(sc, int(n_min) - 1) is None
    assert coarse_edge(sc, int(n_min) + 1) == pytest.approx(COARSE_MIN_FACTOR * sc.edge, rel=1e-3)
    assert coarse_edge(sc, 4 * COARSE_TRIANGLES) == pytest.approx(2 * sc.edge)
    h = sc.material.thickness
    assert coarse_edge(sc, 10 ** 6) == pytest.approx(min(COARSE_FACTOR * sc.edge, COARSE_MAX_EDGE_H * h))
    assert coarse_edge(small_spirals(coarse="off"), 10 ** 6) is None
    assert coarse_edge(small_spirals(finish="dynamic"), 10 ** 6) is None
    assert coarse_edge(small_spirals(ramp_steps=0), 10 ** 6) is None
    assert coarse_edge(small_spirals(coarse=0.3), 10) == 0.3
    for h, edge in ((0.01, None), (0.016, COARSE_MAX_EDGE_H * 0.016)):   # at most COARSE_MAX_EDGE_H thicknesses
        thin = replace(sc, material=replace(sc.material, thickness=h))
        assert coarse_edge(thin, 10 ** 6) == (pytest.approx(edge) if edge else None)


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
    t = run_scene(small_spirals(coarse=0.16, backend="taichi"), out_dir=str(tmp_path))
    assert t.summary["converged"] and t.summary["backend"] == "taichi"
    ea = two.summary["stretch_energy"] + two.summary["bend_energy"]
    et = t.summary["stretch_energy"] + t.summary["bend_energy"]
    assert abs(et - ea) <= 1e-12 * ea
    assert shape_rms(t.x, two.x, np.ones(len(t.x), bool)) < 1e-6 * 2.0
