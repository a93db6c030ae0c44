"""Run outputs: ``final.vtu`` (meshio) and ``summary.json``.  No physics here."""
from __future__ import annotations

import json
import math
import os
from typing import Dict

import numpy as np

__all__ = ["write_vtu", "write_summary"]


def write_vtu(path: str, x: np.ndarray, X: np.ndarray, T: np.ndarray, cell_data: Dict[str, np.ndarray]):
    """Deformed mesh as VTU: points = deformed positions, point data ``reference`` = (X, Y, 0)."""
    import meshio

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ref = np.zeros((len(X), 3))
    ref[:, :2] = X
    cells = [("triangle", np.asarray(T, dtype=np.int64))]
    mesh = meshio.Mesh(points=np.asarray(x, dtype=np.float64), cells=cells, point_data={"reference": ref},
                       cell_data={k: [np.asarray(v)] for k, v in cell_data.items()})
    mesh.write(path)


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_summary(path: str, summary: dict):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(_clean(summary), fh, indent=2)
        fh.write("\n")
    os.replace(tmp, path)
