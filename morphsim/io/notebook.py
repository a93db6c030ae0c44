"""A run's Rerun recording shown inline in Jupyter (``RunResult.show()``), and a one-frame recording of a
final state for runs made without one.

The viewer is the ``rerun_notebook`` widget (an anywidget holding Rerun's web viewer, the version of the
installed ``rerun-sdk``); the ``.rrd`` file is sent to it whole, as bytes, so it shows the run with its
own blueprint and both timelines (``step``, ``time``) and needs no server.  The widget's JavaScript comes
from ``app.rerun.io`` by default; offline, set ``RERUN_NOTEBOOK_ASSET=inline`` (rerun_notebook's switch)
before the first import.  Needs the ``notebook`` extra (``pip install -e ".[notebook]"``: rerun-notebook,
ipykernel); rerun_notebook is imported only when a viewer is asked for.
"""
from __future__ import annotations

import os
from typing import Optional, Union

import numpy as np

__all__ = ["recording_viewer", "show_recording", "write_final_recording", "DEFAULT_HEIGHT"]

#: the viewer's height in the notebook (pixels); the width is the cell's ("auto")
DEFAULT_HEIGHT = 540

Size = Union[int, str]


def _viewer_class():
    try:
        from rerun_notebook import Viewer
    except ModuleNotFoundError as e:                  # an optional extra, not a user error of a scene
        raise ModuleNotFoundError(f"{e.name} is not installed: the inline viewer needs the notebook extra, "
                                  f"pip install -e \".[notebook]\" (rerun-notebook, ipykernel)") from e
    return Viewer


def recording_viewer(path: str, width: Size = "auto", height: Size = DEFAULT_HEIGHT):
    """A ``rerun_notebook.Viewer`` widget holding the recording ``path`` (an ``.rrd`` file), not yet
    displayed: the file is queued as one message and delivered when the notebook's frontend reports the
    widget ready.  ``width`` / ``height`` in pixels, or ``"auto"`` (the cell's width; 16:9 for the height).
    A missing file raises ``FileNotFoundError`` naming it."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"recording = {path!r}: file not found (run with record=True, or "
                                f"output.record: true)")
    with open(path, "rb") as f:
        data = f.read()
    viewer = _viewer_class()(width=width, height=height)
    viewer.send_rrd(data)
    return viewer


def show_recording(path: str, width: Size = "auto", height: Size = DEFAULT_HEIGHT):
    """Display the recording ``path`` inline in the current notebook cell (``IPython.display``) and return
    the widget (its ``set_time_ctrl``, ``update_panel_states`` steer it from later cells)."""
    from IPython.display import display

    viewer = recording_viewer(path, width=width, height=height)
    display(viewer)
    return viewer


def write_final_recording(path: str, name: str, triangles: np.ndarray, x: np.ndarray,
                          strain_tri: Optional[np.ndarray], interfaces_3d=()) -> str:
    """Write a one-frame ``.rrd`` of a final state to ``path`` (for a run made without a recording): the
    sheet ``x`` (n, 3) on ``triangles`` (m, 3), coloured by the per-triangle strain ``strain_tri`` (m,;
    dimensionless, viridis from 0 to 0.01 as in a run's recording), the interface curves; step 0, time 0.
    Returns ``path``."""
    from morphsim.io.record import Recorder

    rec = Recorder(path, name, triangles)
    rec.log_frame(0, 0.0, x, strain_tri, {}, interfaces_3d)
    rec.close()
    return path
