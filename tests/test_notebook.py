"""Notebook support: docs/notebooks/getting_started.ipynb executed in a Jupyter kernel (nbclient, the venv's
ipykernel) shows the run in the embedded Rerun viewer; the viewer widget carries the recording's bytes;
RunResult.show() of a run made without a recording writes and shows a one-frame recording; to_dict."""
import importlib.metadata
import json
import os
import sys

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

from morphsim.io.notebook import recording_viewer, write_final_recording
from morphsim.pipeline.assemble import assemble, scene_initial_shape
from morphsim.pipeline.run import RunResult
from tests.scene_helpers import small_spirals

NOTEBOOK = os.path.join(os.path.dirname(__file__), "..", "docs", "notebooks", "getting_started.ipynb")
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def _this_python_kernel(tmp_path, monkeypatch) -> str:
    """A kernelspec running ipykernel in this interpreter (the venv's), found first on JUPYTER_PATH, so that
    a user's own ``python3`` kernelspec cannot point the notebook at another Python."""
    spec = tmp_path / "jupyter" / "kernels" / "morphsim-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "morphsim test", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    return "morphsim-test"


@pytest.mark.slow
def test_getting_started_notebook_embeds_the_viewer(tmp_path, monkeypatch):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    kernel = _this_python_kernel(tmp_path, monkeypatch)
    NotebookClient(nb, timeout=300, kernel_name=kernel, resources={"metadata": {"path": str(tmp_path)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    show = [c for c in code if c.source.strip() == "result.show()"]
    assert len(show) == 1
    views = [o["data"][WIDGET_VIEW] for o in show[0].outputs if WIDGET_VIEW in o.get("data", {})]
    assert len(views) == 1, show[0].outputs
    # the displayed widget is rerun_notebook's viewer of the installed rerun (its state is kept in the notebook)
    state = nb.metadata["widgets"]["application/vnd.jupyter.widget-state+json"]["state"][views[0]["model_id"]]
    assert state["state"]["_anywidget_id"] == "rerun_notebook.Viewer"
    version = importlib.metadata.version("rerun-sdk")
    assert importlib.metadata.version("rerun-notebook") == version
    assert state["state"]["_esm"].endswith(f"/version/{version}/notebook/widget.js")
    # the run converged in this interpreter, wrote its recording, and the strain figure was drawn
    text = "".join(o.get("text", "") for c in code for o in c.outputs if o["output_type"] == "stream")
    assert "converged: True" in text
    out = tmp_path / "out" / "getting_started"
    assert json.loads((out / "summary.json").read_text())["converged"] is True
    assert (out / "recording.rrd").stat().st_size > 10_000
    assert any("image/png" in o.get("data", {}) for c in code for o in c.outputs)


def test_viewer_carries_the_recording_bytes(tmp_path):
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.2]])
    T = np.array([[0, 1, 2], [1, 3, 2]])
    path = write_final_recording(str(tmp_path / "one.rrd"), "two_triangles", T, V, np.array([0.0, 0.01]))
    data = open(path, "rb").read()
    assert data[:4] == b"RRF2"                    # a Rerun file
    viewer = recording_viewer(path, height=300)
    assert viewer._height == 300 and viewer._width == "auto"
    # queued until a frontend reports the widget ready (rerun_notebook 0.41's Viewer._event_queue)
    assert viewer._event_queue == [({"type": "rrd"}, [data])]
    with pytest.raises(FileNotFoundError, match="record=True"):
        recording_viewer(str(tmp_path / "missing.rrd"))


def test_show_without_a_recording_writes_the_final_state(tmp_path, capsys):
    asm = assemble(small_spirals())
    x = scene_initial_shape(asm)
    res = RunResult(summary={"converged": False}, assembly=asm, x=x, solve=None, out_dir=str(tmp_path))
    assert res.show() is None
    assert (tmp_path / "final_state.rrd").stat().st_size > 1000
    d = res.to_dict()
    n, m = len(x), len(asm.model.T)
    assert d["x"].shape == (n, 3) and d["reference"].shape == (n, 2) and d["triangles"].shape == (m, 3)
    assert d["strain"].shape == (m,) and d["outside"].dtype == bool and d["region"].shape == (m,)
    assert sorted(d["patterns"]) == ["A", "B"] and d["summary"] == {"converged": False}
    assert set(np.unique(d["region"])) == {0, 1}
