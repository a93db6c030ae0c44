"""End-to-end simulations (issue: simulator core).  The heavy runs are few: the shipped cone and spirals
scenes once each; everything else uses coarse meshes."""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

import morphsim as ms
from morphsim.pipeline.assemble import assemble, scene_initial_shape
from morphsim.pipeline.run import run_scene
from morphsim.scene.parse import load_scene, parse_scene
from morphsim.solvers.relax import solve
from morphsim.sim.scales import stable_dt
from morphsim.validation.references import fit_cone_half_angle, outside_vertices, shape_rms

CONE = yaml.safe_load(open("scenes/cone.yaml"))


def coarse_cone(edge=0.08, **solver):
    raw = json.loads(json.dumps(CONE))
    raw["mesh"]["edge"] = edge
    raw["solver"].update(solver)
    return parse_scene(raw)


@pytest.fixture(scope="module")
def cone_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cone")
    scene = load_scene("scenes/cone.yaml").with_overrides(output={"every": 1000})
    return run_scene(scene, out_dir=str(out), record=True)


def test_cone_converges_to_the_exact_cone(cone_run):
    s = cone_run.summary
    assert s["converged"], s["message"]
    assert 15000 < s["triangles"] < 25000                       # edge 0.02 on the unit disc
    out = s["strain"]["outside"]
    assert out["rms"] <= 0.003 and out["p95"] <= 0.003
    X = cone_run.assembly.model.X
    exact = ms.cone(ms.Circle(), ms.LCE(0.9))
    fit = fit_cone_half_angle(X, cone_run.x, r_min=0.2)
    assert abs(math.degrees(fit["half_angle"] - exact.half_angle)) < 0.3
    # distance to the exact isometry (outside the blunted tip), after the best rigid alignment
    vmask = outside_vertices(cone_run.assembly)
    assert shape_rms(cone_run.x, exact.map(X), vmask) < 0.005
    # buckle: up -> the tip is the highest point
    tip = np.argmin(np.hypot(*X.T))
    assert cone_run.x[tip, 2] == pytest.approx(cone_run.x[:, 2].max())


def test_cone_outputs(cone_run):
    import meshio

    d = cone_run.out_dir
    summ = json.load(open(os.path.join(d, "summary.json")))
    for key in ("scene", "backend", "device", "precision", "vertices", "triangles", "steps", "wall_s",
                "converged", "residual", "stretch_energy", "bend_energy", "strain"):
        assert key in summ
    assert set(summ["strain"]) == {"all", "outside"}
    assert set(summ["strain"]["outside"]) >= {"rms", "p95", "max"}
    m = meshio.read(os.path.join(d, "final.vtu"))
    assert m.points.shape == (summ["vertices"], 3)
    np.testing.assert_allclose(m.points, cone_run.x, atol=1e-12)
    np.testing.assert_allclose(m.point_data["reference"][:, :2], cone_run.assembly.model.X)
    for key in ("region", "director", "metric", "strain", "stretch_energy", "bend_energy"):
        assert len(m.cell_data[key][0]) == summ["triangles"]
    assert m.cell_data["metric"][0].shape[1] == 3
    np.testing.assert_allclose(np.sum(m.cell_data["stretch_energy"][0]), summ["stretch_energy"], rtol=1e-9)
    rrd = os.path.join(d, "recording.rrd")
    assert os.path.getsize(rrd) > 10000
    # rerun-sdk is a hard dependency and installs the `rerun` CLI next to the interpreter
    rerun = shutil.which("rerun", path=os.path.dirname(sys.executable)) or shutil.which("rerun")
    assert rerun, "the rerun CLI (from rerun-sdk) is not on PATH nor next to sys.executable"
    r = subprocess.run([rerun, "rrd", "verify", rrd], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.mark.slow
def test_spirals_converges(tmp_path):
    scene = load_scene("scenes/spirals.yaml")
    res = run_scene(scene, out_dir=str(tmp_path), record=False)
    s = res.summary
    assert s["converged"], s["message"]
    assert s["strain"]["outside"]["rms"] <= 0.003
    # the stitched interface is compatible in the discrete model (edge-integrated metric)
    assert s["interface_mismatch"]["max"] < 1e-3


def test_taichi_and_warp_agree_on_a_scene():
    from morphsim.sim.backends import load_backend

    scene = coarse_cone(0.1)
    asm = assemble(scene)
    x0 = scene_initial_shape(asm)
    out = {}
    for name in ("taichi", "warp"):
        be = load_backend(name)(asm.model)
        res = solve(be, asm.model, dict(scene.solver, max_steps=600), x0, every=10 ** 9)
        out[name] = (be.forces(1.0), res.x, res.steps)
    assert out["taichi"][2] == out["warp"][2]
    np.testing.assert_allclose(out["taichi"][1], out["warp"][1], atol=1e-8)
    scale = np.abs(out["warp"][0]).max()
    np.testing.assert_allclose(out["taichi"][0], out["warp"][0], atol=1e-8 * scale)


def test_guard_catches_an_injected_instability(tmp_path):
    """A time step 5x the estimated stable one (validation allows at most 2): the guard stops the run
    within a bounded number of steps, says what to change, and the outputs hold the last good state."""
    from morphsim.sim.backends import load_backend

    scene = coarse_cone(0.08)
    asm = assemble(scene)
    be = load_backend("taichi")(asm.model)
    settings = dict(scene.solver, dt_safety=5.0, damping="viscous", viscous=0.0)
    res = solve(be, asm.model, settings, scene_initial_shape(asm), every=20)
    assert res.reason == "blowup" and not res.converged
    assert res.steps < 400
    assert "dt_safety" in res.message and "last good state" in res.message
    assert np.all(np.isfinite(res.x))


def test_stable_step_estimate_against_measured_limit():
    """The Gershgorin estimate is a lower bound of the measured critical step 2 / sqrt(lambda_max(M^-1 K))
    (power iteration on force differences) within a factor 1.3-2.5 on two meshes; dt_safety = 1.2 relies
    on the lower end."""
    from morphsim.sim import reference as ref

    for edge, sc in ((0.1, "cone"), (0.08, "spirals")):
        raw = yaml.safe_load(open(f"scenes/{sc}.yaml"))
        raw["mesh"]["edge"] = edge
        asm = assemble(parse_scene(raw))
        M = asm.model
        x = scene_initial_shape(asm)
        v = np.random.default_rng(0).normal(size=x.shape)
        for _ in range(150):
            v /= np.linalg.norm(v)
            Kv = -(ref.forces(M, x + 1e-7 * v, 1.0) - ref.forces(M, x - 1e-7 * v, 1.0)) / 2e-7
            w = Kv / M.mass[:, None]
            lam = float(np.sum(v * w))
            v = w
        ratio = (2 / math.sqrt(lam)) / stable_dt(M)
        assert 1.3 < ratio < 2.5, (sc, ratio)


def test_interrupt_writes_what_was_computed(tmp_path):
    scene = coarse_cone(0.1)

    def progress(fr, strain_p95):
        if fr.step > 300:
            raise KeyboardInterrupt

    res = run_scene(scene, out_dir=str(tmp_path), record=False, progress=progress)
    assert res.summary["reason"] == "interrupted" and not res.summary["converged"]
    assert os.path.exists(tmp_path / "final.vtu")
    assert json.load(open(tmp_path / "summary.json"))["steps"] > 300


def test_cli_run_is_lean_and_exit_status(tmp_path):
    """A scene without interfaces and without recording imports no ODE tracer, no rerun and only the
    chosen kernel framework; a step limit exits 1 with the outputs written."""
    raw = json.loads(json.dumps(CONE))
    raw["mesh"]["edge"] = 0.1
    p = tmp_path / "c.yaml"
    p.write_text(yaml.safe_dump(raw))
    code = ("import sys; from morphsim.cli import main; rc = main(['scene', %r, '--steps', '50', '--no-record', "
            "'--quiet', '--out', %r]); bad = [m for m in ('taichi', 'rerun', 'morphsim.theory.interface', "
            "'scipy.integrate') if m in sys.modules]; print('LOADED', bad); sys.exit(rc)") % (str(p), str(tmp_path / "o"))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert "LOADED []" in r.stdout, r.stdout + r.stderr[-2000:]
    assert r.returncode == 1
    assert "NOT converged (max_steps)" in r.stdout
    assert (tmp_path / "o" / "summary.json").exists()


def test_staged_actuation_writes_an_equilibrium_per_level(tmp_path):
    """``actuation: [0.5, 1.0]``: an equilibrium at s = 0.5 (written as final_0.5.vtu, its strain measured
    against the programmed metric at s = 0.5), then at s = 1; the last equals the single-stage run's state
    (one minimum: measured relative energy difference 4e-11 at edge 0.05)."""
    import meshio

    base = coarse_cone(0.1)
    staged = run_scene(base.with_overrides({"actuation": [0.5, 1.0]}), out_dir=str(tmp_path / "staged"), record=False)
    single = run_scene(base, out_dir=str(tmp_path / "single"), record=False)
    st = staged.summary["stages"]
    assert [s["s"] for s in st] == [0.5, 1.0] and all(s["converged"] for s in st)
    assert st[0]["strain"]["outside"]["p95"] < 3e-3 and st[1]["strain"]["outside"]["p95"] < 3e-3
    for name in ("final_0.5.vtu", "final_1.vtu", "final.vtu"):
        assert (tmp_path / "staged" / name).exists()
    half = meshio.read(str(tmp_path / "staged" / "final_0.5.vtu"))
    assert not np.allclose(half.points, staged.x)                # another shape: half the actuation
    e = lambda r: r.summary["stretch_energy"] + r.summary["bend_energy"]      # noqa: E731
    assert st[0]["stretch_energy"] + st[0]["bend_energy"] < e(staged)
    assert e(staged) == pytest.approx(e(single), rel=1e-8)
    assert shape_rms(staged.x, single.x, np.ones(len(staged.x), bool)) < 1e-6
