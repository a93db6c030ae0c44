"""Scene -> interface curves -> conforming mesh -> programmed metric -> model, plus the initial shape.

Each stage is a plain function of the previous stage's data; nothing is compiled here.  Interface
tracing (SciPy's ODE integrator) is only imported when the scene has interfaces.
"""
from __future__ import annotations

import math

from dataclasses import dataclass, field, replace
from typing import Dict, List, Optional

import numpy as np

from morphsim.scene.parse import Scene
from morphsim.base.errors import SceneError
from morphsim.scene.build import make_domain, make_material, make_pattern
from morphsim.theory.bilayer import bilayer_forms

__all__ = ["Assembly", "assemble", "trace_scene_interfaces", "straight_into_centres", "centres_inside",
           "initial_shape", "choose_stretch", "median_edge", "programmed_ratio", "programmed_curvature", "SPRINGS_MIN_RATIO",
           "NEO_HOOKEAN_EDGE_OVER_H"]


@dataclass
class Assembly:
    scene: Scene
    domain: object
    material: object                      # the sheet's material (the top-level ``material``)
    patterns: Dict[str, object]
    names: List[str]                      # region index -> pattern name
    interfaces: List[object]              # traced Interface objects (reference plane)
    mesh: object
    programmed: object
    model: object
    centers: List[np.ndarray]             # pattern centres inside the domain (mesh vertices)
    timings: Dict[str, float] = field(default_factory=dict)
    warnings: List[str] = field(default_factory=list)   # set-up advice (logged and in summary.json)
    materials: Dict[str, object] = field(default_factory=dict)   # pattern name -> its region's material
    stretch_note: Optional[str] = None    # what model.stretch: auto chose and why (None: the scene named it)
    fit_note: str = ""                    # what mesh.fit did ("" where the mesh is as meshed)

    def material_of(self, name: str):
        """The material of pattern ``name``'s region (its own, or the sheet's)."""
        return self.materials.get(name, self.material)

    def region_pattern(self, region: int):
        return self.patterns[self.names[region]]

    def reference_centroids(self) -> np.ndarray:
        """(m, 2) the triangles' centroids in the reference plane."""
        return self.model.X[self.model.T].mean(axis=1)

    def outside_blunted(self) -> np.ndarray:
        """(m,) bool: triangles outside the blunted zones (ten thicknesses around the pattern centres and
        the traced interfaces), computed once per assembly (it depends on the reference sheet only)."""
        if getattr(self, "_outside", None) is None:
            from morphsim.sim.measures import blunted_mask

            self._outside = blunted_mask(self.reference_centroids(), self.centers, [itf.points for itf in self.interfaces],
                                         self.model.thickness)
        return self._outside

    def bar_zone(self, strain: np.ndarray, bar: float) -> dict:
        """The blunted zones that ``strain`` (m,) needs to meet ``bar`` (its p95 outside them): ``{"thicknesses":
        k, "assumed": BLUNTED_FACTOR, "searched": BAR_ZONE_MAX}``, ``k`` the zones' radius in thicknesses around the
        pattern centres and interfaces (:func:`morphsim.sim.measures.bar_zone_factor`; None: not within
        ``BAR_ZONE_MAX``, the largest radius searched)."""
        from morphsim.sim.measures import BAR_ZONE_MAX, BLUNTED_FACTOR, bar_zone_factor, feature_distance

        h = self.model.thickness
        d = feature_distance(self.reference_centroids(), self.centers, [itf.points for itf in self.interfaces], BAR_ZONE_MAX * h)
        return {"thicknesses": bar_zone_factor(strain, d, h, bar), "assumed": BLUNTED_FACTOR, "searched": BAR_ZONE_MAX}

    def evaluate(self, x: np.ndarray, s: float = 1.0) -> dict:
        """The state ``x`` (n, 3) at actuation ``s``: ``strain`` per triangle (RMS principal strain against
        the programmed metric), ``mask`` (:meth:`outside_blunted`) and ``summary`` (its statistics inside and
        outside the blunted zones, :func:`morphsim.sim.measures.strain_summary`)."""
        from morphsim.sim.measures import strain, strain_summary, triangle_metric

        model = self.model
        eps = strain(triangle_metric(x, model.T, model.Dinv), model.programmed_metric(s))
        mask = self.outside_blunted()
        return {"strain": eps, "mask": mask, "summary": strain_summary(eps, mask)}

    def interface_curves_3d(self, x: np.ndarray) -> List[np.ndarray]:
        """The traced interfaces on the deformed sheet ``x``: per curve, the mesh vertices on it in order."""
        from scipy.spatial import cKDTree

        out = []
        mesh = self.mesh
        for i, itf in enumerate(self.interfaces):
            ids = np.unique(mesh.interface_edges[np.asarray(mesh.curve_id) == i].reshape(-1))
            if len(ids) < 2:
                continue
            _, j = cKDTree(mesh.V[ids]).query(itf.points)
            seq = ids[j]
            seq = seq[np.concatenate([[True], seq[1:] != seq[:-1]])]
            out.append(x[seq])
        return out


def _continue_through_centres(itf, trace, centres, size, max_pieces=4):
    """An interface that stops ("lost") at a pattern centre is continued on the far side of the centre
    (same line, heading on), so that e.g. the x axis through two spiral centres is one curve."""
    pts = itf.points
    tol = 2e-3 * size
    for end in (1, 0):                          # forward end, then backward end
        for _ in range(max_pieces):
            reason = itf.reason if end == 1 else itf.start_reason
            if reason != "lost" or itf.closed:
                break
            tip = pts[-1] if end == 1 else pts[0]
            prev = pts[-4] if end == 1 else pts[3]
            near = [c for c in centres if np.linalg.norm(tip - c) < tol]
            if not near:
                break
            c = near[0]
            d = c - prev
            d = d / np.linalg.norm(d)
            start = c + 2 * tol * d
            try:
                more = trace(start, "forward", d)
            except ValueError:
                break
            piece = np.vstack([c[None], more.points])
            start_index = itf.start_index if end == 1 else itf.start_index + len(piece)
            pts = np.vstack([pts, piece]) if end == 1 else np.vstack([piece[::-1], pts])
            arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
            itf = type(itf)(points=pts, reason=more.reason if end == 1 else itf.reason,
                            start_reason=more.reason if end == 0 else itf.start_reason, family=itf.family,
                            length=float(arc[-1]), closed=False, s=arc - arc[start_index],
                            start_index=start_index)
    return itf


def straight_into_centres(points: np.ndarray, centres, radius: float, tol: Optional[float] = None) -> np.ndarray:
    """The polyline ``points`` with every run of samples within ``radius`` of a pattern centre that the
    curve passes through (or ends at, within ``tol``) replaced by the centre itself, so that the curve
    meets the centre along straight chords of length >= ``radius``.

    A traced interface into a centre keeps integrator samples down to ~1e-6 from it, where a log-spiral
    family still winds; the mesher would keep those corners and make edges far shorter than the mesh
    edge (and a tiny stable time step).  Curves that only pass near a centre (closest sample farther than
    ``tol``, default ``radius / 20``) are left alone.  Units: scene length.
    """
    pts = np.asarray(points, dtype=float)
    tol = radius / 20.0 if tol is None else tol
    for c in centres:
        c = np.asarray(c, dtype=float)
        d = np.linalg.norm(pts - c, axis=1)
        near = d < radius
        if not near.any():
            continue
        keep, i, n = [], 0, len(pts)
        while i < n:
            if not near[i]:
                keep.append(pts[i])
                i += 1
                continue
            j = i
            while j < n and near[j]:
                j += 1
            if d[i:j].min() <= tol:
                keep.append(c)                       # the run goes through (or ends at) the centre
            else:
                keep.extend(pts[i:j])
            i = j
        pts = np.asarray(keep)
    return pts


def trace_scene_interfaces(scene: Scene, domain, material, patterns) -> list:
    """Trace every interface of the scene through its ``through`` point, both ways to its ends (or, with
    ``towards``, only on the side heading towards that point), continuing through pattern centres.
    ``material``: one material for every pattern, or ``{pattern name: material}``."""
    if not scene.interfaces:
        return []
    from morphsim.theory.interface import trace_interface

    centres = [np.asarray(c, float) for p in patterns.values() for c in getattr(p, "centers", [])]
    size = domain.bbox_diag()
    out = []
    for i, spec in enumerate(scene.interfaces):
        a, b = spec.between

        pair = (material[a], material[b]) if isinstance(material, dict) else material

        def trace(start, direction="both", heading=None):
            return trace_interface(patterns[a], patterns[b], pair, start, spec.family, domain=domain,
                                   direction=direction, heading=heading)
        try:
            if spec.towards is not None:
                itf = trace(spec.through, "forward", np.subtract(spec.towards, spec.through))
            else:
                itf = trace(spec.through)
            itf = _continue_through_centres(itf, trace, centres, size)
        except ValueError as exc:
            raise SceneError(f"interfaces[{i}] ({a}-{b}, {spec.family} through {list(spec.through)}): {exc}") from None
        if len(itf.points) < 2:
            raise SceneError(f"interfaces[{i}]: the traced curve is empty; move interfaces[{i}].through")
        out.append(itf)
    return out


def initial_shape(X: np.ndarray, centers_signs, size: float, amplitude: float, width: float) -> np.ndarray:
    """Flat positions lifted by a Gaussian bump at each pattern centre: height ``sign * amplitude * size``,
    width ``width * size``.  Without centres in the domain, one upward bump at the domain's centroid."""
    x = np.zeros((len(X), 3))
    x[:, :2] = X
    if not centers_signs:
        centers_signs = [(X.mean(axis=0), 1.0)]
    w = width * size
    for c, sign in centers_signs:
        d2 = np.sum((X - np.asarray(c)) ** 2, axis=1)
        x[:, 2] += sign * amplitude * size * np.exp(-d2 / (w * w))
    return x


def centres_inside(patterns, names, domain) -> List[tuple]:
    """``(pattern name, centre)`` for every pattern centre inside the domain, in pattern order (a centre
    shared by two patterns appears once per pattern)."""
    return [(n, np.asarray(c, dtype=float)) for n in names for c in getattr(patterns[n], "centers", [])
            if domain.contains(np.asarray(c, dtype=float)[None])[0]]


def assemble(scene: Scene) -> Assembly:
    """Build everything the solver needs from a validated scene."""
    import time

    from morphsim.sim.programmed import programmed_lengths
    from morphsim.sim.model import build_model
    from morphsim.theory.patterns import metric

    timings = {}
    t = time.perf_counter()
    domain = make_domain(scene.domain)
    material = make_material(scene.material)
    materials = {name: make_material(spec.material or scene.material, spec.center)
                 for name, spec in scene.patterns.items()}
    patterns = {name: make_pattern(spec, materials[name]) for name, spec in scene.patterns.items()}
    names = list(patterns)
    interfaces = trace_scene_interfaces(scene, domain, materials, patterns)
    timings["trace_s"] = time.perf_counter() - t

    centers = []
    for _, c in centres_inside(patterns, names, domain):
        if not any(np.allclose(c, k) for k in centers):
            centers.append(c)

    t = time.perf_counter()
    # pattern centres are mesh vertices (a tip is a vertex, not inside a triangle); curves into a centre
    # end in a straight chord of one mesh edge
    curves = [straight_into_centres(itf.points, centers, scene.edge) for itf in interfaces]
    warnings: List[str] = []
    if scene.mesh_file is not None:            # the file's triangles, each with its own cell's data
        from morphsim.io.data import read_cell_data
        from morphsim.geometry.mesh import mesh_from_triangles

        data = read_cell_data(scene.mesh_file, "mesh.file")
        mesh = mesh_from_triangles(data.V, data.T)
    else:
        mesh = _mesh_with_region_seeds(scene, domain, curves, centers, names, warnings)
    bottoms = {n: make_pattern(spec.bottom, materials[n]) for n, spec in scene.patterns.items() if spec.bottom}
    region_metric = [(lambda p, pat=patterns[n], mat=materials[n]: metric(pat, mat, p)) if n not in bottoms else
                     (lambda p, pat=patterns[n], bot=bottoms[n], mat=materials[n]:
                      bilayer_forms(metric(pat, mat, p), metric(bot, mat, p), 1.0)[0]) for n in names]
    mesh, fit_note = fit_mesh(mesh, region_metric, scene.mesh_fit)
    timings["mesh_s"] = time.perf_counter() - t

    t = time.perf_counter()
    programmed = programmed_lengths(mesh, region_metric,
                                    mode=_metric_mode(scene),
                                    n_gauss=scene.model["gauss_points"])
    stretch, stretch_note = choose_stretch(scene.model["stretch"], programmed_ratio(mesh, programmed.rest1),
                                           median_edge(mesh) / scene.material.thickness)
    if stretch != scene.model["stretch"]:      # the scene as run: a coarse level and the outputs see the choice
        scene = replace(scene, model=dict(scene.model, stretch=stretch))
    model = build_model(mesh.V, mesh.T, programmed.rest1, scene.material.thickness, mu=scene.material.mu,
                        density=scene.material.density, stretch=stretch,
                        thickness_ratio=gel_thickness_ratio(mesh, [materials[n] for n in names]),
                        regions=region_properties(scene, mesh, names))
    bbar = programmed_curvature(scene, mesh, names, programmed.abar, patterns,
                                {n: (patterns[n], b, materials[n]) for n, b in bottoms.items()})
    if bbar is not None:
        from morphsim.sim.rest_angles import rest_angles

        model = replace(model, hinge_theta1=rest_angles(model.X, model.T, model.hinges, model.hinge_tris,
                                                        model.rest1, bbar))
    if scene.constraints or scene.loads is not None or scene.contact is not None:
        from morphsim.pipeline.loads import contact_fields, experiment_arrays

        f_ext, free = experiment_arrays(scene, mesh, model)
        model = replace(model, f_ext=f_ext, free=free)
        if scene.contact is not None:
            model = replace(model, **contact_fields(scene, mesh, model, f_ext))
        if scene.loads is not None and scene.loads.pressure:
            model = replace(model, pressure=float(scene.loads.pressure))
    timings["model_s"] = time.perf_counter() - t

    return Assembly(warnings=warnings + assembly_warnings(scene, model), scene=scene, domain=domain, material=material,
                    patterns=patterns, names=names, interfaces=interfaces, mesh=mesh, programmed=programmed,
                    model=model, centers=centers, timings=timings, materials=materials, stretch_note=stretch_note,
                    fit_note=fit_note)


def _metric_mode(scene: Scene) -> str:
    """``model.metric``; on a sheet read from ``mesh.file`` (piecewise-constant cell data) ``edge`` becomes
    ``cells`` (each shared edge the mean of its two cells' lengths) and ``centroid`` keeps each cell's own
    metric (:mod:`morphsim.sim.programmed`)."""
    mode = scene.model["metric"]
    return "cells" if scene.mesh_file is not None and mode == "edge" else mode


def programmed_curvature(scene: Scene, mesh, names, abar: np.ndarray, patterns=None,
                         bilayers=None) -> Optional[np.ndarray]:
    """The programmed second fundamental form per triangle, ``(m, 2, 2)`` in 1 / length (reference
    coordinates), from each region's ``patterns.<P>.curvature`` (``K``: ``K abar`` with ``abar`` the
    triangle's programmed metric; a tensor: itself; none: 0) or its bilayer (``bilayers``: name -> (top
    pattern, bottom pattern, material); :func:`morphsim.theory.bilayer.bilayer_forms` at the centroid, with
    the actuated thickness of the two volume-conserving halves), or None where no pattern gives one."""
    from morphsim.theory.patterns import metric

    bilayers = bilayers or {}
    specs = [scene.patterns[n].curvature for n in names]
    # a data pattern whose file carries curvature cells (b11, b12, b22): each triangle takes its cell's
    data = {n: patterns[n].data for n in names if patterns is not None and hasattr(patterns[n], "data")
            and patterns[n].data.has_curvature()}
    if all(c is None for c in specs) and not bilayers and not data:
        return None
    region = np.asarray(mesh.region)
    bbar = np.zeros((len(region), 2, 2))
    cents = np.asarray(mesh.V)[np.asarray(mesh.T)].mean(axis=1)
    for r, c in enumerate(specs):
        sel = region == r
        if names[r] in data and np.any(sel):
            bbar[sel] = data[names[r]].curvature(cents[sel])
            continue
        if names[r] in bilayers and np.any(sel):
            top, bot, mat = bilayers[names[r]]
            a_t, a_b = metric(top, mat, cents[sel]), metric(bot, mat, cents[sel])
            h0 = (scene.patterns[names[r]].material or scene.material).thickness
            h_act = 0.5 * h0 * (1 / np.sqrt(np.linalg.det(a_t)) + 1 / np.sqrt(np.linalg.det(a_b)))
            bbar[sel] = bilayer_forms(a_t, a_b, 1.0)[1] / h_act[:, None, None]
            continue
        if c is None or not np.any(sel):
            continue
        path = f"patterns.{names[r]}.curvature"
        vals = [_curvature_values(v, cents[sel], scene.patterns[names[r]].center, path) for v in c[1:]]
        if c[0] == "umbilic":
            bbar[sel] = vals[0][:, None, None] * np.asarray(abar)[sel]
        else:
            bbar[sel] = np.stack([np.stack([vals[0], vals[1]], -1), np.stack([vals[1], vals[2]], -1)], -2)
    return bbar


def _curvature_values(v, points, center, path) -> np.ndarray:
    """A curvature component at ``points``: a number, or an expression in x, y and r (from ``center``)."""
    if isinstance(v, str):
        from morphsim.scene.expressions import field_function

        return field_function(v, path, center)(points)
    return np.full(len(points), float(v))


#: mesh.fit auto flips the mesh's edges where the programmed metric makes triangles this many times thinner
#: (longest edge / height) than the flat mesh's thinnest: measured on tools/extreme.py's ellipse (edge
#: 0.04), lambda_par 0.3 made 1350 (of 3.3 flat; the stable step 6e-7, a ramp of 4.2e7 steps) and 0.45 made
#: 18; every shipped scene stays below 1.2 (the mildest contraction, lambda_par 0.9, 3.7 of 3.3)
FIT_ASPECT_RATIO = 3.0


def fit_mesh(mesh, region_metric, fit: str):
    """``(mesh, note)``: ``mesh``, or for ``mesh.fit: programmed`` (and ``auto`` where the programmed metric
    makes its triangles more than :data:`FIT_ASPECT_RATIO` times thinner than the flat ones) the mesh with its
    edges flipped to the programmed metric (:func:`morphsim.geometry.metric_flips.flip_to_metric`);
    ``note`` says what was done (empty where nothing)."""
    if fit == "reference":
        return mesh, ""
    from morphsim.geometry.metric_flips import flip_to_metric, programmed_aspects

    flat = [lambda p: np.broadcast_to(np.eye(2), (len(p), 2, 2))] * len(region_metric)
    a_prog = programmed_aspects(mesh.V, mesh.T, mesh.region, region_metric)
    a_flat = float(np.max(programmed_aspects(mesh.V, mesh.T, mesh.region, flat)))
    worst = float(np.max(a_prog[np.isfinite(a_prog)], initial=0.0))
    if fit == "auto" and not worst > FIT_ASPECT_RATIO * a_flat:
        return mesh, ""
    fitted, flips = flip_to_metric(mesh, region_metric)
    b = programmed_aspects(fitted.V, fitted.T, fitted.region, region_metric)
    return fitted, (f"mesh.fit: {flips} edges flipped to the programmed metric (thinnest programmed triangle "
                    f"{worst:.3g} -> {float(np.max(b[np.isfinite(b)], initial=0.0)):.3g}, edge / height; flat mesh "
                    f"{a_flat:.3g} -> {float(np.max(programmed_aspects(fitted.V, fitted.T, fitted.region, flat))):.3g})")



#: the sheet properties a pattern's own material may set for its region
REGION_PROPERTIES = ("thickness", "mu", "density")


def region_properties(scene, mesh, names) -> dict:
    """Per-triangle arrays ``{"thickness", "mu", "density"}`` (m,) for the properties some region's own
    material sets differently from the sheet's (``patterns.<P>.material.thickness`` ...); {} where none does."""
    region = np.asarray(mesh.region)
    out = {}
    for key in REGION_PROPERTIES:
        sheet = getattr(scene.material, key)
        vals = [getattr(scene.patterns[n].material or scene.material, key) for n in names]
        if all(v == sheet for v in vals):
            continue
        out[key] = np.asarray(vals, dtype=np.float64)[region]
    return out


def gel_thickness_ratio(mesh, region_materials) -> Optional[np.ndarray]:
    """Actuated over reference thickness per triangle, ``(m,)``, or None where no region is a gel.  A gel
    swells isotropically in 3D, so its thickness grows with the in-plane stretch ``lambda`` (taken at the
    centroid); elsewhere NaN: volume is conserved (LCE, passive), as :func:`morphsim.sim.model.build_model`
    assumes by default."""
    from morphsim.theory.patterns import Gel

    gels = [r for r, m in enumerate(region_materials) if isinstance(m, Gel)]
    if not gels:
        return None
    ratio = np.full(len(mesh.T), np.nan)
    cents = mesh.V[mesh.T].mean(axis=1)
    for r in gels:
        sel = np.asarray(mesh.region) == r
        if np.any(sel):
            ratio[sel] = region_materials[r].stretch(cents[sel])
    return ratio


#: a default region seed (the pattern's centre) on an interface (within the mesher's snap tolerance, where
#: meshing would fail) is moved to the first of SEED_DIRECTIONS points at SEED_STEP edges around the centre,
#: SEED_CLEARANCE edges or more off every curve, that gives a valid partition
SEED_CLEARANCE = 0.5
SEED_STEP = 2.0
SEED_DIRECTIONS = 12


def _user_names(message: str, names) -> str:
    """The mesher's message in the scene's terms: ``seeds[i]`` -> ``regions.<pattern>``, ``curves[j]`` ->
    ``interfaces[j]``."""
    import re

    message = re.sub(r"seeds\[(\d+)\]", lambda m: f"regions.{names[int(m.group(1))]}", message)
    return re.sub(r"curves\[(\d+)\]", lambda m: f"interfaces[{m.group(1)}]", message)


def _mesh_with_region_seeds(scene: Scene, domain, curves, centers, names, warnings: List[str]):
    """The conforming mesh with one region seed per pattern.  A seed the scene does not give (``regions:``)
    is the pattern's centre; where that lies on an interface (an interface through the centre) it is moved
    to a point near the centre off the curves, on the side that makes a valid partition (tried in turn),
    and a warning says where.  Mesher messages name the scene's keys."""
    from morphsim.geometry.mesh import SNAP, conforming_mesh
    from morphsim.geometry.polyline import closest_on_polyline

    seeds = [np.asarray(scene.regions[n], dtype=float) for n in names]
    given = set(scene.raw.get("regions") or {}) if scene.raw is not None else set(names)

    def on_curve(p, tol):
        return [j for j, c in enumerate(curves) if closest_on_polyline(p[None], c, radius=tol)[0][0] <= tol]

    def build(sd):
        mesh = conforming_mesh(domain, scene.edge, curves=curves, seeds=sd, min_angle=scene.min_angle, points=centers)
        if np.any(mesh.region < 0):
            bad = mesh.V[mesh.T[mesh.region < 0]].mean(axis=1)[0]
            raise SceneError(f"regions: {int(np.sum(mesh.region < 0))} triangles (e.g. near {np.round(bad, 3).tolist()}) "
                             "are reached by no region seed; add a seed under regions: for the pattern that fills them")
        return mesh

    for i, n in enumerate(names):
        hit = on_curve(seeds[i], SNAP * scene.edge) if n not in given else []
        if not hit:
            continue
        c = seeds[i]
        ang = 2 * np.pi * (np.arange(SEED_DIRECTIONS) + 0.5) / SEED_DIRECTIONS
        cands = c + SEED_STEP * scene.edge * np.stack([np.cos(ang), np.sin(ang)], -1)
        cands = [q for q in cands if domain.contains(q[None])[0] and not on_curve(q, SEED_CLEARANCE * scene.edge)]
        for q in cands:
            trial = list(seeds)
            trial[i] = q
            try:
                build(trial)
            except (ValueError, SceneError):
                continue
            seeds[i] = q
            warnings.append(f"regions.{n}: pattern {n}'s centre {np.round(c, 4).tolist()} lies on interfaces"
                            f"{hit}; its region seed was moved to {np.round(q, 4).tolist()} (set regions.{n} to choose)")
            break
        else:
            raise SceneError(f"regions.{n}: pattern {n}'s centre {np.round(c, 4).tolist()}, its default region seed, "
                             f"lies on interfaces{hit} and no point near it separates the regions; give regions: "
                             f"{{{n}: [x, y]}}, a point inside {n}'s region")
    try:
        return build(seeds)
    except ValueError as exc:
        raise SceneError(f"mesh: {_user_names(str(exc), names)}") from None


#: Below this programmed/reference edge-length ratio the spring (linear-in-length) membrane crumples in
#: the stability suite (lambda_par = 0.3; docs/stability.md) and ends above the strain bar where
#: neo-Hookean converges within it (issue 23: a circle pattern at lambda_par 0.4, h 0.003, p95 6.45e-3
#: with springs, 2.65e-3 neo-Hookean); ``model.stretch: auto`` takes neo-Hookean there
#: (``docs/extreme_stretch_auto.md``, ``python tools/extreme.py --lam 0.8 0.7 0.6 0.5 0.45 --h 0.005 --tag
#: _stretch_auto``, the off-centre spiral in an ellipse at edge 0.04, AMD EPYC: strain p95 springs /
#: neo-Hookean 2.8e-4 / 2.7e-4 at lambda_par 0.8, 6.3e-4 / 5.4e-4 at 0.7, 1.37e-3 / 1.36e-3 at 0.6 (springs
#: 2.2-2.8 s, neo-Hookean 4.2-4.5 s), 6.96e-3 / 4.79e-3 at 0.5, 1.77e-2 / 8.4e-3 at 0.45: the same above
#: 0.6 and springs faster; neo-Hookean closer to the metric below).
SPRINGS_MIN_RATIO = 0.6


def _reference_edges(mesh) -> np.ndarray:
    """(m, 3) the reference lengths of the mesh's triangle edges (local edge ``k``: ``T[t, k] -> T[t, (k + 1) % 3]``,
    as ``rest1``)."""
    V = np.asarray(mesh.V, dtype=float)[:, :2]
    T = np.asarray(mesh.T)
    return np.linalg.norm(V[np.roll(T, -1, axis=1)] - V[T], axis=-1)


def programmed_ratio(mesh, rest1: np.ndarray) -> float:
    """The smallest programmed over reference edge length over the mesh's triangle edges (``rest1`` (m, 3), as
    :func:`_reference_edges`): how strongly the programmed metric contracts."""
    return float(np.min(np.asarray(rest1) / _reference_edges(mesh)))


#: ``model.stretch: auto`` also takes neo-Hookean where the mesh's median edge is below this fraction of the
#: sheet's thickness: the mesh then resolves the blunted tips, whose in-plane compression (up to the cone's
#: angle deficit) lands on single springs.  Measured (AMD EPYC, 2 cores; docs/thin_sheets.md): the cone at
#: lambda_par 0.85, h 0.01 converges with springs at mesh.edge 0.005 and 0.0035 (median edges 0.47 h and
#: 0.33 h; 6 fine Newton iterations at 0.0035, 121.5 s, where neo-Hookean took 187.7 s); at mesh.edge 0.0028
#: (0.26 h, 1,007,932 triangles) the apex vertex's springs reach 0.68 of their length, the exact Hessian holds one
#: negative eigenvalue (-5.9e6 omega_b^2) there, and Newton did not converge in 1500 s; neo-Hookean converges
#: there in 9 fine iterations
NEO_HOOKEAN_EDGE_OVER_H = 0.3


def median_edge(mesh) -> float:
    """The median reference length of the mesh's triangle edges (each interior edge counted twice)."""
    return float(np.median(_reference_edges(mesh)))


def choose_stretch(asked: str, ratio: float, edge_over_h: float = math.inf) -> tuple:
    """``(stretch term name, note or None)``: ``model.stretch`` as asked, or for ``auto`` the spring membrane
    where the programmed edges keep ``SPRINGS_MIN_RATIO`` or more of their reference length and the mesh's
    median edge is ``NEO_HOOKEAN_EDGE_OVER_H`` of the thickness or more (``edge_over_h``; the default scenes,
    unchanged), neo-Hookean otherwise; the note says what ``auto`` chose and why."""
    from morphsim.scene.parse import STRETCH_AUTO

    if asked != STRETCH_AUTO:
        return asked, None
    if ratio < SPRINGS_MIN_RATIO:
        return "neo_hookean", (f"model.stretch: auto chose neo_hookean: programmed edges shrink to {ratio:.2f} of "
                               f"their reference length (< {SPRINGS_MIN_RATIO}), where springs crumple")
    if edge_over_h < NEO_HOOKEAN_EDGE_OVER_H:
        return "neo_hookean", (f"model.stretch: auto chose neo_hookean: the mesh edge is {edge_over_h:.2f} of the "
                               f"thickness (< {NEO_HOOKEAN_EDGE_OVER_H:g}), fine enough to resolve the blunted tips, whose compression "
                               f"springs do not carry")
    return "springs", (f"model.stretch: auto chose springs: programmed edges keep {ratio:.2f} or more of their "
                       f"reference length (>= {SPRINGS_MIN_RATIO}) and the mesh edge is {edge_over_h:.2g} of the "
                       f"thickness (>= {NEO_HOOKEAN_EDGE_OVER_H:g})")


def assembly_warnings(scene: Scene, model) -> List[str]:
    """Advice on a set-up that is valid but known to be risky."""
    out = []
    ratio = float(np.min(model.rest1 / model.rest0))
    if scene.model["stretch"] == "springs" and ratio < SPRINGS_MIN_RATIO:
        out.append(f"programmed edges shrink to {ratio:.2f} of their reference length (< {SPRINGS_MIN_RATIO}); "
                   "spring stretching tends to crumple at such contraction, consider model.stretch: neo_hookean")
    if model.pressure:
        from morphsim.pipeline.loads import boundary_vertices

        rim = boundary_vertices(np.asarray(model.T))
        loose = int(np.sum(model.free_dofs()[rim, 2] != 0.0))
        if loose:
            out.append(f"loads.pressure: {loose} of the {len(rim)} boundary vertices are free in z; there the load "
                       "is the enclosed volume's gradient, not the pressure on the sheet (it closes the volume "
                       "through the origin); hold the rim in z (constraints: [{clamp: boundary, fix: z}] or all) for "
                       "a blister or a pouch")
    return out


def scene_initial_shape(asm: Assembly) -> np.ndarray:
    """The scene's symmetry-breaking start: a bump per pattern centre inside the domain (for a pattern without
    one, at the centroid of the domain), signed by ``buckle``: up = +z, down, ``auto`` (the default where
    the pattern programs a curvature) the side that curvature bends to (the sign of its region's mean rest
    angle: a negative mean angle is a bowl, +z outside), none no bump (a flat start where every pattern
    says none)."""
    pats = asm.scene.patterns
    signs = {n: _buckle_sign(asm, n) for n in asm.names}
    cs = [(c, signs[n]) for n, c in centres_inside(asm.patterns, asm.names, asm.domain) if signs[n] != 0.0]
    size = float(np.max(np.ptp(asm.mesh.V, axis=0)))
    sv = asm.scene.solver
    if not cs:
        # no centre inside the domain: one bump at the domain's centroid, signed by the first pattern that has one
        sign = next((signs[n] for n in asm.names if signs[n] != 0.0), 0.0)
        amplitude = sv["initial_amplitude"] if sign != 0.0 else 0.0
        return initial_shape(asm.mesh.V, [(asm.mesh.V.mean(axis=0), sign or 1.0)], size, amplitude,
                             sv["initial_width"])
    return initial_shape(asm.mesh.V, cs, size, sv["initial_amplitude"], sv["initial_width"])


def _buckle_sign(asm: Assembly, name: str) -> float:
    """+1, -1 or 0 (no bump) for pattern ``name``'s ``buckle``."""
    b = asm.scene.patterns[name].buckle
    if b == "none":
        return 0.0
    if b != "auto":
        return 1.0 if b == "up" else -1.0
    th = asm.model.hinge_rest_angles(1.0)
    region = np.asarray(asm.mesh.region)[np.asarray(asm.model.hinge_tris)[:, 0]]
    sel = region == asm.names.index(name)
    mean = float(np.mean(th[sel])) if np.any(sel) else 0.0
    return -1.0 if mean < 0 else 1.0
