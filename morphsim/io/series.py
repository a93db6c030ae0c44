"""A run's ParaView time series (``output.vtu_every: N``): a VTU of the sheet every N recorded frames of the
actuation ramp and relaxation (the frames of ``output.every`` steps), plus the final state, and a ``.pvd``
collection listing them with the actuation level ``s`` as time (0 flat, 1 the programmed metric; a staged
run's levels as the pipeline ramps through them).

Files, in the run's folder: ``series.pvd`` and ``series/frame_0000.vtu``, ``series/frame_0001.vtu``, ...;
every frame has the points, point data and cell fields of ``final.vtu`` (:func:`morphsim.io.output.write_vtu`)
on the mesh it was computed on (a coarse ramp's frames on the coarse mesh), and field data ``s``, ``step`` and
the run's provenance.  ParaView's time must increase, so a frame at an actuation level already written
(the settling and Newton iterations at full actuation repeat s = 1) is left out, and the final state
replaces a frame at its own level: the last time is the final level.  No solving here.
"""
from __future__ import annotations

import os
from typing import Dict, List, Optional, Tuple

import numpy as np

from morphsim.io.output import write_vtu

__all__ = ["Series", "read_pvd", "PVD_NAME", "FRAMES_DIR"]

PVD_NAME = "series.pvd"
FRAMES_DIR = "series"


class Series:
    """Frames of one run into ``folder`` (the run's output folder), one every ``every`` recorded frames;
    ``field_data``: plain values written into every frame (the provenance)."""

    def __init__(self, folder: str, every: int, field_data: Optional[Dict] = None):
        self.folder, self.every = folder, int(every)
        self.field_data = dict(field_data or {})
        self.frames: List[Tuple[float, str]] = []      # (s, file relative to folder), s increasing
        self._seen = 0
        self._index = 0
        frames = os.path.join(folder, FRAMES_DIR)
        if os.path.isdir(frames):                        # an earlier run's frames in this folder
            for f in os.listdir(frames):
                if f.startswith("frame_") and f.endswith(".vtu"):
                    os.remove(os.path.join(frames, f))

    def restart(self):
        """Forget every frame written so far (their files deleted): the run starts again (a coarse ramp that
        did not reach an equilibrium is ramped again on the scene's mesh)."""
        for _, rel in self.frames:
            os.remove(os.path.join(self.folder, rel))
        self.frames, self._seen, self._index = [], 0, 0

    def due(self, s: float) -> bool:
        """Count one recorded frame at actuation ``s``; whether it is one to write (every ``every``-th,
        above the last level written)."""
        self._seen += 1
        return self._seen % self.every == 0 and (not self.frames or s > self.frames[-1][0])

    def add(self, s: float, x: np.ndarray, X: np.ndarray, T: np.ndarray, cell_data: Dict[str, np.ndarray],
            step: Optional[int] = None) -> str:
        """Write a frame at actuation ``s`` (``x`` deformed positions, ``X`` reference vertices, ``T``
        triangles, ``cell_data`` as in ``final.vtu``); frames at a level >= ``s`` are dropped first (their
        files deleted).  Returns the frame's path."""
        while self.frames and self.frames[-1][0] >= s:       # the last ones: their numbers are taken again
            os.remove(os.path.join(self.folder, self.frames.pop()[1]))
            self._index -= 1
        rel = f"{FRAMES_DIR}/frame_{self._index:04d}.vtu"
        self._index += 1
        extra = dict(self.field_data, s=float(s), step=None if step is None else float(step))
        write_vtu(os.path.join(self.folder, rel), x, X, T, cell_data, field_data=extra)
        self.frames.append((float(s), rel))
        return os.path.join(self.folder, rel)

    def close(self, s: float, x: np.ndarray, X: np.ndarray, T: np.ndarray, cell_data: Dict[str, np.ndarray],
              step: Optional[int] = None) -> str:
        """Write the final state (at level ``s``) as the last frame and the ``.pvd``; returns its path."""
        self.add(s, x, X, T, cell_data, step)
        return self.write_pvd()

    def write_pvd(self) -> str:
        path = os.path.join(self.folder, PVD_NAME)
        rows = "\n".join(f'    <DataSet timestep="{s!r}" group="" part="0" file="{f}"/>' for s, f in self.frames)
        with open(path, "w", encoding="utf-8") as fh:
            fh.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                     f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")
        return path


def read_pvd(path: str) -> List[Tuple[float, str]]:
    """``[(time, absolute file), ...]`` of a ``.pvd`` collection, in its order."""
    import xml.etree.ElementTree as ET

    folder = os.path.dirname(os.path.abspath(path))
    return [(float(d.attrib["timestep"]), os.path.join(folder, d.attrib["file"]))
            for d in ET.parse(path).getroot().iter("DataSet")]
