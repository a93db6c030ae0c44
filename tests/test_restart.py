"""Starting from an earlier result (morphsim/io/restart.py, ``morphsim scene --start``)."""
import json

import meshio
import numpy as np
import pytest
import yaml

from morphsim.cli import main
from morphsim.geometry.mesh import conforming_mesh
from morphsim.geometry.domain import Disc
from morphsim.io.output import write_vtu
from morphsim.base.errors import StartError
from morphsim.io.restart import interpolate_shape, read_start


def _write_affine(path, edge=0.2):
    m = conforming_mesh(Disc(1.0), edge)
    A = np.array([[0.9, 0.1], [-0.2, 1.1], [0.3, 0.05]])
    x = m.V @ A.T + np.array([0.1, -0.2, 0.5])
    write_vtu(str(path), x, m.V, m.T, {})
    return A


def test_interpolation_is_exact_for_an_affine_shape(tmp_path):
    """Linear interpolation on the old triangles reproduces an affine map to round-off inside them, and so
    does the linear extrapolation at points outside every old triangle (the finer mesh's boundary polygon
    bulges beyond the coarse one's)."""
    A = _write_affine(tmp_path / "old.vtu")
    st = read_start(str(tmp_path / "old.vtu"))
    new = conforming_mesh(Disc(1.0), 0.07)
    x, outside = interpolate_shape(st, new.V, 2.0)
    exact = new.V @ A.T + np.array([0.1, -0.2, 0.5])
    assert outside > 0
    np.testing.assert_allclose(x, exact, rtol=0, atol=1e-12)


def test_start_errors_name_the_option(tmp_path):
    with pytest.raises(StartError, match=r"--start = .*no such file"):
        read_start(str(tmp_path / "missing.vtu"))
    meshio.Mesh(np.zeros((3, 3)), [("triangle", np.array([[0, 1, 2]]))]).write(str(tmp_path / "plain.vtu"))
    with pytest.raises(StartError, match="not a morphsim result"):
        read_start(str(tmp_path / "plain.vtu"))
    _write_affine(tmp_path / "old.vtu")
    st = read_start(str(tmp_path / "old.vtu"))
    far = conforming_mesh(Disc(1.0, center=(5.0, 0.0)), 0.3).V
    with pytest.raises(StartError, match="another sheet"):
        interpolate_shape(st, far, 2.0)


def test_cli_start_from_a_coarse_result_converges_without_a_ramp(tmp_path):
    """spirals.yaml at edge 0.1, then at edge 0.07 from that result: no ramp (one dynamic step), the Newton
    finish reaches the residual target, and the energy is the flat start's at edge 0.07 (the same minimum:
    at residual 1e-8 the energy is within ~1e-12 relative of it; 1e-6 allowed)."""
    raw = yaml.safe_load(open("scenes/spirals.yaml"))
    raw["output"] = {"every": 200, "record": False, "vtu": True}
    paths = {}
    for edge in (0.1, 0.07):
        r = json.loads(json.dumps(raw))
        r["mesh"]["edge"] = edge
        paths[edge] = tmp_path / f"e{edge}.yaml"
        yaml.safe_dump(r, open(paths[edge], "w"))
    assert main(["scene", str(paths[0.1]), "--out", str(tmp_path / "coarse"), "--quiet"]) == 0
    assert main(["scene", str(paths[0.07]), "--out", str(tmp_path / "flat"), "--quiet"]) == 0
    rc = main(["scene", str(paths[0.07]), "--out", str(tmp_path / "fine"), "--quiet",
               "--start", str(tmp_path / "coarse" / "final.vtu")])
    s = json.load(open(tmp_path / "fine" / "summary.json"))
    f = json.load(open(tmp_path / "flat" / "summary.json"))
    assert rc == 0 and s["converged"] and s["residual"] <= 1e-8
    assert s["ramp_steps"] == 0 and s["phases"]["dynamic"]["steps"] == 1
    assert s["stretch_energy"] + s["bend_energy"] == pytest.approx(f["stretch_energy"] + f["bend_energy"], rel=1e-6)
    assert s["phases"]["newton"]["iterations"] < f["phases"]["newton"]["iterations"]
