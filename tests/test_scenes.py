"""The shipped scenes (scenes/*.yaml): every file parses and assembles; a fast subset is simulated on
coarse meshes (edge 0.05, thickness unchanged) and compared with the exact references
(``morphsim.validation.references``: the definitions of docs/validation.md).

Bounds are set from measurement (edge 0.05, the default backend, f64, Newton finish), with a margin of at
most x2 unless a comment at the assert says otherwise (values re-measured with the current solver and
``morphsim.validation.references``; earlier measurements in brackets):

* circle_hyperbolic: RMS distance to the closest two-cone isometry 0.0278 [0.0248] (the other placement
  of cone 2: 0.263);
* circle_elliptic: 0.0268 [0.0261] (the closest has the cap reflected, up2 = up1: a pointed tip, which
  the centre branches show as A's peak; the inverted cap: 0.096);
* flat_spirals_twinning: crease curvature L2-relative error against crease_gc 0.049 (strip and bins
  max(10 h, 3 edge) = 0.15, 11 bins used; [0.0705 with the strip of 5 edges and bins of 0.05 of the
  former tools/validate_scenes.py]; with eq. 4.5's printed sign of the xi' term: 1.01); total over the
  used bins -0.0277 rad measured, -0.0311 predicted;
* twisting_cone (run at edge 0.04, see below): RMS distance to the exact twisted two-cone isometry
  1.10e-3 [5.7e-4] (to the untwisted cone 0.028), half-angle error +0.011 deg;
* strain outside the blunted zones p95: 1.35e-3 - 1.61e-3 for these three (paper: <~ 0.003).

The RMS distance to the exact two-cone isometry does not shrink with the mesh (0.0248 at edge 0.05 and
at 0.02) nor with the thickness (0.026 at h = 0.02): the simulated sheet is another isometry (strain
p95 1.4e-3) of lower bending energy; started exactly on the analytic two-cone surface it relaxes to the
same distance.  Hence a bound of 0.04, not a convergence test.

The twisting cone runs at edge 0.04, not 0.05: in earlier measurements, with its centre as a mesh
vertex, the edge-0.05 mesh settled in a neighbouring near-isometric state (strain p95 3.7e-4,
distance to the exact twisted cone 3.9e-3 growing linearly with the radius), while edges 0.045 / 0.04 /
0.02 gave 7.6e-4 / 5.7e-4 / 4.6e-4.  Re-measured with the current solver: edges 0.05 / 0.045 / 0.04 give
8.3e-4 / 1.47e-3 / 1.10e-3 (Newton finish; 7.2e-4 at 0.04 with ``finish: dynamic``), strain p95 3.1e-4 -
3.5e-4: the near-isometric state the sheet lands in scatters by ~2x with the mesh and the finish, and
the half-angle error by 0.007 - 0.024 deg.  The whole file takes about 20 s on two cores.
"""
import glob
import os

import numpy as np
import pytest

from morphsim.validation.check_scenes import load
from morphsim.validation.references import centre_branches, twisted_cone_check, two_cone_check
from morphsim.validation.crease import crease_profiles

SCENES = sorted(glob.glob(os.path.join("scenes", "*.yaml")))
COARSE = 0.05
COARSE_EDGE = {"twisting_cone": 0.04}           # see the module docstring
#: scenes shipped coarser than edge 0.02, with the reason in their header
SHIPPED_EDGE = {"spiral_circle_bisector": 0.04}
#: scenes shipped thinner than h = 0.01 (curved programmed metrics: the strain outside the blunted zones
#: grows with the thickness, measured in their headers)
SHIPPED_THICKNESS = {"axisym_twinning": 0.005, "axisym_continuous": 0.005, "spirals_pm125_twinning": 0.005,
                     "gel_cap": 0.005, "lce_two_stretches": 0.005}


def test_the_scene_set_is_complete():
    names = {os.path.splitext(os.path.basename(p))[0] for p in SCENES}
    required = {"cone", "spirals", "twin_cones", "circle_hyperbolic", "circle_elliptic", "circle_continuous",
                "axisym_twinning", "axisym_continuous", "spiral_circle_bisector", "concentric_spirals",
                "spirals_continuous_circle", "spirals_identical_continuous", "flat_spirals_twinning",
                "spirals_pm125_twinning", "anticone_spirals", "anticone_spirals_complement", "twisting_cone",
                "three_circles", "active_passive"}
    assert required <= names, sorted(required - names)


@pytest.mark.parametrize("path", SCENES, ids=[os.path.basename(p) for p in SCENES])
def test_scene_parses_and_assembles(path):
    from morphsim.pipeline.assemble import assemble

    with open(path) as fh:
        head = [l for l in fh.read().splitlines() if l.startswith("#")]
    assert len(head) >= 3, "each scene starts with a header comment (figure, expected surface, branch)"
    scene = load(path)                                   # shipped resolution parses
    assert scene.name == os.path.splitext(os.path.basename(path))[0]
    if scene.mesh_file is None:                          # a sheet from mesh.file has the file's mesh
        assert scene.edge == SHIPPED_EDGE.get(scene.name, 0.02)
    assert scene.material.thickness == SHIPPED_THICKNESS.get(scene.name, 0.01)
    asm = assemble(load(path, edge=COARSE))
    mesh = asm.mesh
    assert len(mesh.T) > 1000
    # every triangle belongs to a pattern, every pattern has its own region (one component each)
    assert np.all(mesh.region >= 0)
    counts = np.bincount(mesh.region, minlength=len(asm.names))
    assert np.all(counts > 50), dict(zip(asm.names, counts))
    assert len(np.unique(mesh.component)) == len(asm.names)
    for itf in asm.interfaces:
        assert len(itf.points) >= 10 and itf.length > 0.5
    # every pattern centre inside the domain is a mesh vertex (a tip is a vertex, not inside a triangle)
    if scene.mesh_file is None:
        assert len(mesh.point_vertex) == len(asm.centers) and np.all(mesh.point_vertex >= 0)
        assert np.allclose(mesh.V[mesh.point_vertex], np.asarray(asm.centers).reshape(-1, 2))
    else:                                                # the file's mesh holds its centre as a vertex
        for c in asm.centers:
            assert np.min(np.hypot(*(mesh.V - c).T)) < 1e-12
    if asm.interfaces:
        # compatible interfaces: the programmed lengths of the two sides of every interface edge agree,
        # away from the centres (there the chords of a coarse mesh see the singular director); measured
        # max 5.1e-3 (spiral_circle_bisector), 1e-15 for straight interfaces
        im = asm.programmed.interface
        assert len(im.edges) > 10
        mid = mesh.V[im.edges].mean(axis=1)
        far = np.ones(len(mid), bool)
        for c in asm.centers:
            far &= np.hypot(*(mid - c).T) > 0.1
        assert im.relative[far].max() < 1e-2


@pytest.fixture(scope="module")
def coarse_runs(tmp_path_factory):
    from morphsim.pipeline.run import run_scene

    out = {}
    for name in ("circle_hyperbolic", "circle_elliptic", "flat_spirals_twinning", "twisting_cone"):
        d = tmp_path_factory.mktemp(name)
        scene = load(os.path.join("scenes", name + ".yaml"), edge=COARSE_EDGE.get(name, COARSE), out_dir=str(d))
        r = run_scene(scene, out_dir=str(d), record=False)
        asm, x = r.assembly, r.x
        out[name] = (r, {"asm": asm, "strain": asm.evaluate(x)["summary"]["outside"], "two_cone": two_cone_check(asm, x),
                         "twisted_cone": twisted_cone_check(asm, x), "crease": crease_profiles(asm, x),
                         "branches": {b.pattern: b for b in centre_branches(asm, x)}})
    return out


@pytest.mark.parametrize("name", ["circle_hyperbolic", "circle_elliptic", "flat_spirals_twinning", "twisting_cone"])
def test_coarse_run_converges_near_isometrically(coarse_runs, name):
    r, res = coarse_runs[name]
    assert r.summary["converged"], r.summary["message"]
    # the paper's supplement: <~ 0.003 away from tips and creases
    assert res["strain"]["p95"] <= 0.003
    assert res["strain"]["rms"] <= 0.003


def _relative(label):
    """``"up2=up1"`` or ``"up2=not up1"`` of a two_cone_candidates label such as ``1=A up1=True up2=False``."""
    _, up1, up2 = label.split()
    return "up2=up1" if up1.endswith("True") == up2.endswith("True") else "up2=not up1"


@pytest.mark.parametrize("name, bound, other", [("circle_hyperbolic", 0.04, 0.2), ("circle_elliptic", 0.04, 0.07)])
def test_two_circle_scenes_match_the_exact_isometry(coarse_runs, name, bound, other):
    _, res = coarse_runs[name]
    tc, br = res["two_cone"], res["branches"]
    assert tc.family == ("hyperbolic" if name == "circle_hyperbolic" else "elliptic")
    assert tc.shape_rms < bound
    # the closest candidate agrees with the tips the run shows (two routes to the branch): hyperbolic, cone
    # 2 placed like cone 1 iff both tips point the same way; elliptic, the cap reflected (up2 = up1) iff A's
    # tip is a peak (the inverted cap is a dimple)
    if name == "circle_hyperbolic":
        assert tc.relative == ("up2=up1" if br["A"].side == br["B"].side else "up2=not up1")
    else:
        assert br["A"].local != "flat" and tc.relative == ("up2=up1" if br["A"].local == "peak" else "up2=not up1")
    # the other placement of cone 2 is clearly a different surface (so the bound discriminates)
    others = [v["shape_rms"] for k, v in tc.candidates.items() if "shape_rms" in v and _relative(k) != tc.relative]
    assert others and min(others) > other
    # the start (buckle: up) selects A's tip up (the scenes' headers); on the elliptic scene B's centre is
    # covered by A (inside the ellipse), so it has no tip of its own
    assert br["A"].side == "up"
    if name == "circle_elliptic":
        assert br["B"].region == "A"
    else:
        assert br["B"].region == "B"


def test_flat_spiral_crease_curvature_matches_crease_gc(coarse_runs):
    _, res = coarse_runs["flat_spirals_twinning"]
    (c,) = res["crease"]
    assert c.side_agreement == 1.0 and {c.left, c.right} == {"A", "B"}
    # the side convention: crease_gc with the left pattern as pattern 1 equals eq. 4.9 along x = 0
    assert c.closed_form_max_rel < 1e-6
    # the used bins are those clear of the rim (unit disc: 1 - |y| > strip + bin/2; the tips at (+-0.4, 0)
    # are farther than 10 h + strip + bin/2 from x = 0): derived count
    P = np.asarray(res["asm"].interfaces[0].points)
    y_mid = np.interp(c.l, np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))], P[:, 1])
    assert c.bins_used == int(np.sum(1 - np.abs(y_mid) > c.strip + 0.5 * c.bin)) >= 8
    # measured angle deficits (per reference length) against crease_gc: L2-relative 0.049, x2
    assert c.l2_rel < 0.1
    # eq. 4.9: positive below the centres' axis, negative above (A, on the left, is the x < 0 spiral)
    meas, used = np.asarray(c.measured), np.asarray(c.used, bool)
    assert np.mean(meas[used & (y_mid < -0.2)]) > 0.2 and np.mean(meas[used & (y_mid > 0.2)]) < -0.2
    # the flat spirals carry no other curvature: the total over the used bins matches the prediction.  It is
    # a small difference of the two lobes (bin means +-0.8): measured -0.0277 rad against -0.0311 predicted
    # (discrepancy 0.0034); same sign, and within 0.01 (x3; < |predicted|, so a zero total fails)
    assert c.total_predicted < 0 and c.total_measured < 0
    assert abs(c.total_measured - c.total_predicted) < 0.01 < abs(c.total_predicted)
    # the sign of the xi' term: the paper's printed eq. 4.5 (-xi') does not describe the simulation
    assert c.paper_sign_l2_rel > 0.5


def test_twisting_cone_is_the_exact_twisted_cone(coarse_runs):
    _, res = coarse_runs["twisting_cone"]
    tc = res["twisted_cone"]
    assert tc.shape_rms < 1.4e-3                 # measured 1.10e-3 (edge 0.04; 7.2e-4 with finish: dynamic)
    assert tc.single_cone_rms > 0.015            # the twist jump across r = 0.5 is really there (0.028)
    # measured +0.011 deg (Newton finish); +0.024 with finish: dynamic, +0.007 / +0.010 at edges 0.045 /
    # 0.05: 0.05 is ~4x the default run's value and 2x the largest of that scatter
    assert abs(tc.half_angle_error_deg) < 0.05
    # the circular crease carries no concentrated curvature (all terms of eq. 4.5 vanish)
    (c,) = res["crease"]
    assert np.nanmax(np.abs(c.crease_gc_bin)) < 1e-9
    # the prediction is zero: absolute rms error of the measured deficits (rad / length), measured 2.55e-3, x2.4
    assert c.l2_rel is None and c.rms_abs < 0.006
