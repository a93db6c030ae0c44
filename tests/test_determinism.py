"""The same mesh whatever the last bits of its inputs (issue 23, deterministic geometry).

Interfaces are traced by SciPy's Runge-Kutta steps, whose BLAS calls differ in their last bits from one BLAS
kernel (or CPU) to another: twisting_cone's traced circle differs by 5e-14 between OPENBLAS_CORETYPE Haswell
and SkylakeX on one machine, and before the mesher rounded its inputs 19 of the 29 shipped scenes meshed to a
different number of triangles (spirals: 19,706 / 19,742 / 19,790 under Haswell / SkylakeX / Sandybridge).
The mesher now rounds curves and points to a grid of 2^-14 to 2^-13 of the edge (``mesh.GRID_BITS``).
Switching the BLAS kernel needs a fresh process with the variable set (``tools/fingerprint.py`` does that for
every scene); this test needs no switch: it perturbs the scene's inputs in their last bits instead, which
changes the traced curve by about as much, and asks for the identical mesh."""
from __future__ import annotations

import hashlib
import math
import os

import numpy as np
import pytest

from morphsim.geometry import mesh as mesh_module
from morphsim.pipeline.assemble import assemble
from morphsim.scene.parse import load_scene


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _hash(mesh) -> str:
    h = hashlib.sha256()
    for a in (mesh.V, mesh.T, mesh.region, mesh.interface_edges, mesh.curve_id):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _pair():
    """twisting_cone as shipped, and with both spirals' alpha one ulp larger (a stitched scene: the circular
    twinning interface is traced, not given)."""
    scene = load_scene(os.path.join(ROOT, "scenes", "twisting_cone.yaml"))
    up = {f"patterns.{p}.alpha": math.nextafter(scene.patterns[p].alpha, math.inf) for p in ("A", "B")}
    return assemble(scene), assemble(scene.with_overrides(up))


def test_inputs_perturbed_in_their_last_bits_give_the_identical_mesh():
    a, b = _pair()
    pa, pb = a.interfaces[0].points, b.interfaces[0].points
    # the perturbation reaches the traced curve (as a BLAS kernel's round-off does) ...
    assert pa.shape == pb.shape and 0.0 < np.abs(pa - pb).max() < 1e-9
    # ... and not the mesh: vertices, triangles, regions and interface edges identical to the bit
    assert _hash(a.mesh) == _hash(b.mesh)


def test_without_the_grid_the_same_perturbation_changes_the_mesh(monkeypatch):
    """The check can fail: with a grid below the doubles' resolution (no rounding) the one-ulp perturbation
    gives another mesh, so the identical mesh above is the grid's doing."""
    monkeypatch.setattr(mesh_module, "GRID_BITS", 80)
    a, b = _pair()
    assert _hash(a.mesh) != _hash(b.mesh)


@pytest.mark.parametrize("edge", [0.0137, 0.02, 0.05, 1.0, 3.0])
def test_the_grid_is_a_power_of_two_well_below_the_snap_tolerance(edge):
    q = mesh_module.on_grid_spacing(edge)
    assert math.log2(q) == int(math.log2(q))                  # exact rounding: a power of two
    assert edge * 2.0 ** -(mesh_module.GRID_BITS + 1) < q <= edge * 2.0 ** -mesh_module.GRID_BITS
    assert q < mesh_module.SNAP * edge / 16                     # the snap / merge tolerance of the mesher
