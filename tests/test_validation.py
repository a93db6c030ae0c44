"""morphsim.validation.references on states whose answer is known without a simulation: exact isometries (the cone,
the twisted cone, every two-cone candidate) mapped onto coarse scene meshes, rigid motions and mirror
images of them, and flat sheets.  The simulated scenes themselves are checked in tests/test_scenes.py.

Tolerances are derived from the construction (exact maps: rounding) or set from the measured value (in the
comment at the assert) with a margin of at most x4.
"""
import json
import math
import os

import numpy as np
import pytest

from morphsim.validation import check_scenes
from morphsim.pipeline.assemble import assemble
from morphsim.theory.cones import cone
from morphsim.base.errors import SceneError
from morphsim.validation.sheet import ZERO_GC
from morphsim.validation.references import centre_branches, cone_check, cone_r_min, fit_cone_half_angle, outside_vertices, shape_rms, twisted_cone_check, two_cone_candidates, two_cone_check, vertex_regions
from morphsim.validation.crease import crease_bin_length, crease_error, crease_profile, crease_strip


def _asm(name, edge):
    return assemble(check_scenes.load(os.path.join("scenes", name + ".yaml"), edge=edge))


@pytest.fixture(scope="module")
def scenes():
    return {"cone": _asm("cone", 0.08), "circle_hyperbolic": _asm("circle_hyperbolic", 0.04),
            "circle_elliptic": _asm("circle_elliptic", 0.04), "twisting_cone": _asm("twisting_cone", 0.08),
            "flat_spirals_twinning": _asm("flat_spirals_twinning", 0.05)}


def _rotation(seed=0):
    q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
    return q if np.linalg.det(q) > 0 else -q


def _flat(asm):
    return np.concatenate([asm.model.X, np.zeros((asm.model.n_vertices, 1))], axis=1)


# ----------------------------------------------------------------------------------------------
# shape distance and cone fit
# ----------------------------------------------------------------------------------------------
def test_shape_rms_ignores_rigid_motions_and_the_mirror():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((300, 3))
    R = _rotation()
    assert shape_rms(x @ R.T + [0.3, -1.0, 2.0], x) < 1e-12
    mirrored = x * [1.0, 1.0, -1.0]
    assert shape_rms(mirrored @ R.T, x) < 1e-12
    # noise of rms sigma: the alignment can only lower it, by the ~6 of 900 degrees of freedom it fits
    noise = 1e-3 * rng.standard_normal(x.shape)
    sigma = float(np.sqrt(np.mean(np.sum(noise ** 2, axis=1))))
    assert 0.95 * sigma < shape_rms(x + noise, x) <= sigma * (1 + 1e-12)
    mask = np.arange(len(x)) < 100
    far = x.copy()
    far[~mask] += 5.0                        # vertices outside the mask do not count
    assert shape_rms(far, x, mask) < 1e-12


def test_cone_fit_and_check_on_the_exact_cone(scenes):
    asm = scenes["cone"]
    (pat,) = asm.patterns.values()
    exact = cone(pat, asm.material)
    X = asm.model.X
    x = exact.map(X) @ _rotation(2).T + [1.0, 2.0, 3.0]
    fit = fit_cone_half_angle(X, x, center=pat.center, r_min=0.2)
    # the rings of a coarse mesh (edge 0.08) are not exactly symmetric about the axis: measured 7.8e-5 rad, x4
    assert abs(fit["half_angle"] - exact.half_angle) < 3e-4
    c = cone_check(asm, x)
    assert c.r_min == cone_r_min(asm.model.thickness) == 0.2
    assert abs(c.half_angle_error_deg) < math.degrees(3e-4) and c.shape_rms < 1e-12
    assert abs(c.exact_deg - math.degrees(exact.half_angle)) < 1e-12
    # a sheet squashed along the axis by 10 % is another cone: the fit sees it
    squashed = exact.map(X) * [1.0, 1.0, 0.9]
    assert cone_check(asm, squashed).half_angle_error_deg > 1.0


def test_cone_r_min_starts_outside_the_blunted_tip():
    assert cone_r_min(0.01) == 0.2
    assert cone_r_min(0.03) == pytest.approx(0.36)
    assert cone_r_min(0.03) > 10 * 0.03


def test_twisted_cone_check_on_the_exact_twisted_cone(scenes):
    asm = scenes["twisting_cone"]
    r0 = float(np.hypot(*np.asarray(asm.scene.interfaces[0].through)))
    ca, cb = (cone(asm.patterns[n], asm.material, r0=r0) for n in asm.names)
    X = asm.model.X
    x = np.where((vertex_regions(asm) == 0)[:, None], ca.map(X), cb.map(X))
    t = twisted_cone_check(asm, x)
    assert t.shape_rms < 1e-12
    assert t.single_cone_rms > 0.01                  # the twist jump is visible to the other reference
    assert abs(t.half_angle_error_deg) < 1e-3        # coarse rings, as in the cone test above
    assert t.twist_b[0] == pytest.approx(-t.twist_b[1])


# ----------------------------------------------------------------------------------------------
# the two-cone reference: every candidate, the closest kept
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["circle_hyperbolic", "circle_elliptic"])
def test_two_cone_check_finds_the_candidate_the_state_was_made_of(scenes, name):
    asm = scenes[name]
    cands = two_cone_candidates(asm)
    assert len(cands) == 8                           # 2 assignments x 2 up1 x 2 up2
    valid = {k: iso for k, iso in cands.items() if not isinstance(iso, str)}
    assert len(valid) >= 4
    X = asm.model.X
    surfaces = 0
    for label, iso in valid.items():
        x = iso.map(X) @ _rotation(3).T + [0.5, 0.0, -1.0]
        chk = two_cone_check(asm, x)
        assert chk.candidates[label]["shape_rms"] < 1e-9
        assert chk.shape_rms < 1e-9
        assert chk.relative == ("up2=up1" if iso.up1 == iso.up2 else "up2=not up1")
        # a different embedding is far (so 'closest' decides): the other orientation of cone 2
        others = [v["shape_rms"] for k, v in chk.candidates.items() if "shape_rms" in v and v["shape_rms"] > 1e-6]
        surfaces += 1
        assert others and min(others) > 0.02
    assert surfaces == len(valid)


# ----------------------------------------------------------------------------------------------
# branches
# ----------------------------------------------------------------------------------------------
def test_centre_branches_read_the_tip_and_do_not_mind_a_tilt(scenes):
    asm = scenes["cone"]
    (pat,) = asm.patterns.values()
    up = cone(pat, asm.material).map(asm.model.X)
    (b,) = centre_branches(asm, up)
    assert (b.side, b.local, b.region) == ("up", "peak", "A") and b.height > 0.3
    (d,) = centre_branches(asm, up * [1.0, 1.0, -1.0])
    assert (d.side, d.local) == ("down", "pit") and d.height == pytest.approx(-b.height, rel=1e-12)
    tilted = up @ np.array([[1, 0, 0], [0, math.cos(0.5), -math.sin(0.5)], [0, math.sin(0.5), math.cos(0.5)]]).T
    (t,) = centre_branches(asm, tilted)
    assert (t.side, t.local) == ("up", "peak")
    assert t.height == pytest.approx(b.height, rel=1e-9) and t.local_height == pytest.approx(b.local_height, rel=1e-9)
    (f,) = centre_branches(asm, _flat(asm))
    assert f.local == "flat" and abs(f.height) < 1e-12


def test_centre_branches_name_covered_centres_and_interfaces(scenes):
    br = {b.pattern: b for b in centre_branches(scenes["circle_elliptic"], _flat(scenes["circle_elliptic"]))}
    assert br["B"].region == "A" and br["A"].region == "A"        # B's centre lies inside the ellipse (A)
    asm = assemble(check_scenes.load("scenes/three_circles.yaml", edge=0.08))
    kinds = [(b.pattern, b.region) for b in centre_branches(asm, _flat(asm))]
    assert ("junction", "interface") in kinds and len(kinds) == 4


# ----------------------------------------------------------------------------------------------
# the crease measurement
# ----------------------------------------------------------------------------------------------
def test_crease_definition_constants():
    assert crease_strip(0.01, 0.02) == pytest.approx(0.1) and crease_strip(0.005, 0.02) == pytest.approx(0.06)
    assert crease_bin_length(0.02) == pytest.approx(0.1) and crease_bin_length(0.05) == pytest.approx(0.15)


def test_crease_error_is_length_weighted():
    l2, rms, pred = crease_error([1.0, 2.0, 3.0, 9.0], [1.0, 1.0, 1.0, 1.0], [True, True, True, False], [1.0, 3.0, 1.0, 5.0])
    assert rms == pytest.approx(math.sqrt((0 + 3 * 1 + 1 * 4) / 5)) and pred == pytest.approx(1.0)
    assert l2 == pytest.approx(rms)
    small = crease_error([0.1, 0.2], [0.5 * ZERO_GC, 0.5 * ZERO_GC], [True, True], [1.0, 1.0])
    assert small[0] is None and small[1] > 0
    assert crease_error([1.0], [1.0], [False], [1.0])[0] is None


@pytest.mark.parametrize("name", ["circle_hyperbolic", "circle_elliptic"])
def test_crease_profile_of_an_exact_two_cone_surface(scenes, name):
    """The binned angle deficits of the exact isometry (mapped onto the mesh, edge 0.04) against
    crease_gc: an independent check of the measurement (sides, sign, bins, masks), no simulation
    involved.  Only the candidates that put each pattern's cone on its own region are isometries of the
    scene (on the elliptic scene the swapped assignment caps the ellipse with the wrong cone)."""
    asm = scenes[name]
    X = asm.model.X
    cents = X[asm.model.T].mean(axis=1)
    pattern_of = np.asarray(asm.names)[asm.mesh.region]
    checked = 0
    for label, iso in two_cone_candidates(asm).items():
        if isinstance(iso, str) or not np.all((iso.region_of(cents) == 1) == (pattern_of == label.split()[0][2:])):
            continue
        c = crease_profile(asm, iso.map(X), 0)
        assert c.kind == "twinning" and c.side_agreement == 1.0 and c.bins_used >= 10
        # measured 0.0050 - 0.0055 (the inscribed triangles of the cones), x4; with each interface vertex's
        # deficit put at its point instead of over its dual segment this was 0.076 - 0.105
        assert c.l2_rel < 0.02, label
        # totals: measured within 0.0026 rad (of -0.486 / ~0), x4
        assert abs(c.total_measured - c.total_predicted) < 0.01, label
        checked += 1
    assert checked >= 4


def test_crease_bins_keep_clear_of_the_tips_and_the_rim(scenes):
    """flat_spirals_twinning: interface x = 0 on the unit disc, centres at (+-0.4, 0); the used bins are
    exactly those whose midpoint y has 1 - |y| > strip + bin/2 and a distance to both centres above
    10 h + strip + bin/2 (geometry only: the state is flat)."""
    asm = scenes["flat_spirals_twinning"]
    c = crease_profile(asm, _flat(asm), 0)
    clear = c.strip + 0.5 * c.bin
    P = np.asarray(asm.interfaces[0].points)
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))]
    y = np.interp(c.l, arc, P[:, 1])
    expect = (1.0 - np.abs(y) > clear) & (np.hypot(0.4, y) > 10 * asm.model.thickness + clear)
    np.testing.assert_array_equal(np.asarray(c.used, bool), expect)
    assert c.bins_used == int(expect.sum()) >= 6
    assert np.all(np.abs(c.measured[c.used]) < 1e-12)            # a flat sheet has no deficits


# ----------------------------------------------------------------------------------------------
# the table's plumbing
# ----------------------------------------------------------------------------------------------
def test_outside_vertices_are_those_of_the_outside_triangles(scenes):
    asm = scenes["cone"]
    v = outside_vertices(asm)
    m = asm.outside_blunted()
    assert set(np.nonzero(v)[0]) == set(np.unique(asm.model.T[m]))
    assert not v[int(asm.mesh.point_vertex[0])]                       # the tip vertex is in the blunted zone


def test_analyse_record_is_json(scenes):
    asm = scenes["circle_hyperbolic"]
    iso = next(v for v in two_cone_candidates(asm).values() if not isinstance(v, str))
    res = check_scenes.analyse(asm, iso.map(asm.model.X))
    text = json.dumps(check_scenes.record_json(res))
    assert "two_cone" in res and "crease" in res and len(text) > 1000
    assert check_scenes.table_rows([res])[2].startswith("| circle_hyperbolic |")


def test_unknown_scene_is_bad_input(capsys):
    with pytest.raises(SceneError, match=r"scenes\[0\] = 'no_such_scene': no such scene"):
        check_scenes.scene_paths(["no_such_scene"], "scenes")
    from morphsim.cli import main

    assert main(["check-scenes", "no_such_scene", "--scenes-dir", "scenes"]) == 2
    assert "scenes[0] = 'no_such_scene'" in capsys.readouterr().err
    assert main(["check-scenes", "cone", "--edge", "-1"]) == 2
