"""Rerun recording of a run: the sheet mesh (positions per frame, coloured by strain; its triangles logged
with the first frame and again when the mesh changes: a coarse ramp hands over to the scene's mesh), the
interface curves, and scalar series, streamed to an ``.rrd`` file with a default blueprint (3D view beside
the plots).  rerun is imported only when a recording is asked for.

Timelines: ``step`` (sequence) and ``time`` (simulated time, as a duration in the scene's time unit
sqrt(density / mu) * length).
"""
from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

__all__ = ["Recorder", "strain_colors"]

SCALARS = ("residual", "kinetic", "stretch_energy", "bend_energy", "strain_rms", "strain_p95", "s")


#: matplotlib's viridis sampled at 17 equally spaced points (``colormaps["viridis"](np.linspace(0, 1, 17))``);
#: linear interpolation between them is within 5.3 / 255 of the full map.  Tabulated so that a recording does
#: not import matplotlib (0.3 s of a 5 s run)
VIRIDIS_17 = np.array([
    [0.267, 0.0049, 0.3294], [0.2823, 0.095, 0.4173], [0.2788, 0.1755, 0.4834], [0.259, 0.2515, 0.5247],
    [0.2297, 0.3224, 0.5457], [0.1994, 0.3876, 0.5546], [0.1727, 0.4488, 0.5579], [0.149, 0.5081, 0.5572],
    [0.1276, 0.5669, 0.5506], [0.1206, 0.6258, 0.5335], [0.1579, 0.6838, 0.5017], [0.2461, 0.7389, 0.452],
    [0.3692, 0.7889, 0.3829], [0.516, 0.8312, 0.2943], [0.6785, 0.8637, 0.1895], [0.8456, 0.8873, 0.0997],
    [0.9932, 0.9062, 0.1439]])


def strain_colors(strain_per_vertex: np.ndarray, vmax: float = 0.01) -> np.ndarray:
    """RGBA uint8 colours, viridis from 0 to ``vmax`` (strain)."""
    q = np.clip(np.nan_to_num(strain_per_vertex) / vmax, 0.0, 1.0)
    knots = np.linspace(0.0, 1.0, len(VIRIDIS_17))
    rgb = np.stack([np.interp(q, knots, VIRIDIS_17[:, k]) for k in range(3)], axis=-1)
    return np.concatenate([np.round(rgb * 255), np.full((len(q), 1), 255)], axis=1).astype(np.uint8)


class Recorder:
    """Streams frames into ``path`` (an .rrd file).  Use as an observer: ``rec.log_frame(...)``."""

    def __init__(self, path: str, name: str, triangles: np.ndarray, interfaces_3d: Sequence[np.ndarray] = (),
                 reference: Optional[np.ndarray] = None, properties: Optional[dict] = None):
        """``properties``: plain values stored as the recording's property ``morphsim`` (the provenance:
        ``morphsim_version``, ``scene_sha256``); the recording's name is the scene's ``name``."""
        import rerun as rr
        import rerun.blueprint as rrb

        self.rr = rr
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        self.path = path
        self.rec = rr.RecordingStream(f"morphsim-{name}")       # no slash: rerun 0.41 wants an entry name
        blueprint = rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial3DView(origin="/world", name="sheet"),
                rrb.Vertical(
                    rrb.TimeSeriesView(origin="/plots/convergence", name="residual and kinetic energy"),
                    rrb.TimeSeriesView(origin="/plots/energy", name="energies"),
                    rrb.TimeSeriesView(origin="/plots/strain", name="strain"),
                ),
                column_shares=[3, 2],
            ),
            collapse_panels=True,
        )
        self.rec.save(path, default_blueprint=blueprint)
        self.rec.send_recording_name(name)
        if properties:
            self.rec.send_property("morphsim", rr.AnyValues(**properties))
        if reference is not None:
            self.rec.log("reference/plane", rr.Points2D(np.asarray(reference)[:, :2], radii=0.002), static=True)
        self.set_mesh(triangles)
        self.n_interfaces = len(interfaces_3d)

    def set_mesh(self, triangles: np.ndarray):
        """The triangles of the frames from the next one on (logged on the timeline with that frame, so
        the viewer shows each frame on its own mesh)."""
        self.T = np.asarray(triangles)
        self._new_mesh = True

    def log_frame(self, step: int, time: float, x: np.ndarray, strain_tri: Optional[np.ndarray],
                  scalars: dict, interfaces_3d: Sequence[np.ndarray] = ()):
        rr = self.rr
        self.rec.set_time("step", sequence=int(step))
        self.rec.set_time("time", duration=float(time))
        colors = None
        if strain_tri is not None:
            n = len(x)
            acc = np.bincount(self.T.reshape(-1), weights=np.repeat(strain_tri, 3), minlength=n)
            cnt = np.maximum(np.bincount(self.T.reshape(-1), minlength=n), 1)
            colors = strain_colors(acc / cnt)
        fields = {"triangle_indices": np.asarray(self.T, np.uint32)} if self._new_mesh else {}
        self._new_mesh = False
        self.rec.log("world/sheet", rr.Mesh3D.from_fields(vertex_positions=np.asarray(x, np.float32),
                                                          vertex_colors=colors, **fields))
        if interfaces_3d:
            self.rec.log("world/interfaces", rr.LineStrips3D([np.asarray(c, np.float32) for c in interfaces_3d],
                                                             radii=0.004, colors=[255, 60, 60]))
        groups = {"residual": "convergence", "kinetic": "convergence", "stretch_energy": "energy",
                  "bend_energy": "energy", "strain_rms": "strain", "strain_p95": "strain", "s": "convergence",
                  "slide_force_lower": "contact", "slide_force_upper": "contact", "slide_gap": "contact"}
        for k, v in scalars.items():
            if v is None or not np.isfinite(v):
                continue
            val = float(v)
            if k in ("residual", "kinetic"):
                val = float(np.log10(max(val, 1e-300)))
                k = f"log10_{k}"
            self.rec.log(f"plots/{groups.get(k.replace('log10_', ''), 'other')}/{k}", rr.Scalars(val))

    def close(self):
        self.rec.flush()
        self.rec.disconnect()
