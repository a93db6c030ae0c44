"""Programmed data from files (issue 11, morphsim/io/data.py): a mesh file's per-cell director, stretches or
metric; a director angle on a grid; the MorphoShell-style converter; every error names the key.

Measured (Intel Xeon, 2 cores, the default solver), for the bounds below: the circle pattern read from a
VTU of edge 0.02 (19,655 cells) gives the half-angle 58.643 deg, exact 58.629 (error +0.014 deg, the bar
0.05; strain p95 5.4e-4); the grid's bilinear director on the 101 x 101 grid of
scenes/data/spiral_angle.npy differs from the log-spiral by at most 9.4e-4 rad at r >= 0.2 (the bound
below: 1.4e-3).
"""
import importlib.util
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from morphsim.base.errors import SceneError
from morphsim.scene.parse import load_scene, parse_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _tool(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "tools", name + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _file_scene(path, **extra):
    raw = {"name": "f", "material": {"lambda_par": 0.9, "thickness": 0.01}, "mesh": {"file": str(path)},
           "patterns": {"A": {"kind": "data", "center": [0.0, 0.0]}}}
    raw.update(extra)
    return raw


def _write(path, points, tris, cells):
    import meshio

    meshio.write(str(path), meshio.Mesh(points, [("triangle", tris)], cell_data={k: [v] for k, v in cells.items()}))


@pytest.fixture(scope="module")
def disc():
    """A unit disc at edge 0.1 (centre a vertex): points (n, 3), triangles, centroids."""
    from morphsim.geometry.domain import Disc
    from morphsim.geometry.mesh import conforming_mesh

    m = conforming_mesh(Disc(1.0), 0.1, points=[(0.0, 0.0)])
    return np.c_[m.V, np.zeros(len(m.V))], m.T, m.V[m.T].mean(axis=1)


def test_circle_from_a_vtu_gives_the_exact_cone_angle(tmp_path):
    from morphsim.theory.cones import cone
    from morphsim.theory.patterns import LCE, Circle
    from morphsim.pipeline.run import run_scene
    from morphsim.validation.references import cone_r_min, fit_cone_half_angle

    f = tmp_path / "circle.vtu"
    _tool("make_data_examples").circle_disc(str(f), edge=0.02)
    scene = parse_scene(_file_scene(f, output={"dir": str(tmp_path / "out"), "record": False}))
    res = run_scene(scene, out_dir=str(tmp_path / "out"), record=False)
    assert res.summary["converged"], res.summary["message"]
    assert "coarse" in res.summary["phases"]             # the coarse level meshes the file's boundary polygon
    X = res.assembly.model.X
    fit = fit_cone_half_angle(X, res.x, center=(0.0, 0.0), r_min=cone_r_min(0.01))
    exact = cone(Circle(), LCE(0.9)).half_angle
    assert abs(math.degrees(fit["half_angle"] - exact)) <= 0.05        # the bar; measured +0.014 deg


def test_cell_metric_stretches_and_director_agree(tmp_path, disc):
    """The same circle pattern given three ways -- director + the material's stretches, director + per-cell
    stretches, the metric components -- gives the same programmed lengths; each equals the LCE metric at
    the centroid (eq. 2.2), i.e. model.metric: centroid on the file's mesh is each cell's own metric."""
    from morphsim.pipeline.assemble import assemble
    from morphsim.theory.patterns import LCE, Circle, metric

    pts, T, C = disc
    psi = np.arctan2(C[:, 1], C[:, 0]) + np.pi / 2
    a = metric(Circle(), LCE(0.9), C)
    lp = np.full(len(T), 0.9)
    files = {"angle": {"director_angle": psi},
             "stretch": {"director_angle": psi, "lambda_par": lp, "lambda_perp": lp ** -0.5},
             "metric": {"a11": a[:, 0, 0], "a12": a[:, 0, 1], "a22": a[:, 1, 1]}}
    rest = {}
    for name, cells in files.items():
        _write(tmp_path / f"{name}.vtu", pts, T, cells)
        raw = _file_scene(tmp_path / f"{name}.vtu", model={"metric": "centroid"})
        if name != "angle":
            raw["material"] = {"kind": "passive", "thickness": 0.01}     # the file's data is the whole metric
        rest[name] = assemble(parse_scene(raw)).model.rest1
    e = pts[:, :2][np.roll(T, -1, axis=1)] - pts[:, :2][T]
    want = np.sqrt(np.einsum("mki,mij,mkj->mk", e, a, e))
    for name in files:
        assert np.max(np.abs(rest[name] - want)) < 1e-12, name


def test_shared_edges_take_the_mean_of_their_cells(tmp_path, disc):
    """model.metric edge (the default) on a file's mesh: every interior edge one length, the mean of the
    two cells' own lengths (morphsim.sim.programmed mode cells)."""
    from morphsim.pipeline.assemble import assemble

    pts, T, C = disc
    _write(tmp_path / "c.vtu", pts, T, {"director_angle": np.arctan2(C[:, 1], C[:, 0]) + np.pi / 2})
    own = assemble(parse_scene(_file_scene(tmp_path / "c.vtu", model={"metric": "centroid"}))).model.rest1
    asm = assemble(parse_scene(_file_scene(tmp_path / "c.vtu")))
    L, Tm = asm.model.rest1, asm.model.T
    a, b = Tm.reshape(-1), np.roll(Tm, -1, axis=1).reshape(-1)
    key = np.minimum(a, b) * len(pts) + np.maximum(a, b)
    for k in np.unique(key)[:200]:
        sel = np.nonzero(key == k)[0]
        assert np.ptp(L.reshape(-1)[sel]) == 0.0
        assert L.reshape(-1)[sel[0]] == pytest.approx(own.reshape(-1)[sel].mean(), rel=1e-14)


def test_grid_director_is_the_log_spiral_within_the_interpolation_bound():
    """scenes/data_grid_spiral.yaml: the bilinear interpolation of (cos 2psi, sin 2psi) on a grid of spacing
    h errs by at most h^2 / 8 |second derivatives| ~ h^2 / (8 r^2) x 4 (the factor 2 of 2psi, squared) in
    angle; at r >= 0.2 with h = 0.021: 1.4e-3 rad.  Its metric therefore matches kind log_spiral's."""
    from morphsim.scene.build import make_pattern

    scene = load_scene("scenes/data_grid_spiral.yaml")
    pat = make_pattern(scene.patterns["A"])
    rng = np.random.default_rng(3)
    r = rng.uniform(0.2, 1.0, 400)
    th = rng.uniform(-np.pi, np.pi, 400)
    P = np.stack([r * np.cos(th), r * np.sin(th)], -1)
    d = pat.angle(P) - (np.arctan2(P[:, 1], P[:, 0]) + 1.2)
    d = (d + np.pi / 2) % np.pi - np.pi / 2                               # n and -n are one director
    h = 2.1 / 100
    assert np.max(np.abs(d)) <= 4 * h * h / (8 * 0.2 ** 2)               # measured 9.4e-4
    assert pat.centers and np.allclose(pat.centers[0], 0)


def test_morphoshell_style_converter(tmp_path, disc):
    """tools/convert_morphoshell.py: per-cell angle (degrees here) and stretch under other names -> morphsim's
    cell data; lambda_perp = lambda^-nu."""
    from morphsim.io.data import read_cell_data

    pts, T, C = disc
    lam = 0.8 + 0.1 * C[:, 0]
    _write(tmp_path / "in.vtk", pts, T, {"dirAng": np.degrees(np.arctan2(C[:, 1], C[:, 0])), "lambda": lam})
    conv = _tool("convert_morphoshell")
    assert conv.main([str(tmp_path / "in.vtk"), str(tmp_path / "out.vtu"), "--angle", "dirAng", "--stretch", "lambda",
                      "--nu", "0.4", "--degrees"]) == 0
    d = read_cell_data(str(tmp_path / "out.vtu"), "mesh.file")
    assert np.allclose(d.cells["director_angle"], np.arctan2(C[:, 1], C[:, 0]), atol=1e-12)
    assert np.allclose(d.cells["lambda_perp"], lam ** -0.4, rtol=1e-12)
    assert conv.main([str(tmp_path / "in.vtk"), str(tmp_path / "o2.vtu"), "--angle", "theta", "--stretch", "lambda"]) == 2
    parse_scene(_file_scene(tmp_path / "out.vtu"))


# ----------------------------------------------------------------------------------------------
# errors
# ----------------------------------------------------------------------------------------------
def test_data_errors_name_the_key(tmp_path, disc):
    import meshio

    pts, T, C = disc
    psi = np.arctan2(C[:, 1], C[:, 0])
    _write(tmp_path / "ok.vtu", pts, T, {"director_angle": psi})
    _write(tmp_path / "names.vtu", pts, T, {"theta": psi, "stretch": psi})
    _write(tmp_path / "bent.vtu", np.c_[pts[:, :2], pts[:, 0] ** 2], T, {"director_angle": psi})
    _write(tmp_path / "shape.vtu", pts, T, {"director_angle": np.c_[psi, psi]})
    _write(tmp_path / "neg.vtu", pts, T, {"a11": -np.ones(len(T)), "a12": 0 * psi, "a22": np.ones(len(T))})
    meshio.write(str(tmp_path / "quad.vtu"), meshio.Mesh(pts[:4], [("quad", np.array([[0, 1, 2, 3]]))]))
    (tmp_path / "junk.vtu").write_text("not a mesh")
    np.save(tmp_path / "line.npy", np.zeros(5))
    cases = [
        (_file_scene(tmp_path / "missing.vtu"), r"mesh\.file = '.*missing\.vtu': file not found"),
        (_file_scene(tmp_path / "junk.vtu"), r"mesh\.file = '.*junk\.vtu': not a mesh file meshio can read"),
        (_file_scene(tmp_path / "names.vtu"),
         r"no programmed data among its cell data \(it has: stretch, theta\); allowed: director_angle \[with lambda_par"),
        (_file_scene(tmp_path / "bent.vtu"), r"points with z != 0.*allowed: the flat reference sheet"),
        (_file_scene(tmp_path / "shape.vtu"), r"cell data 'director_angle' has shape \(\d+, 2\); allowed: \(\d+,\)"),
        (_file_scene(tmp_path / "neg.vtu"), r"the metric of cell 0 is not positive definite"),
        (_file_scene(tmp_path / "quad.vtu"), r"holds cells of type 'quad'; allowed: triangle"),
        (_file_scene(tmp_path / "ok.vtu", domain={"disc": {"radius": 1.0}}), r"domain: not used with mesh\.file"),
        (dict(_file_scene(tmp_path / "ok.vtu"), mesh={"file": str(tmp_path / "ok.vtu"), "edge": 0.02}),
         r"mesh\.edge: not used with mesh\.file"),
        (_file_scene(tmp_path / "ok.vtu", material={"kind": "gel", "swelling": 1.1, "thickness": 0.01}),
         r"gives director angles only, so the region's material must be an LCE \(material\.kind is gel\)"),
        ({"name": "g", "material": {"lambda_par": 0.9, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
          "mesh": {"edge": 0.1}, "patterns": {"A": {"kind": "data", "file": str(tmp_path / "line.npy"),
                                                   "grid": {"x": [-1, 1], "y": [-1, 1]}}}},
         r"patterns\.A\.file = '.*line\.npy': expected a 2-D array of angles"),
        ({"name": "g", "material": {"lambda_par": 0.9, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
          "mesh": {"edge": 0.1}, "patterns": {"A": {"kind": "data", "file": "scenes/data/spiral_angle.npy"}}},
         r"patterns\.A\.grid: missing \(required for a sampled grid"),
        ({"name": "g", "material": {"lambda_par": 0.9, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
          "mesh": {"edge": 0.1}, "patterns": {"A": {"kind": "circle", "file": "x.vtu"}}},
         r"patterns\.A\.file: not used by kind 'circle'"),
    ]
    for raw, message in cases:
        with pytest.raises(SceneError, match=message):
            parse_scene(raw)


def test_a_sheet_beyond_the_data_exits_2_without_traceback(tmp_path):
    """The grid covers [-1.05, 1.05]^2; a disc of radius 1.2 reaches outside it: exit 2 naming the file's key."""
    import yaml

    raw = yaml.safe_load(open("scenes/data_grid_spiral.yaml"))
    raw["domain"] = {"disc": {"radius": 1.2}}
    raw["mesh"] = {"edge": 0.1}
    raw["patterns"]["A"]["file"] = os.path.join(ROOT, "scenes", "data", "spiral_angle.npy")
    f = tmp_path / "big.yaml"
    f.write_text(yaml.safe_dump(raw))
    r = subprocess.run([sys.executable, "-m", "morphsim", "scene", str(f), "--out", str(tmp_path / "o"), "--no-record"],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=ROOT))
    assert r.returncode == 2, r.stderr
    assert "patterns.A.file = " in r.stderr and "outside the grid x in [-1.05, 1.05]" in r.stderr
    assert "Traceback" not in r.stderr
