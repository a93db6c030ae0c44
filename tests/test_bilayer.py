"""Bilayers (``patterns.<P>.bottom``, morphsim/theory/bilayer.py): the programmed fundamental forms of two
halves with their own programmed metrics, checked from first principles, and a bilayer strip that curls with
the derived curvature.

* The formula ``abar = (a_top + a_bottom) / 2``, ``bbar = 3 (a_bottom - a_top) / (4 h)`` against a direct
  least-squares fit of ``a - 2 z b`` to the layers' metric sampled through the thickness (independent
  integration), and against Timoshenko's bimetal strip (equal layers: ``kappa = 3 eps / (2 h)``).
* An LCE strip with the director along the strip on top and across it below (lambda_par 0.995) curls with
  ``kappa = bbar11 / abar11`` within 3 % (issue 19's target; measured 0.13 % for a strip of width 0.05, the
  narrow-strip limit; 1.6 % at width 0.1, where the frustrated transverse curvature bbar22 = -bbar11 costs
  stretching).
"""
import numpy as np
import pytest
import yaml

from morphsim.base.errors import SceneError
from morphsim.pipeline.run import run_scene
from morphsim.scene.parse import parse_scene
from morphsim.theory.bilayer import bilayer_forms


def test_the_forms_are_the_least_squares_fit_through_the_thickness():
    rng = np.random.default_rng(0)
    h = 0.03
    for _ in range(5):
        M = rng.normal(size=(2, 2, 2))
        a_top, a_bot = [np.eye(2) + 0.1 * (m + m.T) for m in M]
        z = (np.arange(4000) + 0.5) / 4000 * h - h / 2             # midpoint rule through the thickness
        target = np.where(z[:, None, None] > 0, a_top, a_bot)
        # fit a - 2 z b, entry by entry: columns [1, -2 z]
        A = np.c_[np.ones_like(z), -2 * z]
        coef = np.linalg.lstsq(A, target.reshape(len(z), 4), rcond=None)[0]
        abar, bbar = bilayer_forms(a_top, a_bot, h)
        # the midpoint rule is exact for the constant part, and its error for int z^2 is O(1 / N^2)
        np.testing.assert_allclose(coef[0].reshape(2, 2), abar, atol=1e-12)
        np.testing.assert_allclose(coef[1].reshape(2, 2), bbar, rtol=1e-6)


def test_timoshenko_bimetal_strip_of_equal_layers():
    h = 0.01
    for eps in (1e-3, 1e-4):
        abar, bbar = bilayer_forms(np.array([[(1 - eps) ** 2]]), np.array([[1.0]]), h)
        m = n = 1.0
        timoshenko = 6 * eps * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n) * (m ** 2 + 1 / (m * n))))
        assert timoshenko == pytest.approx(3 * eps / (2 * h))
        # the same to first order in eps: the difference is O(eps^2) relative to eps
        assert abs(bbar[0, 0] / abar[0, 0] / timoshenko - 1) <= 2 * eps
        assert bbar[0, 0] > 0                                         # the shorter top is the concave side


def _strip(width, edge, lam=0.995, h=0.01):
    return {"name": "bilayer_strip", "material": {"lambda_par": lam, "thickness": h},
            "domain": {"rectangle": {"width": 2.0, "height": width}}, "mesh": {"edge": edge},
            "patterns": {"A": {"kind": "uniform", "angle": 0.0, "bottom": {"kind": "uniform", "angle": np.pi / 2}}},
            "output": {"every": 500, "record": False}}


def test_a_bilayer_strip_curls_with_the_derived_curvature(tmp_path):
    lam, h = 0.995, 0.01
    res = run_scene(parse_scene(_strip(0.05, 0.005, lam, h)), out_dir=str(tmp_path))
    assert res.summary["converged"] and res.summary["strain"]["outside"]["p95"] <= 3e-3
    x = res.x
    c = np.linalg.lstsq(np.c_[x[:, 0], x[:, 2], np.ones(len(x))], -(x[:, 0] ** 2 + x[:, 2] ** 2), rcond=None)[0]
    xc, zc = -c[0] / 2, -c[1] / 2
    R = np.sqrt(xc ** 2 + zc ** 2 - c[2])
    lq = lam ** -0.5
    a_top, a_bot = np.diag([lam ** 2, lq ** 2]), np.diag([lq ** 2, lam ** 2])
    h_act = h / (lam * lq)                                           # each half keeps its volume
    abar, bbar = bilayer_forms(a_top, a_bot, h_act)
    kappa = bbar[0, 0] / abar[0, 0]                                  # along the strip, in actuated length
    assert abs(1 / R / kappa - 1) <= 0.03                            # measured 1.3e-3
    assert zc > 0                                                    # the top contracts along the strip


@pytest.mark.parametrize("extra,match", [
    ({"curvature": 1.0}, r"patterns.A.bottom: a bilayer programs its own curvature"),
    ({"bottom": {"kind": "uniform", "angle": 0.0, "material": {"lambda_par": 0.8}}},
     r"patterns.A.bottom.material: not used by a bilayer's bottom half"),
    ({"bottom": {"kind": "uniform"}}, r"patterns.A.bottom.angle: missing"),
])
def test_bad_bilayers_name_the_key(extra, match):
    raw = _strip(0.1, 0.02)
    raw["patterns"]["A"].update(extra)
    with pytest.raises(SceneError, match=match):
        parse_scene(raw)


def test_a_gel_has_no_director_for_a_bottom_half():
    raw = yaml.safe_load(open("scenes/gel_cap.yaml"))
    raw["patterns"]["cap"]["bottom"] = {"kind": "uniform", "angle": 0.0}
    with pytest.raises(SceneError, match=r"patterns.cap.bottom: a bilayer of director patterns needs an LCE"):
        parse_scene(raw)
