"""Run the shipped scenes and compare them with what the paper (and morphsim's exact references) predict.

    python tools/validate_scenes.py                      # every scene in scenes/, shipped resolution
    python tools/validate_scenes.py twin_cones circle_elliptic --edge 0.05   # a quick, coarse look
    python tools/validate_scenes.py --reuse              # analyse out/<name>/final.vtu where present

Per scene it writes the run's outputs to ``out/<name>/`` (``final.vtu``, ``summary.json``; recording only
with ``--record``), and then ``docs/validation.md`` and ``docs/validation.json`` with, per scene:

* converged, steps, wall seconds, triangles; strain rms / p95 / max outside the blunted zones (the
  paper's supplement: <~ 0.003 away from tips and creases);
* the branch it landed on (multistable sheets): height of every pattern centre relative to the rim and
  whether it is a local peak or pit;
* single constant-alpha cones: fitted half-angle and its error, RMS distance to ``morphsim.cone().map``;
* two circle patterns across a hyperbolic / elliptic twinning interface: RMS distance to
  ``morphsim.two_cone_isometry`` (both placements of cone 2 tried, the smaller kept and named);
* every interface between two director patterns: the measured crease curvature profile (angle deficits
  binned along the interface, per reference length) against ``morphsim.crease_gc`` with the pattern on
  the LEFT of the traversal as pattern 1 (side read from the mesh), as an L2-relative error over the
  bins outside the blunted zones around the centres and the domain boundary.  The fig. 9 scenes are the
  ones the paper computes (eq. 4.9 / 4.10); for those a side-by-side PNG goes into ``docs/``.

Distances are in the scene's length unit (disc radius 1).  The analysis functions are imported by
``tools/gallery.py`` and ``tests/test_scenes.py``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import List, Optional

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

SCENES_DIR = os.path.join(ROOT, "scenes")
DOCS_DIR = os.path.join(ROOT, "docs")

#: scenes whose crease curvature the paper computes (fig. 9): a PNG each in docs/
FIG9 = ("flat_spirals_twinning", "spirals_pm125_twinning", "spirals_identical_continuous")
#: bin length along interfaces (scene unit) for the crease curvature profile
BIN = 0.05
#: a predicted crease curvature with rms below this (rad per unit length) counts as zero: the error is
#: then reported as an absolute rms, not relative
ZERO_GC = 0.05


# ----------------------------------------------------------------------------------------------
# scenes
# ----------------------------------------------------------------------------------------------
def scene_paths(names=None) -> List[str]:
    """Paths of the scene files (all of ``scenes/``, or those named: a name or a path)."""
    if not names:
        return sorted(os.path.join(SCENES_DIR, f) for f in os.listdir(SCENES_DIR) if f.endswith(".yaml"))
    out = []
    for n in names:
        p = n if os.path.isfile(n) else os.path.join(SCENES_DIR, n if n.endswith(".yaml") else n + ".yaml")
        if not os.path.isfile(p):
            raise SystemExit(f"validate_scenes: no scene {n!r} (looked for {p})")
        out.append(p)
    return out


def load(path: str, edge: Optional[float] = None, backend: Optional[str] = None, solver: Optional[dict] = None,
         out_dir: Optional[str] = None):
    """Load a scene file, optionally with a coarser ``mesh.edge``, another backend, solver settings and an
    output folder (the thickness and everything else unchanged)."""
    import yaml

    from morphsim.scene import parse_scene

    with open(path, "r", encoding="utf-8") as fh:
        raw = yaml.safe_load(fh)
    if edge is not None:
        raw["mesh"]["edge"] = float(edge)
    sv = dict(raw.get("solver") or {})
    if backend is not None:
        sv["backend"] = backend
    sv.update(solver or {})
    raw["solver"] = sv
    if out_dir is not None:
        raw.setdefault("output", {})
        raw["output"] = dict(raw["output"] or {}, dir=out_dir)
    return parse_scene(raw, path)


# ----------------------------------------------------------------------------------------------
# helpers on an assembled scene and a deformed state
# ----------------------------------------------------------------------------------------------
def vertex_outside_mask(asm, tri_mask) -> np.ndarray:
    """Vertices of the triangles outside the blunted zones (``Assembly.evaluate(...)["mask"]``)."""
    v = np.zeros(asm.model.n_vertices, bool)
    v[np.unique(asm.model.T[np.asarray(tri_mask, bool)])] = True
    return v


def vertex_regions(asm) -> np.ndarray:
    """Region index of each vertex (that of one triangle containing it; either side on an interface)."""
    reg = np.full(asm.model.n_vertices, -1, np.int64)
    T = asm.model.T
    for k in range(3):
        reg[T[:, k]] = asm.mesh.region
    return reg


def junctions(asm, tol: float = 1e-6) -> List[np.ndarray]:
    """Points where two or more interfaces end together (e.g. the common point of the rays of a
    multi-region pattern): they carry their own concentrated curvature (a tip of the junction)."""
    ends = [(i, np.asarray(itf.points[k], float)) for i, itf in enumerate(asm.interfaces)
            if not getattr(itf, "closed", False) for k in (0, -1)]
    out = []
    for a in range(len(ends)):
        for b in range(a + 1, len(ends)):
            if ends[a][0] != ends[b][0] and np.linalg.norm(ends[a][1] - ends[b][1]) < tol:
                p = ends[a][1]
                if not any(np.linalg.norm(p - q) < tol for q in out) and asm.domain.level(p[None])[0] > tol:
                    out.append(p)
    return out


def centre_branches(asm, x) -> List[dict]:
    """For every pattern centre inside the domain, and every junction of interfaces: its height relative to
    the rim (mean z of the boundary vertices), and whether it is a local peak or pit (z at the point vs the
    mean z of the vertices at reference distance 0.1-0.2 of it, i.e. just outside the blunted tip).
    ``region`` names the pattern whose region contains the centre (a centre covered by another pattern has
    no tip of its own), or "interface" for a centre on an interface (within 1.5 edges) and a junction."""
    X = asm.model.X
    bnd = np.unique(asm.mesh.boundary_edges.reshape(-1)) if len(asm.mesh.boundary_edges) else np.arange(0)
    rim = float(np.mean(x[bnd, 2])) if len(bnd) else float(np.mean(x[:, 2]))
    size = float(np.max(np.ptp(X, axis=0)))
    out = []
    cents = X[asm.model.T].mean(axis=1)
    points = [(name, c) for name in asm.names for c in getattr(asm.patterns[name], "centers", [])]
    points += [("junction", j) for j in junctions(asm)]
    for name, c in points:
        c = np.asarray(c, float)
        if not asm.domain.contains(c[None])[0]:
            continue
        d = np.hypot(*(X - c).T)
        i = int(np.argmin(d))
        ring = (d > 0.1 * size / 2) & (d < 0.2 * size / 2)
        zc = float(x[i, 2])
        local = zc - float(np.mean(x[ring, 2])) if np.any(ring) else float("nan")
        t = int(np.argmin(np.hypot(*(cents - c).T)))
        on = name == "junction" or any(np.min(np.hypot(*(np.asarray(itf.points) - c).T)) < 1.5 * asm.scene.edge
                                       for itf in asm.interfaces)
        out.append({"pattern": name, "center": c.tolist(),
                    "region": "interface" if on else asm.names[int(asm.mesh.region[t])],
                    "z_rel_rim": zc - rim, "side": "up" if zc > rim else "down",
                    "local": "peak" if local > 0 else "pit", "z_rel_ring": local})
    return out


def _lce_director(pattern) -> bool:
    from morphsim.patterns import Passive

    return not isinstance(pattern, Passive)


def cone_check(asm, x, vmask) -> Optional[dict]:
    """Single constant-alpha pattern, no interfaces: fitted half-angle vs ``cone()``, RMS to ``cone().map``."""
    from morphsim.cones import cone
    from morphsim.patterns import LogSpiral
    from morphsim.validate import fit_cone_half_angle, shape_rms

    if len(asm.names) != 1 or asm.interfaces:
        return None
    pat = asm.patterns[asm.names[0]]
    if not isinstance(pat, LogSpiral):
        return None
    exact = cone(pat, asm.material)
    if exact.kind != "cone":
        return None
    X = asm.model.X
    fit = fit_cone_half_angle(X, x, center=pat.center, r_min=0.2)
    return {"half_angle_deg": math.degrees(fit["half_angle"]), "exact_deg": math.degrees(exact.half_angle),
            "half_angle_error_deg": math.degrees(fit["half_angle"] - exact.half_angle),
            "shape_rms": shape_rms(x, exact.map(X), vmask)}


def two_cone_check(asm, x, vmask) -> Optional[dict]:
    """Two circle patterns across one hyperbolic (orthogonal) or elliptic (bisector) twinning interface:
    RMS distance (after the best rigid alignment, mirror tried) to ``two_cone_isometry``, both placements
    of cone 2 (``up2`` = ``up1`` or not) tried; each vertex mapped with the cone of its own region."""
    from morphsim.cones import two_cone_isometry
    from morphsim.patterns import Circle
    from morphsim.validate import shape_rms

    sc = asm.scene
    if len(asm.names) != 2 or len(sc.interfaces) != 1:
        return None
    spec = sc.interfaces[0]
    if spec.family not in ("orthogonal", "bisector") or not all(isinstance(asm.patterns[n], Circle) for n in asm.names):
        return None
    family = "hyperbolic" if spec.family == "orthogonal" else "elliptic"
    X = asm.model.X
    vreg = vertex_regions(asm)
    n1, n2 = asm.names
    if family == "elliptic":
        # two_cone_isometry: region 2 is the inside of the ellipse; find which pattern fills it
        mid = 0.5 * (np.asarray(asm.patterns[n1].center) + np.asarray(asm.patterns[n2].center))
        cents = X[asm.model.T].mean(axis=1)
        inside = asm.names[int(asm.mesh.region[int(np.argmin(np.hypot(*(cents - mid).T)))])]
        n1, n2 = (n2, n1) if inside == n1 else (n1, n2)
    c1, c2 = (tuple(float(v) for v in asm.patterns[n].center) for n in (n1, n2))
    region = np.where(vreg == asm.names.index(n1), 1, 2)
    res = {"family": family, "center1": list(c1), "center2": list(c2), "candidates": {}}
    best = None
    for up2 in (True, False):
        try:
            iso = two_cone_isometry(c1, c2, asm.material, family, spec.through, up1=True, up2=up2)
        except ValueError as exc:
            res["candidates"][f"up2={up2}"] = {"error": str(exc)[:120]}
            continue
        rms = shape_rms(x, iso.map(X, region=region), vmask)
        label = "up2=up1" if up2 else "up2=not up1"
        res["candidates"][label] = {"shape_rms": rms}
        if best is None or rms < best[0]:
            best = (rms, label)
    if best is None:
        return None
    res["shape_rms"], res["branch"] = best
    return res


def concentric_cone_check(asm, x, vmask) -> Optional[dict]:
    """Two concentric log-spirals of opposite angle (same cone, opposite twist) across a circular twinning
    interface r = r0 (fig. 10c): the exact isometry is each region's own cone with the unrotated circle at
    r0 (``cone(pattern, r0=r0)``), which agree on the interface.  RMS distance after the best rigid
    alignment (mirror tried), and the fitted half-angle against the common exact one."""
    from morphsim.cones import cone
    from morphsim.patterns import LogSpiral
    from morphsim.validate import fit_cone_half_angle, shape_rms

    sc = asm.scene
    if len(asm.names) != 2 or len(sc.interfaces) != 1 or sc.interfaces[0].family != "orthogonal":
        return None
    pa, pb = (asm.patterns[n] for n in asm.names)
    if not (isinstance(pa, LogSpiral) and isinstance(pb, LogSpiral)) or pa.center != pb.center:
        return None
    if not math.isclose(pa.alpha_const, -pb.alpha_const) or abs(math.sin(2 * pa.alpha_const)) < 1e-9:
        return None
    r0 = float(np.hypot(*(np.asarray(sc.interfaces[0].through) - np.asarray(pa.center))))
    ca, cb = cone(pa, asm.material, r0=r0), cone(pb, asm.material, r0=r0)
    if ca.kind != "cone":
        return None
    X = asm.model.X
    vr = vertex_regions(asm)
    exact = np.where((vr == 0)[:, None], ca.map(X), cb.map(X))
    fit = fit_cone_half_angle(X, x, center=pa.center, r_min=0.2)
    # the same sheet against a single untwisted-across-the-interface cone (A's map everywhere): the twist
    # jump is what the stitching adds
    return {"shape_rms": shape_rms(x, exact, vmask), "single_cone_rms": shape_rms(x, ca.map(X), vmask),
            "half_angle_deg": math.degrees(fit["half_angle"]), "exact_deg": math.degrees(ca.half_angle),
            "half_angle_error_deg": math.degrees(fit["half_angle"] - ca.half_angle), "r0": r0,
            "twist_b": [ca.twist_b, cb.twist_b]}


def _bins_along(length: float, bin_len: float) -> np.ndarray:
    n = max(1, int(round(length / bin_len)))
    return np.linspace(0.0, length, n + 1)


def _bin_average(l, f, edges) -> np.ndarray:
    """Average of ``f(l)`` (dense samples) over each bin: trapezoid integral / bin length."""
    out = np.full(len(edges) - 1, np.nan)
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        q = np.linspace(a, b, 33)
        v = np.interp(q, l, f)
        out[i] = np.trapezoid(v, q) / (b - a) if hasattr(np, "trapezoid") else np.trapz(v, q) / (b - a)
    return out


def _split_at_centres(points, centres, radius):
    """Pieces of a polyline with the points within ``radius`` of any centre removed; each piece is
    returned with the arc length (along the whole polyline) of its first point."""
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    keep = np.ones(len(points), bool)
    for c in centres:
        keep &= np.hypot(*(points - c).T) > radius
    pieces, i = [], 0
    while i < len(points):
        if not keep[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(points) and keep[j + 1]:
            j += 1
        if j - i >= 5:
            pieces.append((points[i:j + 1], arc[i]))
        i = j + 1
    return pieces, arc


def _closed_form(asm, spec, pl, pr, P):
    """Eq. 4.9 / 4.10 at the curve points when the scene is the paper's standard configuration (two
    log-spirals at (-c, 0) and (c, 0), the interface x = 0 or y = 0), else None."""
    from morphsim.curvature import spiral_continuous_gc_example, spiral_twinning_gc_example
    from morphsim.patterns import LogSpiral

    pa, pb = (asm.patterns[n] for n in spec.between)
    if not (isinstance(pa, LogSpiral) and isinstance(pb, LogSpiral)):
        return None
    ca, cb = np.asarray(pa.center, float), np.asarray(pb.center, float)
    c = float(cb[0])
    if not (ca[1] == 0 and cb[1] == 0 and ca[0] == -cb[0] and c > 0):
        return None
    if spec.family == "continuous" and pa.alpha_const == pb.alpha_const and np.allclose(P[:, 1], 0, atol=1e-9):
        # eq. 4.10's sign: the spiral at (-c, 0) above the axis, traversal towards +x
        sign = 1.0 if pl is pa else -1.0
        sign *= np.sign(np.median(np.diff(P[:, 0])))
        return sign * spiral_continuous_gc_example(P[:, 0], pa.alpha_const, c, asm.material)
    if spec.family != "continuous" and pa.alpha_const == -pb.alpha_const and np.allclose(P[:, 0], 0, atol=1e-9):
        # eq. 4.9: the spiral at (-c, 0) with +alpha fills x < 0, on the left of the upward traversal;
        # crease_gc is invariant under reversing the traversal together with swapping the sides, and
        # changes sign when the patterns swap sides (the tip-free complement)
        sign = 1.0 if pl is pa else -1.0
        sign *= np.sign(np.median(np.diff(P[:, 1])))
        return sign * spiral_twinning_gc_example(P[:, 1], pa.alpha_const, c, asm.material)
    return None


def _active_passive_gc(pl, pr, material, piece):
    """dOmega/dl per reference length on an active/passive interface (not covered by crease_gc, which is
    for two director patterns): ``(kappa_g,left - kappa_g,right) dl_A/dl`` (eq. 4.3), the active side's
    geodesic curvature by Liouville's formula (``morphsim.geodesic_curvature``, eq. 4.4), the passive side's
    the plane curvature of the reference curve; ``dl_A/dl = |U t| = 1`` on a compatible interface."""
    from morphsim.curvature import curve_frame, geodesic_curvature

    l, t, k = curve_frame(piece)
    active = pl if _lce_director(pl) else pr
    _, kg = geodesic_curvature(active, material, piece)
    n = active.director(piece)
    c = np.sum(n * t, axis=1)
    stretch = np.sqrt(material.lambda_par ** 2 * c ** 2 + material.lambda_perp ** 2 * (1 - c ** 2))
    kl, kr = (kg, k) if active is pl else (k, kg)
    return l, (kl - kr) * stretch


def crease_profiles(asm, x, strip: Optional[float] = None, bin_len: float = BIN) -> List[dict]:
    """Measured vs predicted concentrated Gaussian curvature along every interface between two director
    patterns, per unit reference length.

    Active/passive interfaces get the prediction of :func:`_active_passive_gc` instead of ``crease_gc``.

    Measured: ``crease_curvature_profile`` of the deformed mesh (angle deficits of the interior vertices
    within ``strip`` of the interface, binned by arc length ``bin_len``).  Predicted: ``crease_gc`` with
    the pattern on the left of the curve's point order as pattern 1 (the left side read from the mesh's
    oriented interface edges), averaged over the same bins, plus the strip's smooth (bulk) Gaussian
    curvature: the angle deficits of the *programmed* metric (rest lengths) at the strip's vertices off
    the interface (zero up to discretisation for log-spirals; not for alpha(r) patterns).  ``strip``
    defaults to ``max(5 edges, 10 thicknesses)``.  Bins whose centre lies within ``10 h + strip`` of a
    pattern centre or within ``strip`` of the domain boundary are left out of the errors (the blunted
    tips' own curvature, boundary vertices have no deficit).  The prediction is evaluated on the curve
    with the points within ``10 h`` of a centre removed (it diverges there, eq. 4.10).

    Also returned per interface: ``programmed_crease`` (the programmed metric's deficits at the interface
    vertices, binned: the discrete metric's own crease curvature, no simulation involved) and its
    L2-relative distance to ``crease_gc``; ``closed_form_max_rel`` for the fig. 9 configurations
    (eq. 4.9 / 4.10 against ``crease_gc`` along the same curve: a check of the side convention).
    ``paper_sign_l2_rel``: the same error for eq. 4.5 with the paper's printed sign of the ``xi'`` term
    (twinning interfaces), to show which sign the simulation supports.
    ``l2_rel`` is None when the prediction is essentially zero (rms < ZERO_GC); ``rms_abs`` is always set.
    """
    from morphsim.analysis import crease_curvature_profile, length_angle_deficits, profile_along_curve
    from morphsim.curvature import crease_gc

    h = asm.scene.material.thickness
    edge = asm.scene.edge
    strip = max(5 * edge, 10 * h) if strip is None else strip
    mesh = asm.mesh
    V = asm.model.X
    T = asm.model.T
    centres = [np.asarray(c) for c in asm.centers]
    points = centres + junctions(asm)              # blunted tips: centres and junctions of interfaces
    programmed_def = length_angle_deficits(asm.programmed.rest1, T, len(V))
    on_curve = np.zeros(len(V), bool)
    on_curve[np.unique(mesh.interface_edges.reshape(-1))] = True
    out = []
    for i, (itf, spec) in enumerate(zip(asm.interfaces, asm.scene.interfaces)):
        sel = np.asarray(mesh.curve_id) == i
        lr = np.asarray(mesh.region)[mesh.interface_tris[sel, 0]]
        rr = np.asarray(mesh.region)[mesh.interface_tris[sel, 1]]
        if not len(lr):
            continue
        left = int(np.bincount(lr).argmax())
        right = int(np.bincount(rr).argmax())
        agree = float(np.mean((lr == left) & (rr == right)))
        pl, pr = asm.patterns[asm.names[left]], asm.patterns[asm.names[right]]
        if _lce_director(pl) and _lce_director(pr):
            kind = "continuous" if spec.family == "continuous" else "twinning"
        elif _lce_director(pl) or _lce_director(pr):
            kind = "active_passive"
        else:
            continue
        P = np.asarray(itf.points, float)
        P = P[np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-12]]   # a continued curve repeats a centre
        closed = bool(getattr(itf, "closed", False)) and np.allclose(P[0], P[-1])
        Pc = P[:-1] if closed else P
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
        edges = _bins_along(arc[-1], bin_len)
        db = float(edges[1] - edges[0])
        lc, meas = crease_curvature_profile(V, x, T, Pc, strip, edges, closed=closed)
        _, bulk = profile_along_curve(V, np.where(on_curve, np.nan, programmed_def), Pc, strip, edges, closed=closed)
        _, prog = profile_along_curve(V, np.where(on_curve, programmed_def, np.nan), Pc, strip, edges, closed=closed)
        # prediction on the pieces away from the centres
        Ls, Fs, Fp, cf_err = [], [], [], []
        pieces, _ = _split_at_centres(P, centres, 10 * h)
        for piece, a0 in pieces:
            try:
                if kind == "active_passive":
                    l, f = _active_passive_gc(pl, pr, asm.material, piece)
                else:
                    l, f = crease_gc(pl, pr, asm.material, piece, kind=kind)
            except ValueError:
                continue
            Ls += [a0 + l, [np.nan]]
            Fs += [f, [np.nan]]
            if kind == "twinning":
                # eq. 4.5 as printed (-xi'): the xi' term with the other sign
                _, f0 = crease_gc(pl, pr, asm.material, piece, kind="continuous")
                Fp += [2 * f0 - f, [np.nan]]
            cf = _closed_form(asm, spec, pl, pr, piece)
            if cf is not None:
                fin = np.isfinite(cf) & np.isfinite(f)
                cf_err.append(float(np.max(np.abs(cf[fin] - f[fin])) / max(np.max(np.abs(cf[fin])), ZERO_GC)))
        L = np.concatenate(Ls) if Ls else np.array([np.nan])
        F = np.concatenate(Fs) if Fs else np.array([np.nan])
        crease_bin = np.full(len(lc), np.nan)
        ok = np.isfinite(L) & np.isfinite(F)
        for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            m = ok & (L >= a) & (L <= b)
            if np.count_nonzero(m) >= 3 and (L[m].max() - L[m].min()) > 0.8 * (b - a):
                crease_bin[j] = _bin_average(L[m], F[m], np.array([a, b]))[0]
        pred = crease_bin + bulk
        paper_bin = np.full(len(lc), np.nan)
        if Fp:
            FP = np.concatenate(Fp)
            for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
                m = ok & (L >= a) & (L <= b)
                if np.count_nonzero(m) >= 3 and (L[m].max() - L[m].min()) > 0.8 * (b - a):
                    paper_bin[j] = _bin_average(L[m], FP[m], np.array([a, b]))[0]
            paper_bin = paper_bin + bulk
        mid = np.stack([np.interp(lc, arc, P[:, 0]), np.interp(lc, arc, P[:, 1])], -1)
        use = np.isfinite(pred) & np.isfinite(meas)
        for c in points:
            use &= np.hypot(*(mid - c).T) > 10 * h + strip
        use &= asm.domain.level(mid) > strip
        n = int(np.count_nonzero(use))
        scale = float(np.sqrt(np.mean(pred[use] ** 2))) if n else float("nan")
        rms_abs = float(np.sqrt(np.mean((meas[use] - pred[use]) ** 2))) if n else float("nan")
        l2 = rms_abs / scale if n and scale >= ZERO_GC else None
        # the discrete programmed metric's crease deficits sit on the interface vertices only (2-3 per bin):
        # compare in groups of 4 bins against the binning's aliasing
        pc = np.isfinite(prog) & np.isfinite(crease_bin) & use
        g = 4
        k = len(pc) // g * g
        grp = pc[:k].reshape(-1, g).all(axis=1)
        if np.any(grp):
            pg = prog[:k].reshape(-1, g)[grp].sum(axis=1)
            cg = crease_bin[:k].reshape(-1, g)[grp].sum(axis=1)
            prog_l2 = (float(np.sqrt(np.sum((pg - cg) ** 2) / np.sum(cg ** 2)))
                       if np.sqrt(np.mean(cg ** 2)) / g >= ZERO_GC else None)
        else:
            prog_l2 = None
        pu = use & np.isfinite(paper_bin)
        paper_l2 = (float(np.sqrt(np.sum((meas[pu] - paper_bin[pu]) ** 2) / np.sum(paper_bin[pu] ** 2)))
                    if np.any(pu) and np.sqrt(np.mean(paper_bin[pu] ** 2)) >= ZERO_GC else None)
        out.append({"interface": i, "between": list(spec.between), "family": spec.family, "kind": kind,
                    "paper_sign_l2_rel": paper_l2,
                    "left": asm.names[left], "right": asm.names[right], "side_agreement": agree,
                    "strip": strip, "bin": db, "l": lc, "measured": meas, "predicted": pred,
                    "crease_gc_bin": crease_bin, "bulk": bulk, "programmed_crease": prog, "used": use,
                    "bins_used": n, "pred_rms": scale, "rms_abs": rms_abs, "l2_rel": l2,
                    "programmed_vs_crease_gc_l2": prog_l2,
                    "closed_form_max_rel": max(cf_err) if cf_err else None,
                    "total_measured": float(np.sum(meas[use]) * db) if n else float("nan"),
                    "total_predicted": float(np.sum(pred[use]) * db) if n else float("nan"),
                    "dense_l": L, "dense_f": F})
    return out


def analyse(asm, x, summary: Optional[dict] = None, crease: bool = True) -> dict:
    """All comparisons of one deformed state ``x`` of an assembled scene (see the module docstring)."""

    ev = asm.evaluate(x)
    vmask = vertex_outside_mask(asm, ev["mask"])
    res = {"scene": asm.scene.name, "edge": asm.scene.edge, "thickness": asm.scene.material.thickness,
           "triangles": int(asm.model.n_triangles), "strain_outside": ev["summary"]["outside"],
           "strain_all": ev["summary"]["all"], "interface_mismatch_max": float(asm.programmed.interface.max),
           "branches": centre_branches(asm, x)}
    if summary is not None:
        for k in ("converged", "steps", "wall_s", "reason", "residual", "backend", "device"):
            res[k] = summary.get(k)
    c = cone_check(asm, x, vmask)
    if c:
        res["cone"] = c
    t = two_cone_check(asm, x, vmask)
    if t:
        res["two_cone"] = t
    cc = concentric_cone_check(asm, x, vmask)
    if cc:
        res["twisted_cone"] = cc
    if crease:
        res["crease"] = crease_profiles(asm, x)
    return res


# ----------------------------------------------------------------------------------------------
# running and reading back
# ----------------------------------------------------------------------------------------------
def read_result(scene, out_dir: str):
    """Assemble ``scene`` and read ``final.vtu`` / ``summary.json`` of an earlier run from ``out_dir``;
    ``None`` when absent or not matching the mesh."""
    import meshio

    from morphsim.assemble import assemble

    vtu, sj = os.path.join(out_dir, "final.vtu"), os.path.join(out_dir, "summary.json")
    if not (os.path.isfile(vtu) and os.path.isfile(sj)):
        return None
    with open(sj) as fh:
        summary = json.load(fh)
    if summary.get("edge") is not None and not math.isclose(summary["edge"], scene.edge, rel_tol=1e-9):
        return None
    asm = assemble(scene)
    m = meshio.read(vtu)
    if m.points.shape[0] != asm.model.n_vertices or not np.allclose(m.point_data["reference"][:, :2], asm.model.X):
        return None
    return asm, np.asarray(m.points, float), summary


def run_one(path: str, edge=None, backend=None, record=False, reuse=False, log=print, solver=None):
    """Run (or with ``reuse`` read back) one scene and analyse it.  Returns ``(result dict, asm, x)``."""
    from morphsim.run import run_scene

    scene = load(path, edge=edge, backend=backend, solver=solver)
    out_dir = scene.output["dir"]
    if edge is not None:                  # coarse looks do not overwrite the shipped-resolution outputs
        out_dir = os.path.join("out", f"coarse-{edge:g}", scene.name)
    out_dir = out_dir if os.path.isabs(out_dir) else os.path.join(ROOT, out_dir)
    got = read_result(scene, out_dir) if reuse else None
    if got is None:
        log(f"[{scene.name}] running (edge {scene.edge}, {scene.solver['backend']}) ...")
        r = run_scene(scene, out_dir=out_dir, record=record)
        asm, x, summary = r.assembly, r.x, r.summary
    else:
        asm, x, summary = got
        log(f"[{scene.name}] reusing {out_dir}/final.vtu")
    res = analyse(asm, x, summary)
    res["file"] = os.path.relpath(path, ROOT)
    res["header"] = scene_header(path)
    return res, asm, x


def scene_header(path: str) -> str:
    """The leading comment block of a scene file (its description), as one paragraph."""
    lines = []
    with open(path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            lines.append(line[1:].strip())
    return " ".join(lines)


# ----------------------------------------------------------------------------------------------
# reports
# ----------------------------------------------------------------------------------------------
def _draw_crease(ax, c, title=""):
    l = np.asarray(c["l"])
    used = np.asarray(c["used"], bool)
    meas, pred = np.asarray(c["measured"], float), np.asarray(c["predicted"], float)
    lab = ("kappa_g(active) - kappa_g(passive) (eq. 4.3, 4.4)" if c["kind"] == "active_passive"
           else "crease_gc (eq. 4.5 / 4.7)")
    ax.plot(c["dense_l"], c["dense_f"], "-", color="tab:blue", lw=1.2, label=lab)
    if np.nanmax(np.abs(np.asarray(c["bulk"], float)[used]), initial=0) > 0.05 * max(c["pred_rms"] or 0, 1e-9):
        ax.plot(l, pred, "o", mfc="none", color="tab:blue", ms=3, label="prediction + bulk GC in strip")
    ax.plot(l[used], meas[used], "s", color="tab:red", ms=3.5, label="simulation (angle deficits)")
    ax.plot(l[~used], meas[~used], "s", color="0.65", ms=2.5, label="simulation, excluded (tips, rim)")
    ax.axhline(0, color="0.7", lw=0.6)
    fin = np.concatenate([meas[used], pred[used]])
    fin = fin[np.isfinite(fin)]
    if len(fin):
        lo, hi = min(fin.min(), 0.0), max(fin.max(), 0.0)
        pad = 0.2 * (hi - lo) + 0.05
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0, l[-1] + 0.5 * c["bin"])
    ax.set_xlabel("reference arc length l along the interface", fontsize=8)
    ax.set_ylabel("dOmega/dl (per reference length)", fontsize=8)
    ax.tick_params(labelsize=7)
    err = f"L2 rel {c['l2_rel']:.2f}" if c["l2_rel"] is not None else f"rms err {c['rms_abs']:.3f}"
    ax.set_title(f"{title} interface {c['interface']} ({c['left']} left of {c['right']}): {err}", fontsize=8)
    ax.legend(fontsize=6, loc="best")


def crease_plot(res: dict, path: str, title: str = "", figsize=None):
    """Measured vs predicted dOmega/dl along each interface (per reference length), like fig. 9b/9e."""
    plt = _plt()
    cr = res.get("crease") or []
    if not cr:
        return None
    fig, axes = plt.subplots(1, len(cr), figsize=figsize or (5.0 * len(cr), 3.3), squeeze=False)
    for ax, c in zip(axes[0], cr):
        _draw_crease(ax, c, title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def fig9_plot(res: dict, asm, x, path: str):
    """Side by side, as fig. 9b-c / 9e: the crease curvature (measured vs crease_gc) and the simulated
    surface (oblique view, coloured by height, shaded; the interface in red)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = _plt()
    c = res["crease"][0]
    fig = plt.figure(figsize=(9.0, 3.5))
    ax = fig.add_axes([0.07, 0.14, 0.42, 0.76])
    _draw_crease(ax, c, res["scene"])
    ax3 = fig.add_axes([0.5, 0.0, 0.5, 1.0], projection="3d", computed_zorder=False)
    T = asm.model.T
    xc = x - 0.5 * (x.min(axis=0) + x.max(axis=0))
    import matplotlib

    z = xc[T][:, :, 2].mean(axis=1)
    col = matplotlib.colormaps["coolwarm"]((z - z.min()) / max(np.ptp(z), 1e-12))
    n = np.cross(xc[T[:, 1]] - xc[T[:, 0]], xc[T[:, 2]] - xc[T[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    light = np.array([-0.4, -0.5, 0.77]) / np.linalg.norm([-0.4, -0.5, 0.77])
    col[:, :3] *= (0.35 + 0.65 * np.abs(n @ light))[:, None]
    ax3.add_collection3d(Poly3DCollection(xc[T], facecolors=col, edgecolors=col, linewidths=0.3))

    for line in asm.interface_curves_3d(xc + 0.5 * (x.min(axis=0) + x.max(axis=0))):
        q = line - 0.5 * (x.min(axis=0) + x.max(axis=0))
        ax3.plot(q[:, 0], q[:, 1], q[:, 2], color="red", lw=1.0, zorder=5)
    lo, hi = xc.min(axis=0), xc.max(axis=0)
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], hi[2])
    ax3.set_box_aspect(np.maximum(hi - lo, 1e-3), zoom=1.2)
    ax3.view_init(elev=28, azim=-60)
    ax3.set_axis_off()
    ax3.set_title("simulated surface (colour: height; red: interface)", fontsize=8, y=0.93)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _fmt(v, f="{:.3g}"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f.format(v)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items() if k not in ("dense_l", "dense_f")}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(float(obj)) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _exact_rms(r):
    for k in ("two_cone", "cone", "twisted_cone"):
        if k in r:
            return r[k]["shape_rms"]
    return None


def crease_text(c) -> str:
    if c.get("l2_rel") is not None:
        return f"{c['l2_rel']:.2f}"
    return f"abs {_fmt(c.get('rms_abs'), '{:.3f}')} (pred ~0)"


def branch_text(res) -> str:
    return ", ".join(f"{b['pattern']}@({b['center'][0]:.2g},{b['center'][1]:.2g}): {b['side']}/{b['local']}"
                     + ("" if b["region"] == b["pattern"] or b["pattern"] == "junction" else " (on the interface)"
                        if b["region"] == "interface" else f" (covered by {b['region']})")
                     for b in res.get("branches", []))


def write_reports(results: List[dict], md_path: str, json_path: str, note: str = ""):
    os.makedirs(os.path.dirname(md_path), exist_ok=True)
    with open(json_path, "w") as fh:
        json.dump(_jsonable(results), fh, indent=1)
    rows = ["| scene | conv. | steps | wall s | tris | strain rms | p95 | max | exact shape RMS | cone angle err (deg) | crease L2 rel | branch |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        so = r["strain_outside"]
        shape = _exact_rms(r)
        shape_s = _fmt(shape)
        if "two_cone" in r:
            shape_s += f" ({r['two_cone']['family']}, {r['two_cone']['branch']})"
        ang = r.get("cone", r.get("twisted_cone", {})).get("half_angle_error_deg")
        cr = "; ".join(crease_text(c) for c in r.get("crease", []))
        rows.append(f"| {r['scene']} | {'yes' if r.get('converged') else 'NO'} | {r.get('steps')} | "
                    f"{_fmt(r.get('wall_s'), '{:.0f}')} | {r['triangles']} | {_fmt(so['rms'], '{:.2e}')} | "
                    f"{_fmt(so['p95'], '{:.2e}')} | {_fmt(so['max'], '{:.2e}')} | {shape_s} | {_fmt(ang, '{:+.2f}')} | "
                    f"{cr or '–'} | {branch_text(r)} |")
    text = ["# Scene validation", "",
            "Generated by `python tools/validate_scenes.py`" + (f" ({note})" if note else "") + ".  Strain: the "
            "paper's measure (rms of the principal strains relative to the programmed metric) over triangles "
            "outside the blunted zones (10 thicknesses from centres and interfaces).  Exact shape RMS: distance "
            "to the exact isometry after the best rigid alignment (mirror tried), vertices outside the blunted "
            "zones, in units of the disc radius.  Crease L2 rel: measured vs `crease_gc` concentrated Gaussian "
            "curvature per reference length, over the bins outside the blunted zones around the centres and the "
            "boundary (one value per interface).  Branch: per pattern centre, up/down relative to the rim and "
            "peak/pit relative to its surroundings.", "", *rows, ""]
    for r in results:
        text += [f"## {r['scene']}", "", f"`{r.get('file', '')}` — {r.get('header', '')}", ""]
        if "cone" in r:
            c = r["cone"]
            text.append(f"* cone half-angle {c['half_angle_deg']:.2f} deg (exact {c['exact_deg']:.2f}), shape RMS "
                        f"{c['shape_rms']:.2e}")
        if "twisted_cone" in r:
            c = r["twisted_cone"]
            text.append(f"* twisted cone (each region its own cone, unrotated circle r0 = {c['r0']:.2f}, twist constants "
                        f"b = {c['twist_b'][0]:+.4f} / {c['twist_b'][1]:+.4f}): shape RMS {c['shape_rms']:.2e} (against "
                        f"region A's cone everywhere, no twist jump: {c['single_cone_rms']:.2e}); half-angle "
                        f"{c['half_angle_deg']:.2f} deg (exact {c['exact_deg']:.2f})")
        if "two_cone" in r:
            t = r["two_cone"]
            cands = ", ".join(f"{k}: {_fmt(v.get('shape_rms'))}" if "shape_rms" in v else f"{k}: invalid placement"
                              for k, v in t["candidates"].items())
            text.append(f"* two-cone isometry ({t['family']}, centre1 {t['center1']}, centre2 {t['center2']}): "
                        f"{cands}; kept {t['branch']}")
        for c in r.get("crease", []):
            c = dict({"rms_abs": None, "pred_rms": None, "bins_used": 0, "programmed_vs_crease_gc_l2": None,
                      "closed_form_max_rel": None}, **c)
            text.append(f"* interface {c['interface']} ({c['family']}, {c['left']} on the left): crease L2 rel "
                        f"{_fmt(c['l2_rel'], '{:.3f}')}, rms error {_fmt(c['rms_abs'], '{:.3f}')} (prediction rms "
                        f"{_fmt(c['pred_rms'], '{:.3f}')}) over {c['bins_used']} bins of {c['bin']:.3f}; total over "
                        f"them measured {c['total_measured']:+.3f} vs predicted {c['total_predicted']:+.3f} rad; "
                        f"strip {c['strip']:.3f}; side agreement {c['side_agreement']:.2f}; programmed metric's "
                        f"crease deficits vs crease_gc L2 {_fmt(c['programmed_vs_crease_gc_l2'], '{:.3f}')}"
                        + ("" if c.get("paper_sign_l2_rel") is None else
                           f"; with eq. 4.5's printed -xi' sign: L2 rel {c['paper_sign_l2_rel']:.3f}")
                        + ("" if c["closed_form_max_rel"] is None else
                           f"; crease_gc vs closed form (eq. 4.9/4.10) max rel diff {c['closed_form_max_rel']:.1e}"))
        if r.get("png"):
            text.append(f"\n![{r['scene']} crease]({os.path.basename(r['png'])})")
        text.append(f"* branch: {branch_text(r)}")
        text.append("")
    with open(md_path, "w") as fh:
        fh.write("\n".join(text))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*", help="scene names or files (default: all of scenes/)")
    ap.add_argument("--edge", type=float, default=None, help="coarser mesh.edge for a quick look")
    ap.add_argument("--backend", choices=("taichi", "warp"), default=None)
    ap.add_argument("--reuse", action="store_true", help="analyse out/<name>/final.vtu when it matches")
    ap.add_argument("--record", action="store_true", help="also write the Rerun recording")
    ap.add_argument("--threads", type=int, default=None, help="solver.threads (e.g. 1 to run two lists side by side)")
    ap.add_argument("--note", default=None, help="how the runs were made (machine, threads), added to the report's note")
    ap.add_argument("--md", default=None, help="default docs/validation.md (coarse: out/coarse-EDGE/)")
    ap.add_argument("--json", default=None, help="default docs/validation.json (coarse: out/coarse-EDGE/)")
    args = ap.parse_args(argv)
    rep = DOCS_DIR if args.edge is None else os.path.join(ROOT, "out", f"coarse-{args.edge:g}")
    args.md = args.md or os.path.join(rep, "validation.md")
    args.json = args.json or os.path.join(rep, "validation.json")
    paths = scene_paths(args.scenes)
    results = []
    # keep earlier results of scenes not run now (so one scene can be redone)
    if args.scenes and os.path.isfile(args.json):
        with open(args.json) as fh:
            old = {r["scene"]: r for r in json.load(fh)}
    else:
        old = {}
    done = set()
    for p in paths:
        t = time.perf_counter()
        res, asm, x = run_one(p, edge=args.edge, backend=args.backend, record=args.record, reuse=args.reuse,
                              solver=None if args.threads is None else {"threads": args.threads})
        if res["scene"] in FIG9 and res.get("crease"):
            png = os.path.join(os.path.dirname(args.md), f"crease_{res['scene']}.png")
            fig9_plot(res, asm, x, png)
            res["png"] = png
        results.append(res)
        done.add(res["scene"])
        so = res["strain_outside"]
        print(f"[{res['scene']}] converged={res.get('converged')} steps={res.get('steps')} "
              f"strain p95={so['p95']:.2e} shape={_exact_rms(res)} "
              f"crease={[crease_text(c) for c in res.get('crease', [])]} ({time.perf_counter() - t:.0f} s)",
              flush=True)
    merged = results + [r for n, r in old.items() if n not in done]
    order = {os.path.splitext(os.path.basename(p))[0]: i for i, p in enumerate(scene_paths())}
    merged.sort(key=lambda r: order.get(r["scene"], 1e9))
    note = f"mesh.edge overridden to {args.edge}" if args.edge else "shipped resolution"
    if args.note:
        note += "; " + args.note
    write_reports(merged, args.md, args.json, note)
    return 0 if all(r.get("converged") for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
