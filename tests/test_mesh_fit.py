"""Meshes fit for the programmed metric (``mesh.fit``; morphsim/geometry/metric_flips.py,
morphsim/pipeline/assemble.fit_mesh): edge flips that keep every vertex, region and constrained edge and
take the slivers out of the programmed triangles, so that a strongly contracting LCE is not held to a tiny
explicit step by one triangle (issue 23)."""
import numpy as np
import pytest
import yaml

from morphsim.geometry.metric_flips import flip_to_metric, programmed_aspects
from morphsim.pipeline.assemble import assemble
from morphsim.scene.parse import parse_scene

EXTREME = "scenes/stability/extreme_nh_0.45.yaml"


def _extreme(lam, **mesh):
    raw = yaml.safe_load(open(EXTREME))
    raw["material"] = {"lambda_par": lam, "thickness": 0.002}
    raw["model"] = {}
    raw["mesh"].update(mesh)
    return raw


def _uniform(lam):
    lp, lq = lam, lam ** -0.5
    A = np.diag([lp ** 2, lq ** 2])
    return [lambda p: np.broadcast_to(A, (len(p), 2, 2))]


@pytest.fixture(scope="module")
def disc():
    from morphsim.geometry.domain import Disc
    from morphsim.geometry.mesh import conforming_mesh

    return conforming_mesh(Disc(1.0), 0.08)


def test_flips_keep_vertices_and_boundary_and_improve_the_worst_shape(disc):
    rm = _uniform(0.3)
    fitted, flips = flip_to_metric(disc, rm)
    assert flips > 0 and np.array_equal(fitted.V, disc.V) and len(fitted.T) == len(disc.T)
    assert np.all(fitted.areas > 0)                           # still a valid, anticlockwise reference mesh
    key = lambda E: set(map(tuple, np.sort(np.asarray(E), axis=1).tolist()))   # noqa: E731
    assert key(disc.boundary_edges) <= key(fitted.edges)     # the boundary is kept
    # every interior edge now passes the test: a second pass flips nothing
    assert flip_to_metric(fitted, rm)[1] == 0
    # the thinnest triangle (edge / height), the worse of flat and programmed: measured 16.3 -> 9.5 (a 6:1
    # metric; its points cannot make triangles good in both)
    iso = _uniform(1.0)

    def worst(M):
        return np.maximum(programmed_aspects(M.V, M.T, M.region, rm), programmed_aspects(M.V, M.T, M.region, iso))

    assert worst(fitted).max() < 0.7 * worst(disc).max()
    # an isotropic metric can only make the flat mesh's thinnest triangle better (mesh.fit: auto leaves such
    # a mesh alone: the test below)
    same, _ = flip_to_metric(disc, iso)
    assert worst(same).max() <= worst(disc).max()


def test_interfaces_and_regions_are_kept():
    raw = yaml.safe_load(open("scenes/lce_two_stretches.yaml"))
    raw["mesh"] = {"edge": 0.05, "fit": "programmed"}
    raw["material"]["lambda_par"] = 0.5
    raw["patterns"]["A"]["material"]["lambda_par"] = 0.45
    ref = assemble(parse_scene(dict(raw, mesh={"edge": 0.05, "fit": "reference"})))
    fit = assemble(parse_scene(raw))
    assert fit.fit_note.startswith("mesh.fit:") and ref.fit_note == ""
    assert np.array_equal(ref.mesh.V, fit.mesh.V)
    assert np.array_equal(ref.mesh.interface_edges, fit.mesh.interface_edges)
    assert np.array_equal(np.bincount(ref.mesh.region), np.bincount(fit.mesh.region))
    T, R = fit.mesh.T, fit.mesh.region
    for (u, v), (tl, tr) in zip(fit.mesh.interface_edges, fit.mesh.interface_tris):
        # the left triangle holds the directed edge u -> v, the right one v -> u, each in its own region
        assert any((T[tl][k], T[tl][(k + 1) % 3]) == (u, v) for k in range(3))
        assert any((T[tr][k], T[tr][(k + 1) % 3]) == (v, u) for k in range(3))
    old = {tuple(sorted(map(int, e))): (R0 := ref.mesh.region)[t] for e, t in zip(ref.mesh.interface_edges,
                                                                                   ref.mesh.interface_tris[:, 0])}
    for e, t in zip(fit.mesh.interface_edges, fit.mesh.interface_tris[:, 0]):
        assert R[t] == old[tuple(sorted(map(int, e)))]


def test_auto_fits_the_strong_contraction_and_leaves_the_mild_alone():
    from morphsim.sim.scales import sliver_aspects
    from morphsim.solvers.relax import auto_ramp_steps, max_dt

    hard = assemble(parse_scene(_extreme(0.3)))
    flat = assemble(parse_scene(_extreme(0.3, fit="reference")))
    assert hard.fit_note and not flat.fit_note
    # lambda_par 0.3: the thinnest programmed triangle 1350 -> 15 (measured), the ramp 4.2e7 -> 8.2e3 steps
    assert sliver_aspects(flat.model)[0] > 500 and sliver_aspects(hard.model)[0] < 50
    ramp = auto_ramp_steps(hard.model, max_dt(hard.model, hard.scene.solver))
    assert ramp < hard.scene.solver["max_steps"] < auto_ramp_steps(flat.model, max_dt(flat.model, flat.scene.solver))
    # a mild contraction (lambda_par 0.9) keeps its mesh
    assert assemble(parse_scene(_extreme(0.9))).fit_note == ""


def test_a_bad_fit_is_named():
    from morphsim.base.errors import SceneError

    with pytest.raises(SceneError, match=r"mesh.fit = 'always': allowed: auto, programmed, reference"):
        parse_scene(_extreme(0.3, fit="always"))
