"""The second-order finish (morphsim/finish.py) and its hand-over from dynamic relaxation.

* On a small stitched scene (spirals.yaml, a log-spiral and a circle pattern across a traced interface,
  at edge 0.08) the default ``finish: newton`` reaches the residual target 1e-8 and the same state as
  ``finish: dynamic`` run to a tight force tolerance: same branch (tips up), energy not higher, shape
  within 1e-3 of the domain size after the best rigid alignment.
* The residual reported is the backend's own (the kernels' forces at the finished state agree with the
  NumPy terms to round-off).
* PCG against a direct solve on an SPD system; the factor's "not positive definite" signal.
"""
import json

import numpy as np
import pytest
import yaml

from morphsim.finish import Factor, NotPositiveDefinite, newton, pcg
from morphsim.run import run_scene
from morphsim.scene import parse_scene
from morphsim.terms import assembly
from morphsim.validate import shape_rms
from test_reference import random_config, random_model

SPIRALS = yaml.safe_load(open("scenes/spirals.yaml"))


def small_spirals(**solver):
    raw = json.loads(json.dumps(SPIRALS))
    raw["mesh"]["edge"] = 0.08
    raw["solver"].update(solver)
    raw["output"] = {"every": 200, "record": False, "vtu": False}
    return parse_scene(raw)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("finish")
    newton_run = run_scene(small_spirals(), out_dir=str(out / "newton"))
    # the dynamic reference, driven far below its default tolerance so that the two states are comparable
    dyn_run = run_scene(small_spirals(finish="dynamic", tol_force=1e-7, tol_kinetic=1e-14, max_steps=400000),
                        out_dir=str(out / "dynamic"))
    return newton_run, dyn_run


def test_newton_finish_reaches_the_target_residual(both):
    s = both[0].summary
    assert s["converged"], s["message"]
    assert s["residual"] <= 1e-8
    nw = s["phases"]["newton"]
    assert nw["iterations"] >= 1 and nw["reason"] == "converged"
    # the kernels' forces at the finished state give the same residual (round-off: the forces are sums of
    # element forces ~1e4 times larger than the residual force, relative round-off 1e-16 each)
    assert nw["backend_residual"] == pytest.approx(nw["residual"], rel=1e-3, abs=1e-10)
    assert s["phases"]["dynamic"]["steps"] < both[1].summary["steps"]


def test_newton_and_dynamic_reach_the_same_state(both):
    a, b = both
    ea = a.summary["stretch_energy"] + a.summary["bend_energy"]
    eb = b.summary["stretch_energy"] + b.summary["bend_energy"]
    assert b.summary["converged"], b.summary["message"]
    assert ea <= eb * (1 + 1e-3)
    X = a.assembly.model.X
    # tips: both centres of the scene up in both runs (the buckle: up branch)
    for c in a.assembly.centers:
        i = int(np.argmin(np.hypot(*(X - c).T)))
        for run in (a, b):
            zc = run.x[:, 2] - run.x[:, 2].mean()
            assert zc[i] > 0
    assert shape_rms(a.x, b.x, np.ones(len(X), bool)) < 1e-3 * 2.0      # domain size: the unit disc's diameter


def test_pcg_matches_a_direct_solve_and_flags_indefinite():
    model = random_model("springs")
    x = random_config(model)
    P = assembly.HessianPattern(model)
    data = P.data(x, 0.5, project=True)
    data[P.diag] += 1e-3 * np.abs(data).max()
    F = Factor(P, data)
    b = np.random.default_rng(0).standard_normal(P.n3)
    direct = F.solve(b)
    A = P.matrix(data)
    assert np.linalg.norm(A @ direct - b) <= 1e-8 * np.linalg.norm(b)
    d, k, status = pcg(A, b, lambda r: r / A.diagonal(), 1e-10, 5000)
    assert status == "ok"
    np.testing.assert_allclose(d, direct, atol=1e-6 * np.abs(direct).max())
    neg = -A
    _, _, status = pcg(neg, b, lambda r: r, 1e-10, 10)
    assert status == "indefinite"
    if F.name == "cholespy":
        with pytest.raises(NotPositiveDefinite):
            Factor(P, -data)


def test_newton_from_a_perturbed_minimum_returns_to_it(both):
    """A converged state plus a small random perturbation: Newton returns to the same energy (the
    quadratic phase: a handful of iterations) and the same positions up to a rigid motion."""
    run = both[0]
    model = run.assembly.model
    x0 = run.x
    rng = np.random.default_rng(4)
    xp = x0 + 1e-3 * rng.standard_normal(x0.shape)
    nr = newton(model, xp, 1.0)
    assert nr.converged, nr.message
    E0 = assembly.energy(model, x0, 1.0)
    assert nr.energy == pytest.approx(E0, rel=1e-6)
    assert shape_rms(nr.x, x0, np.ones(len(x0), bool)) < 1e-4
