"""The ParaView time series (``output.vtu_every``, morphsim/io/series.py) and the provenance of every output
(morphsim/scene/provenance.py: ``morphsim_version`` and ``scene_sha256`` in summary.json, in the field data
of final.vtu and of the series' frames, and in the Rerun recording's properties)."""
from __future__ import annotations

import json
import re

import meshio
import numpy as np
import pytest

import morphsim
from morphsim.base.errors import SceneError
from morphsim.io.output import field_text
from morphsim.io.series import read_pvd
from morphsim.pipeline.run import run_scene
from morphsim.scene.parse import parse_scene
from morphsim.scene.provenance import scene_sha256
from scene_helpers import SPIRALS, small_spirals

#: cell fields final.vtu has always had (the frames have whatever final.vtu has)
CELL_FIELDS = {"region", "director", "metric", "strain", "stretch_energy", "bend_energy", "blunted",
               "mean_curvature", "gaussian_curvature"}


def _run(tmp_path, **output):
    scene = small_spirals().with_overrides(output=dict({"vtu": True, "every": 100}, **output))
    return scene, run_scene(scene, out_dir=str(tmp_path))


def test_vtu_every_writes_a_series_paraview_reads(tmp_path):
    """Every 3rd recorded frame (output.every = 100 steps) of the ramp plus the final state: the .pvd lists
    them with increasing actuation levels s ending at 1, each frame a VTU meshio reads with the positions and
    cell fields of final.vtu, its own s and the run's provenance."""
    scene, res = _run(tmp_path, vtu_every=3)
    frames = read_pvd(tmp_path / "series.pvd")
    times = [t for t, _ in frames]
    ramp, stride = res.summary["ramp_steps"], 3 * 100
    expected = [k * stride / ramp for k in range(1, ramp // stride + 1) if k * stride < ramp] + [1.0]
    assert len(expected) >= 4
    assert times == pytest.approx(expected, abs=1e-12)
    assert all(b > a for a, b in zip(times, times[1:])) and times[-1] == 1.0
    assert res.summary["series"] == {"pvd": "series.pvd", "frames": len(frames)}
    final = meshio.read(tmp_path / "final.vtu")
    heights = []
    for t, f in frames:
        m = meshio.read(f)
        assert m.points.shape == final.points.shape and m.cells[0].data.shape == final.cells[0].data.shape
        assert set(m.cell_data) == set(final.cell_data) and CELL_FIELDS <= set(m.cell_data)
        assert float(m.field_data["s"][0]) == pytest.approx(t)
        assert field_text(m, "scene_sha256") == res.summary["scene_sha256"]
        heights.append(float(np.ptp(m.points[:, 2])))
        abar = res.assembly.model.programmed_metric(t)                       # the frame's fields are at its s
        assert np.allclose(m.cell_data["metric"][0], np.stack([abar[:, 0, 0], abar[:, 0, 1], abar[:, 1, 1]], -1))
    assert np.allclose(meshio.read(frames[-1][1]).points, final.points)      # the last frame is the final state
    assert heights[-1] > 3 * heights[0]                                      # the sheet rises along the ramp
    assert sorted(p.name for p in (tmp_path / "series").iterdir()) == sorted(re.sub(r".*/", "", f) for _, f in frames)


def test_a_coarse_ramps_frames_are_on_the_coarse_mesh(tmp_path):
    """With a coarse ramp (solver.coarse) the ramp's frames are the coarse sheet, the final one the scene's."""
    scene = small_spirals().with_overrides({"mesh.edge": 0.05, "solver.coarse": 0.1},
                                           output={"vtu": False, "vtu_every": 2})
    res = run_scene(scene, out_dir=str(tmp_path))
    assert "coarse" in res.summary["phases"]
    frames = read_pvd(tmp_path / "series.pvd")
    sizes = [len(meshio.read(f).points) for _, f in frames]
    assert sizes[-1] == res.assembly.model.n_vertices and set(sizes[:-1]) == {res.summary["phases"]["coarse"]["vertices"]}
    assert len(frames) >= 4 and [t for t, _ in frames][-1] == 1.0
    steps = [float(meshio.read(f).field_data["step"][0]) for _, f in frames]
    assert all(b > a for a, b in zip(steps, steps[1:]))


def test_the_default_run_writes_no_series(tmp_path):
    _, res = _run(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["final.vtu", "summary.json"]
    assert "series" not in res.summary


def test_a_staged_run_lists_each_stages_equilibrium(tmp_path):
    """With actuation [0.5, 1]: the frames' times increase, 0.5 (the first stage's equilibrium) among them,
    the last 1."""
    scene = small_spirals().with_overrides({"actuation": [0.5, 1.0]}, output={"vtu": False, "vtu_every": 4})
    res = run_scene(scene, out_dir=str(tmp_path))
    times = [t for t, _ in read_pvd(tmp_path / "series.pvd")]
    assert 0.5 in times and times[-1] == 1.0 and all(b > a for a, b in zip(times, times[1:]))
    assert len(times) >= 4 and res.summary["stages"][0]["s"] == 0.5
    assert not (tmp_path / "final.vtu").exists()                             # vtu: false, the series still written


@pytest.mark.parametrize("value", [0, -2, 1.5, "3", True])
def test_vtu_every_must_be_a_positive_integer(value):
    raw = json.loads(json.dumps(SPIRALS))
    raw["output"] = {"vtu_every": value}
    with pytest.raises(SceneError) as exc:
        parse_scene(raw)
    assert str(exc.value) == f"output.vtu_every = {value!r}: a positive integer"


# ----------------------------------------------------------------------------------------------
# provenance
# ----------------------------------------------------------------------------------------------
def test_summary_and_final_vtu_state_version_and_scene_hash(tmp_path):
    scene, res = _run(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["morphsim_version"] == morphsim.__version__
    assert re.fullmatch(r"[0-9a-f]{64}", summary["scene_sha256"]) and summary["scene_sha256"] == scene_sha256(scene)
    m = meshio.read(tmp_path / "final.vtu")
    assert field_text(m, "morphsim_version") == morphsim.__version__
    assert field_text(m, "scene_sha256") == summary["scene_sha256"]


def test_the_scene_hash_follows_overrides_and_defaults_not_the_output_folder():
    """An override changes the hash; writing a default out, the key order and output.dir do not."""
    base = small_spirals()
    h = scene_sha256(base)
    assert scene_sha256(base.with_overrides({"material.thickness": 0.011})) != h
    assert scene_sha256(base.with_overrides(solver={"backend": "taichi"})) != h
    assert scene_sha256(base.with_overrides(solver={"max_steps": base.solver["max_steps"]})) == h
    assert scene_sha256(base.with_overrides(output={"dir": "elsewhere"})) == h
    raw = dict(reversed(list(base.raw.items())))
    assert scene_sha256(parse_scene(raw)) == h


def test_the_recording_carries_the_provenance(tmp_path, monkeypatch):
    """rerun cannot read an .rrd back here: the property call is checked (name ``morphsim``, the summary's
    values), and the file holds the property's names."""
    import rerun as rr

    sent = []
    orig = rr.RecordingStream.send_property

    def spy(self, name, values):
        sent.append((name, {str(c.component_descriptor()): c.as_arrow_array().to_pylist()
                            for c in values.as_component_batches()}))
        return orig(self, name, values)

    monkeypatch.setattr(rr.RecordingStream, "send_property", spy)
    scene = small_spirals(record=True).with_overrides(output={"vtu": False})
    res = run_scene(scene, out_dir=str(tmp_path))
    assert sent == [("morphsim", {"morphsim_version": [morphsim.__version__],
                                  "scene_sha256": [res.summary["scene_sha256"]]})]
    data = (tmp_path / "recording.rrd").read_bytes()
    assert b"scene_sha256" in data and b"morphsim_version" in data
