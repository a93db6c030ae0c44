"""Per-region thickness, shear modulus and density (a pattern's own ``material.thickness`` / ``mu`` /
``density``; morphsim/pipeline/assemble.region_properties, morphsim/sim/model.build_model): each triangle's
springs and membrane scale with its ``mu h``, its mass with ``density h``, a hinge's weight with ``mu_e h_e^3``
(the means of its two triangles); the kernels agree with the NumPy terms; a sheet with a thick passive region
converges.  The scalings are the model's definitions (morphsim/sim/model.py), checked against a uniform sheet.
"""
import os

import numpy as np
import pytest

from morphsim.base.files import read_yaml
from morphsim.pipeline.assemble import assemble
from morphsim.scene.parse import parse_scene
from morphsim.sim.terms import assembly


def _active_passive(edge=0.05, passive=None, stretch="neo_hookean"):
    raw = read_yaml(os.path.join("scenes", "active_passive.yaml"), "scene")
    raw["mesh"] = {"edge": edge}
    raw["model"] = {"stretch": stretch}
    raw["output"] = {"every": 500, "record": False}
    if passive:
        raw["patterns"]["P"]["material"] = dict({"kind": "passive"}, **passive)
    return raw


@pytest.fixture(scope="module")
def pair():
    uniform = assemble(parse_scene(_active_passive()))
    thick = assemble(parse_scene(_active_passive(passive={"thickness": 0.02, "mu": 2.0, "density": 3.0})))
    return uniform, thick


def test_the_same_mesh_with_region_arrays(pair):
    u, t = pair
    assert np.array_equal(u.mesh.T, t.mesh.T) and u.model.tri_thickness is None
    P = np.asarray(t.mesh.region) == t.names.index("P")
    assert 0 < P.sum() < len(P)
    assert np.all(t.model.tri_thickness[P] == 0.02) and np.all(t.model.tri_thickness[~P] == 0.01)
    assert np.all(t.model.tri_mu[P] == 2.0) and np.all(t.model.tri_mu[~P] == 1.0)


def test_springs_membrane_mass_and_hinges_scale_with_the_region(pair):
    u, t = pair
    mu_u, mt = u.model, t.model
    P = np.asarray(t.mesh.region) == t.names.index("P")
    # membrane: mu h per triangle (2 x 2 in the passive region)
    ratio = mt.membrane_modulus() / mu_u.membrane_modulus()
    assert np.allclose(ratio[P], 4.0, rtol=1e-14) and np.allclose(ratio[~P], 1.0, rtol=1e-14)
    rs = mt.spring_c / mu_u.spring_c
    assert np.allclose(rs[P], 4.0, rtol=1e-14) and np.allclose(rs[~P], 1.0, rtol=1e-14)
    # neo-Hookean element energies at a random state: the same ratio
    rng = np.random.default_rng(0)
    x = np.c_[mu_u.X * 0.97, 0.01 * rng.standard_normal(len(mu_u.X))]
    eu = assembly.element_energies(mu_u, x, 1.0)["neo_hookean"]
    et = assembly.element_energies(mt, x, 1.0)["neo_hookean"]
    assert np.allclose(et[P], 4.0 * eu[P], rtol=1e-12) and np.allclose(et[~P], eu[~P], rtol=1e-12)
    # lumped mass: density h area / 3 per corner (3 x 2 in the passive region)
    corner_u = np.repeat(mu_u.density * mu_u.thickness * mu_u.area_ref / 3.0, 3)
    corner_t = np.repeat(np.where(P, 3.0 * 0.02, 1.0 * 0.01) * mu_u.area_ref / 3.0, 3)
    n = len(mu_u.X)
    assert np.allclose(mu_u.mass, np.bincount(mu_u.T.reshape(-1), corner_u, minlength=n), rtol=1e-13)
    assert np.allclose(mt.mass, np.bincount(mt.T.reshape(-1), corner_t, minlength=n), rtol=1e-13)
    # hinges at s = 0 (reference thickness): mu_e h_e^3 of the two triangles' means
    inP = P[mt.hinge_tris]
    both, border, none = inP.all(1), inP.any(1) & ~inP.all(1), ~inP.any(1)
    assert both.sum() and border.sum() and none.sum()
    rw = mt.hinge_w0 / mu_u.hinge_w0
    assert np.allclose(rw[both], 2.0 * 2.0 ** 3, rtol=1e-12)
    assert np.allclose(rw[border], 1.5 * 1.5 ** 3, rtol=1e-12)
    assert np.allclose(rw[none], 1.0, rtol=1e-12)


def test_a_region_of_the_sheets_own_values_changes_nothing():
    a = assemble(parse_scene(_active_passive(passive={"thickness": 0.01, "mu": 1.0})))
    assert a.model.tri_thickness is None and a.model.tri_mu is None


@pytest.mark.parametrize("backend", ["warp", "taichi"])
def test_the_kernels_agree_with_the_terms_on_regions(pair, backend):
    from morphsim.pipeline.run import make_backend

    t = pair[1]
    m = t.model
    be, _ = make_backend(m, dict(t.scene.solver, backend=backend, precision="f64"))
    rng = np.random.default_rng(3)
    x = np.c_[m.X * 0.95, 0.02 * rng.standard_normal(len(m.X))]
    be.set_state(x, np.zeros_like(x))
    f = be.forces(0.7)
    g = assembly.gradient(m, x, 0.7)
    # f64 kernels against the NumPy terms: round-off of the force sums (measured ~1e-15 relative)
    assert np.abs(f + g).max() <= 1e-10 * np.abs(g).max()
    es, eb = be.energies(0.7)
    assert es + eb == pytest.approx(assembly.energy(m, x, 0.7), rel=1e-11)


def test_a_sheet_with_a_thick_passive_region_converges(tmp_path):
    from morphsim.pipeline.run import run_scene

    res = run_scene(parse_scene(_active_passive(passive={"thickness": 0.03})), out_dir=str(tmp_path))
    assert res.summary["converged"] and res.summary["residual"] <= 1e-8
