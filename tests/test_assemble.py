"""Assembly details: curves meet pattern centres along straight chords, centres are mesh vertices,
set-up warnings, and the step-limit message (stalled vs still falling)."""
import json
import math
import os

import numpy as np
import pytest
import yaml

from morphsim.base.errors import SceneError
from morphsim.pipeline.assemble import (NEO_HOOKEAN_EDGE_OVER_H, SPRINGS_MIN_RATIO, assemble, median_edge, assembly_warnings, choose_stretch, programmed_ratio,
                                        straight_into_centres)
from morphsim.scene.parse import load_scene, parse_scene
from morphsim.solvers.relax import auto_ramp_steps, max_steps_message, stalled
from morphsim.sim.scales import bending_period, stable_dt


def _log_spiral_into(c, beta=0.28, r0=0.5, r1=1e-6, n=4000):
    """A log-spiral arm at angle ``beta`` from the radius, from radius r0 down to r1 around ``c``."""
    r = np.geomspace(r0, r1, n)
    phi = np.log(r / r0) / math.tan(beta)
    return np.asarray(c) + np.c_[r * np.cos(phi), r * np.sin(phi)]


def test_spiral_end_into_a_centre_becomes_one_straight_chord():
    c = np.array([0.1, -0.2])
    p = _log_spiral_into(c)
    q = straight_into_centres(p, [c], radius=0.02)
    assert np.allclose(q[-1], c)
    d = np.linalg.norm(q[:-1] - c, axis=1)
    assert d.min() >= 0.02                      # nothing left inside the radius but the centre
    assert len(q) < len(p)
    assert np.array_equal(q[:-1], p[: len(q) - 1])   # the samples outside are kept exactly


def test_curve_through_a_centre_and_curve_passing_near_it():
    c = np.array([0.0, 0.0])
    t = np.linspace(-1, 1, 2001)
    through = np.c_[t, 0.3 * t ** 3]
    q = straight_into_centres(through, [c], radius=0.05)
    assert sum(np.allclose(v, c) for v in q) == 1
    assert np.sort(np.linalg.norm(q - c, axis=1))[1] >= 0.05
    near = np.c_[t, np.full_like(t, 0.01)]       # passes 0.01 from the centre: more than radius / 20
    assert np.array_equal(straight_into_centres(near, [c], radius=0.05), near)


def test_concentric_spirals_mesh_has_no_tiny_edges_and_the_centre_is_a_vertex():
    """The traced arm winds down to 1e-6 from the shared centre; before the chords the mesh had
    edges of 1e-4 there (stable step 6e-7, no convergence)."""
    scene = load_scene(os.path.join("scenes", "concentric_spirals.yaml"))
    asm = assemble(scene)
    m = asm.mesh
    E = np.vstack([m.T[:, [0, 1]], m.T[:, [1, 2]], m.T[:, [2, 0]]])
    L = np.linalg.norm(m.V[E[:, 0]] - m.V[E[:, 1]], axis=1)
    assert L.min() > scene.edge / 4
    assert len(asm.centers) == 1                 # both patterns share the centre: one vertex
    assert np.allclose(m.V[m.point_vertex[0]], asm.centers[0])


def _coarse_cone(lambda_par, stretch, thickness=None):
    raw = yaml.safe_load(open(os.path.join("scenes", "cone.yaml")))
    raw["mesh"]["edge"] = 0.1
    raw["material"]["lambda_par"] = lambda_par
    if thickness is not None:
        raw["material"]["thickness"] = thickness
    raw["model"] = {"stretch": stretch}
    return parse_scene(raw)


def test_strong_contraction_with_springs_warns():
    asm = assemble(_coarse_cone(0.3, "springs"))
    assert len(asm.warnings) == 1 and "neo_hookean" in asm.warnings[0]
    assert assembly_warnings(_coarse_cone(0.3, "neo_hookean"), asm.model) == []
    assert assemble(_coarse_cone(0.9, "springs")).warnings == []


def test_stretch_auto_takes_neo_hookean_under_strong_contraction_and_says_so():
    """``model.stretch: auto`` (the default): springs where the programmed edges keep SPRINGS_MIN_RATIO of
    their length, neo-Hookean below; the ratio is the programmed metric's (lambda_par for a circle
    pattern: its edges along the director shrink to lambda_par); an explicit choice is honoured."""
    raw = yaml.safe_load(open(os.path.join("scenes", "cone.yaml")))
    assert "model" not in raw and parse_scene(raw).model["stretch"] == "auto"
    strong, mild = assemble(_coarse_cone(0.4, "auto")), assemble(_coarse_cone(0.9, "auto"))
    assert strong.model.stretch == "neo_hookean" and strong.scene.model["stretch"] == "neo_hookean"
    assert mild.model.stretch == "springs" and mild.scene.model["stretch"] == "springs"
    # the mesh's edges are at all angles to the circles: the smallest ratio is close to lambda_par
    assert 0.4 <= programmed_ratio(strong.mesh, strong.programmed.rest1) < 0.41
    assert "neo_hookean" in strong.stretch_note and "0.40" in strong.stretch_note
    assert strong.warnings == []                       # nothing to advise: auto took the advice
    assert assemble(_coarse_cone(0.4, "springs")).model.stretch == "springs"
    assert assemble(_coarse_cone(0.4, "springs")).stretch_note is None
    assert choose_stretch("auto", SPRINGS_MIN_RATIO)[0] == "springs"
    assert choose_stretch("auto", np.nextafter(SPRINGS_MIN_RATIO, 0))[0] == "neo_hookean"
    # a mesh that resolves the blunted tips (median edge below 0.3 of the thickness): neo-Hookean; an explicit choice kept
    assert choose_stretch("auto", 0.85, NEO_HOOKEAN_EDGE_OVER_H)[0] == "springs"
    st, note = choose_stretch("auto", 0.85, np.nextafter(NEO_HOOKEAN_EDGE_OVER_H, 0))
    assert st == "neo_hookean" and "0.30 of the thickness" in note
    assert choose_stretch("springs", 0.85, 0.1) == ("springs", None)
    thick = assemble(_coarse_cone(0.9, "auto", thickness=0.35))          # edge 0.1: about 0.29 h
    assert thick.model.stretch == "neo_hookean" and "of the thickness" in thick.stretch_note
    assert median_edge(thick.mesh) / thick.model.thickness < NEO_HOOKEAN_EDGE_OVER_H
    with pytest.raises(SceneError, match="model.stretch = 'neo-hookean'.*auto"):
        parse_scene(dict(raw, model={"stretch": "neo-hookean"}))


def _history(res):
    return [{"step": i, "s": 1.0, "residual": r} for i, r in enumerate(res)]


def test_step_limit_message_tells_stalled_from_slow():
    falling = _history(np.geomspace(1.0, 1e-4, 40))
    flat = _history(list(np.geomspace(1.0, 1e-3, 20)) + [1.2e-3, 0.9e-3] * 10)
    assert stalled(falling) is None
    assert stalled(flat) is not None
    assert stalled(_history([1.0, 0.5])) is None            # too little history to judge
    assert "still falling" in max_steps_message(falling, 100, 1e-4, 1e-12, 1e-5, 1e-10)
    msg = max_steps_message(flat, 100, 1e-3, 1e-12, 1e-5, 1e-10)
    assert "stalled" in msg and "tol_force 1e-05" in msg


def test_auto_ramp_follows_the_slowest_bending_period():
    """ramp_steps: auto is RAMP_PERIODS bending periods (T ~ 1 / h) at the run's step, at least 2000."""
    thick = assemble(_coarse_cone(0.9, "springs"))
    raw = yaml.safe_load(open(os.path.join("scenes", "cone.yaml")))
    raw["mesh"]["edge"] = 0.1
    raw["material"]["thickness"] = 0.001
    thin = assemble(parse_scene(raw))
    assert thin.scene.solver["ramp_steps"] == "auto"
    assert bending_period(thin.model) == pytest.approx(10 * bending_period(thick.model), rel=1e-9)
    dt = 1.2 * stable_dt(thin.model)
    n = auto_ramp_steps(thin.model, dt)
    assert n == math.ceil(0.1 * bending_period(thin.model) / dt) and n > 2000
    assert auto_ramp_steps(thick.model, 1.0) == 2000             # floor


CIRCLE_UNIFORM = {"name": "cu", "material": {"lambda_par": 0.9, "thickness": 0.01}, "domain": {"disc": {"radius": 1.0}},
                  "mesh": {"edge": 0.05},
                  "patterns": {"A": {"kind": "circle", "center": [-0.5, 0.0]}, "B": {"kind": "uniform", "angle": 1.5707963}},
                  "interfaces": [{"between": ["A", "B"], "family": "bisector", "through": [0.0, 0.0]}]}


def test_a_default_seed_on_an_interface_steps_off_it_and_says_so():
    """B's default seed (its centre key, (0, 0)) lies on the interface traced through (0, 0): it is moved next
    to it, on the side that separates the regions, and the warning names the key to set."""
    from morphsim.scene.parse import load_scene

    asm = assemble(load_scene(json.loads(json.dumps(CIRCLE_UNIFORM))))
    assert len(asm.warnings) >= 1 and asm.warnings[0].startswith("regions.B: pattern B's centre [0.0, 0.0] lies on "
                                                                "interfaces[0]; its region seed was moved to")
    counts = np.bincount(asm.mesh.region, minlength=2)
    assert np.all(counts > 0.2 * len(asm.mesh.T)) and np.all(asm.mesh.region >= 0)
    # A's region holds A's centre, B's region the far side of the interface
    cents = asm.mesh.V[asm.mesh.T].mean(axis=1)
    assert asm.mesh.region[np.argmin(np.hypot(*(cents - [-0.5, 0.0]).T))] == 0
    assert asm.mesh.region[np.argmin(np.hypot(*(cents - [0.8, 0.0]).T))] == 1


def test_a_default_seed_that_cannot_step_off_names_the_regions_key():
    """A log-spiral interface that winds into B's centre and back leaves both sides near the centre in A's
    region: no nearby seed works, and the message names regions.B (not the mesher's seeds[1])."""
    from morphsim.base.errors import SceneError
    from morphsim.scene.parse import load_scene

    raw = yaml.safe_load(open("scenes/spiral_circle_bisector.yaml"))
    raw["patterns"] = {"A": {"kind": "circle", "center": [-0.45, 0.0]},
                       "B": {"kind": "log_spiral", "alpha": 1.309, "center": [0.45, 0.0]}}
    raw["interfaces"][0]["through"] = [0.6, 0.0]
    with pytest.raises(SceneError) as err:
        assemble(load_scene(raw))
    msg = str(err.value)
    assert msg.startswith("regions.B: pattern B's centre [0.45, 0.0], its default region seed, lies on interfaces[0]")
    assert "give regions: {B: [x, y]}" in msg and "seeds[" not in msg


def test_mesher_messages_name_the_scene_keys():
    from morphsim.base.errors import SceneError
    from morphsim.scene.parse import load_scene

    raw = json.loads(json.dumps(CIRCLE_UNIFORM))
    raw["regions"] = {"A": [-0.5, 0.3], "B": [-0.6, -0.2]}          # both on A's side
    with pytest.raises(SceneError) as err:
        assemble(load_scene(raw))
    msg = str(err.value)
    assert "regions.A = (-0.5, 0.3) and regions.B = (-0.6, -0.2) lie in the same region" in msg and "seeds[" not in msg
