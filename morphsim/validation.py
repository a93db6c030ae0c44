"""Comparisons of a simulated sheet with what the theory predicts: the checks behind the validation table
(``morphsim check-scenes``, ``tools/validate_scenes.py``), the error-against-run-time sweep
(``tools/error_vs_runtime.py``) and the gallery.  Pure functions of an assembled scene
(:class:`morphsim.assemble.Assembly`) and a deformed state ``x`` (n, 3); no I/O, no simulation.

Units and conventions
---------------------
* Lengths in the scene's length unit (the shipped scenes: disc radius 1); angles in radians unless a
  name ends in ``_deg``; concentrated Gaussian curvature per unit *reference* length in rad / length.
* **Blunted zones**: 10 thicknesses ``h`` around the pattern centres and the interfaces
  (:meth:`Assembly.outside_blunted`, :func:`morphsim.analysis.blunted_mask`).  The vertices "outside"
  are those of the triangles outside them (:func:`outside_vertices`); shape distances use those.
* **Shape distance** (:func:`shape_rms`): RMS distance of the vertices to an exact isometry after the
  best proper rigid alignment, the mirror image tried too (an isometry's reflection is one as well).
* **Cone fit** (:func:`fit_cone_half_angle`): rings from ``r_min = max(0.2, 12 h)`` (:func:`cone_r_min`)
  to 0.95 of the largest radius.
* **Two-cone reference** (:func:`two_cone_check`): every assignment of the two centres to cone 1 / cone 2
  and both ``up`` choices of each (8 candidates, those without a consistent placement skipped), each
  vertex mapped by the candidate's own region rule; the closest is kept and named.
* **Crease curvature** (:func:`crease_profile`): one definition (strip ``max(10 h, 3 edge)``, bins
  ``max(0.1, 3 edge)``, length-weighted L2, bins clear of the tips and the boundary), see its docstring.
* **Branches** (:func:`centre_branches`): height of each pattern centre above the rim plane and whether
  it is a peak, a pit or flat against the ring around it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

__all__ = ["outside_vertices", "vertex_regions", "junctions", "Branch", "centre_branches", "fit_cone_half_angle",
           "shape_rms", "cone_r_min", "ConeCheck", "cone_check", "TwistedConeCheck", "twisted_cone_check",
           "TwoConeCheck", "two_cone_candidates", "two_cone_check", "CreaseProfile", "crease_strip",
           "crease_bin_length", "crease_profile", "crease_profiles", "interface_sides", "rim_plane", "crease_error",
           "BLUNT_FACTOR", "ZERO_GC"]

#: blunted zones: this many thicknesses around centres and interfaces (the strain mask's factor)
BLUNT_FACTOR = 10.0
#: a predicted crease curvature whose rms over the used bins is below this (rad / length) counts as zero:
#: the error is then an absolute rms, not relative
ZERO_GC = 0.05
#: cone fit: the rings start at max(CONE_R_MIN, CONE_R_MIN_H * thickness)
CONE_R_MIN = 0.2
CONE_R_MIN_H = 12.0
#: crease measurement: strip at least this many mesh edges wide on each side; bins this many edges long,
#: and never shorter than CREASE_BIN_MIN (scene length unit)
CREASE_STRIP_EDGES = 3.0
CREASE_BIN_EDGES = 3.0
CREASE_BIN_MIN = 0.1


# ----------------------------------------------------------------------------------------------
# vertices, regions, junctions
# ----------------------------------------------------------------------------------------------
def outside_vertices(asm, tri_mask=None) -> np.ndarray:
    """``(n,)`` bool: vertices of the triangles in ``tri_mask`` (default: outside the blunted zones,
    :meth:`Assembly.outside_blunted`)."""
    m = asm.outside_blunted() if tri_mask is None else np.asarray(tri_mask, bool)
    v = np.zeros(asm.model.n_vertices, bool)
    v[np.unique(asm.model.T[m])] = True
    return v


def vertex_regions(asm) -> np.ndarray:
    """``(n,)`` region index of each vertex (that of one triangle containing it; either side on an
    interface)."""
    reg = np.full(asm.model.n_vertices, -1, np.int64)
    for k in range(3):
        reg[asm.model.T[:, k]] = asm.mesh.region
    return reg


def junctions(asm, tol: float = 1e-6) -> List[np.ndarray]:
    """Points inside the domain where two or more open interfaces end together (e.g. the common point of
    the rays of a multi-region pattern): they carry their own concentrated curvature, like a tip."""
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


# ----------------------------------------------------------------------------------------------
# branches
# ----------------------------------------------------------------------------------------------
@dataclass
class Branch:
    """Where a pattern centre (or a junction of interfaces) ended up.

    ``height``: above the rim plane (length); ``side``: ``"up"`` / ``"down"`` (its sign); ``local_height``:
    its height minus the mean height of the ring of vertices at reference distance 0.1 - 0.2 of the
    sheet's half-size around it; ``local``: ``"peak"`` / ``"pit"`` when that exceeds ``flat`` (default
    the thickness) either way, else ``"flat"`` (a centre within one sheet thickness of its surroundings
    neither sticks out nor dips in: the flat spirals' centres, the wavy anticone centres); ``region``: the pattern whose region contains the point
    (another one's: its centre is covered, no tip of its own), or ``"interface"`` when it lies on an
    interface (within 1.5 edges), as a junction does."""

    pattern: str
    center: List[float]
    region: str
    height: float
    side: str
    local_height: float
    local: str


def rim_plane(asm, x):
    """``(origin (3,), unit normal (3,))`` of the least-squares plane through the boundary vertices of ``x``
    (all vertices when the mesh has none), the normal oriented to ``+z`` (the side ``buckle: up`` starts)."""
    bnd = np.unique(asm.mesh.boundary_edges.reshape(-1)) if len(asm.mesh.boundary_edges) else np.arange(len(x))
    p = x[bnd]
    o = p.mean(axis=0)
    nrm = np.linalg.svd(p - o, full_matrices=False)[2][-1]
    return o, (nrm if nrm[2] >= 0 else -nrm)


def centre_branches(asm, x, flat: Optional[float] = None) -> List[Branch]:
    """:class:`Branch` of every pattern centre inside the domain and every :func:`junctions` point: the one
    definition of which branch a multistable sheet landed on (heights along the :func:`rim_plane`
    normal, so a tilted sheet reads the same)."""
    X = asm.model.X
    o, nrm = rim_plane(asm, x)
    z = (x - o) @ nrm
    flat = asm.model.thickness if flat is None else float(flat)
    half = 0.5 * float(np.max(np.ptp(X, axis=0)))
    cents = X[asm.model.T].mean(axis=1)
    points = [(name, c) for name in asm.names for c in getattr(asm.patterns[name], "centers", [])]
    points += [("junction", j) for j in junctions(asm)]
    out = []
    for name, c in points:
        c = np.asarray(c, float)
        if not asm.domain.contains(c[None])[0]:
            continue
        d = np.hypot(*(X - c).T)
        zc = float(z[int(np.argmin(d))])
        ring = (d > 0.1 * half) & (d < 0.2 * half)
        local = zc - float(np.mean(z[ring])) if np.any(ring) else float("nan")
        on = name == "junction" or any(np.min(np.hypot(*(np.asarray(itf.points) - c).T)) < 1.5 * asm.scene.edge
                                       for itf in asm.interfaces)
        region = "interface" if on else asm.names[int(asm.mesh.region[int(np.argmin(np.hypot(*(cents - c).T)))])]
        out.append(Branch(pattern=name, center=c.tolist(), region=region, height=zc, side="up" if zc > 0 else "down",
                          local_height=local, local="peak" if local > flat else "pit" if local < -flat else "flat"))
    return out


# ----------------------------------------------------------------------------------------------
# cones and exact isometries
# ----------------------------------------------------------------------------------------------
def fit_cone_half_angle(X: np.ndarray, x: np.ndarray, center=(0.0, 0.0), r_min: float = CONE_R_MIN,
                        r_max: Optional[float] = None, rings: int = 12) -> dict:
    """Half-angle (radians, axis to slant) of the deformed sheet ``x`` (n, 3) of a single-centre pattern.

    Vertices are grouped in rings of reference radius between ``r_min`` and ``r_max`` (default 0.95 of
    the largest) about ``center``; each ring is a circle in a plane normal to the axis (rotational
    symmetry), so the axis is the common normal of the rings (smallest principal direction of the ring
    points about their centroids) through the mean centroid, and the half-angle follows from the slope of
    the ring radius (distance from the axis) against the height along the axis: ``tan(phi) = d rho / d z``.
    The blunted tip is left out by ``r_min`` (see :func:`cone_r_min`).  Returns ``{"half_angle", "axis",
    "fit_rms"}`` (``fit_rms``: rms residual of the straight-line fit, length).
    """
    X = np.asarray(X)
    r = np.hypot(X[:, 0] - center[0], X[:, 1] - center[1])
    r_max = r_max if r_max is not None else 0.95 * r.max()
    edges = np.linspace(r_min, r_max, rings + 1)
    cents, sel_rings = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (r >= a) & (r < b)
        if np.count_nonzero(sel) < 10:
            continue
        cents.append(x[sel].mean(axis=0))
        sel_rings.append(sel)
    cents = np.array(cents)
    pooled = np.vstack([x[sel] - c for sel, c in zip(sel_rings, cents)])
    axis = np.linalg.svd(pooled, full_matrices=False)[2][-1]
    c0 = cents.mean(axis=0)
    d = np.vstack([x[sel] - c0 for sel in sel_rings])
    z = d @ axis
    rho = np.linalg.norm(d - z[:, None] * axis, axis=1)
    coef = np.polyfit(z, rho, 1)
    resid = rho - np.polyval(coef, z)
    return {"half_angle": math.atan(abs(coef[0])), "axis": axis, "fit_rms": float(np.sqrt(np.mean(resid ** 2)))}


def shape_rms(x: np.ndarray, exact: np.ndarray, mask: Optional[np.ndarray] = None) -> float:
    """RMS distance (length) between the simulated vertices ``x`` and the exact isometry's ``exact`` (both
    (n, 3)), after the best proper rigid alignment of the exact shape onto the simulation over the vertices
    in ``mask`` (default all).  The mirror image is also tried (an isometry's reflection is one too), and
    the smaller distance is returned."""
    from .analysis import rigid_align

    sel = np.ones(len(x), bool) if mask is None else np.asarray(mask, bool)
    best = math.inf
    for flip in (1.0, -1.0):
        e = np.array(exact, dtype=np.float64)
        e[:, 2] *= flip
        best = min(best, float(rigid_align(e[sel], x[sel])[2]))
    return best


def cone_r_min(thickness: float) -> float:
    """Inner radius of the cone fit: ``max(0.2, 12 h)``.  The rings start outside the tip's blunted zone
    (10 h) with a 20 % margin, and never closer than 0.2 (a fifth of the disc radius), where the few
    triangles around the discrete tip still bend the rings."""
    return max(CONE_R_MIN, CONE_R_MIN_H * float(thickness))


@dataclass
class ConeCheck:
    """A single constant-alpha cone: fitted and exact half-angles (degrees), their difference, and the
    :func:`shape_rms` to ``morphsim.cone(...).map`` (length)."""

    half_angle_deg: float
    exact_deg: float
    half_angle_error_deg: float
    shape_rms: float
    r_min: float


def cone_check(asm, x, vmask=None) -> Optional[ConeCheck]:
    """One log-spiral pattern (circle, radial, spiral), no interfaces, actuating to a cone: the fit
    (:func:`fit_cone_half_angle` from :func:`cone_r_min`) and the distance to the exact cone; else None."""
    from .cones import cone
    from .patterns import LCE, LogSpiral

    if len(asm.names) != 1 or asm.interfaces or not isinstance(asm.patterns[asm.names[0]], LogSpiral):
        return None
    pat = asm.patterns[asm.names[0]]
    if not isinstance(asm.material_of(asm.names[0]), LCE):
        return None
    exact = cone(pat, asm.material_of(asm.names[0]))
    if exact.kind != "cone":
        return None
    X = asm.model.X
    r_min = cone_r_min(asm.model.thickness)
    fit = fit_cone_half_angle(X, x, center=pat.center, r_min=r_min)
    vmask = outside_vertices(asm) if vmask is None else vmask
    return ConeCheck(half_angle_deg=math.degrees(fit["half_angle"]), exact_deg=math.degrees(exact.half_angle),
                     half_angle_error_deg=math.degrees(fit["half_angle"] - exact.half_angle),
                     shape_rms=shape_rms(x, exact.map(X), vmask), r_min=r_min)


@dataclass
class DesignedCheck:
    """A single designed pattern (``kind: designed``, or a gel with a designed swelling) against its target
    surface (:func:`morphsim.design.surface_distance`, over the vertices outside the blunted zones):
    ``shape_rms`` the point-to-point RMS after the rigid alignment, ``surface_max`` / ``surface_rms`` the
    distance to the target surface (length)."""

    target: str
    shape_rms: float
    surface_max: float
    surface_rms: float


def designed_check(asm, x, vmask=None) -> Optional[DesignedCheck]:
    """One pattern, designed for a target surface, no interfaces: the distance to the target; else None."""
    if len(asm.names) != 1 or asm.interfaces:
        return None
    spec = asm.scene.patterns[asm.names[0]]
    if spec.kind != "designed" and not isinstance(getattr(spec.material, "swelling", None), dict):
        return None
    from .design import pattern_design, surface_distance

    d = pattern_design(spec)
    vmask = outside_vertices(asm) if vmask is None else vmask
    sd = surface_distance(d, asm.model.X, x, vmask, sphere_radius=getattr(d.profile, "sphere_radius", None))
    return DesignedCheck(target=d.text, shape_rms=sd.rms, surface_max=sd.normal_max, surface_rms=sd.normal_rms)


@dataclass
class TwistedConeCheck:
    """Two concentric log-spirals of opposite angle across a circle ``r = r0`` (fig. 10c): distance to
    each region's own cone with the unrotated circle at ``r0`` (``shape_rms``), to region A's cone
    everywhere (``single_cone_rms``, no twist jump), the cone fit (degrees) and the twist constants."""

    shape_rms: float
    single_cone_rms: float
    half_angle_deg: float
    exact_deg: float
    half_angle_error_deg: float
    r0: float
    twist_b: List[float]
    r_min: float


def twisted_cone_check(asm, x, vmask=None) -> Optional[TwistedConeCheck]:
    """The twisted cone of fig. 10c (see :class:`TwistedConeCheck`): two concentric log-spirals with
    ``alpha_B = -alpha_A`` across an orthogonal-family circle; exact map ``cone(pattern, r0=r0)`` per
    region (they agree on the interface).  None for any other scene."""
    from .cones import cone
    from .patterns import LogSpiral

    sc = asm.scene
    if len(asm.names) != 2 or len(sc.interfaces) != 1 or sc.interfaces[0].family != "orthogonal":
        return None
    pa, pb = (asm.patterns[n] for n in asm.names)
    if not (isinstance(pa, LogSpiral) and isinstance(pb, LogSpiral)) or pa.center != pb.center:
        return None
    if not math.isclose(pa.alpha_const, -pb.alpha_const) or abs(math.sin(2 * pa.alpha_const)) < 1e-9:
        return None
    if not _one_lce(asm):
        return None
    r0 = float(np.hypot(*(np.asarray(sc.interfaces[0].through) - np.asarray(pa.center))))
    ca, cb = cone(pa, asm.material, r0=r0), cone(pb, asm.material, r0=r0)
    if ca.kind != "cone":
        return None
    X = asm.model.X
    vmask = outside_vertices(asm) if vmask is None else vmask
    exact = np.where((vertex_regions(asm) == 0)[:, None], ca.map(X), cb.map(X))
    r_min = cone_r_min(asm.model.thickness)
    fit = fit_cone_half_angle(X, x, center=pa.center, r_min=r_min)
    return TwistedConeCheck(shape_rms=shape_rms(x, exact, vmask), single_cone_rms=shape_rms(x, ca.map(X), vmask),
                            half_angle_deg=math.degrees(fit["half_angle"]), exact_deg=math.degrees(ca.half_angle),
                            half_angle_error_deg=math.degrees(fit["half_angle"] - ca.half_angle), r0=r0,
                            twist_b=[ca.twist_b, cb.twist_b], r_min=r_min)


@dataclass
class TwoConeCheck:
    """Two circle patterns across one hyperbolic / elliptic twinning interface: :func:`shape_rms` to the
    closest :func:`two_cone_candidates` entry (``branch``: its label; ``relative``: ``"up2=up1"`` or
    ``"up2=not up1"``; ``center1``: the pattern whose centre is cone 1's) and every candidate's distance
    (or the reason it has no consistent placement)."""

    family: str
    shape_rms: float
    branch: str
    relative: str
    center1: str
    candidates: Dict[str, dict] = field(default_factory=dict)


def _two_circle_interface(asm):
    from .patterns import Circle

    sc = asm.scene
    if len(asm.names) != 2 or len(sc.interfaces) != 1:
        return None
    spec = sc.interfaces[0]
    if spec.family not in ("orthogonal", "bisector") or not all(isinstance(asm.patterns[n], Circle) for n in asm.names):
        return None
    return spec if _one_lce(asm) else None


def _one_lce(asm) -> bool:
    """Every region is of the sheet's LCE (the exact references assume one material)."""
    from .patterns import LCE

    return isinstance(asm.material, LCE) and all(asm.material_of(n) == asm.material for n in asm.names)


def two_cone_candidates(asm) -> Dict[str, object]:
    """The exact two-cone isometries of a two-circle scene (:func:`morphsim.two_cone_isometry`, hyperbolic
    for the orthogonal family, elliptic for the bisector one): every assignment of the centres and both
    ``up`` choices, ``{label: TwoConeIsometry or the ValueError's message}``, labels like
    ``"1=A up1=True up2=False"``.  Empty for other scenes."""
    from .cones import two_cone_isometry

    spec = _two_circle_interface(asm)
    if spec is None:
        return {}
    family = {"orthogonal": "hyperbolic", "bisector": "elliptic"}[spec.family]
    out = {}
    for n1, n2 in (tuple(asm.names), tuple(asm.names[::-1])):
        c1, c2 = (tuple(float(v) for v in asm.patterns[n].center) for n in (n1, n2))
        for up1 in (True, False):
            for up2 in (True, False):
                try:
                    out[f"1={n1} up1={up1} up2={up2}"] = two_cone_isometry(c1, c2, asm.material, family, spec.through,
                                                                           up1=up1, up2=up2)
                except ValueError as exc:
                    out[f"1={n1} up1={up1} up2={up2}"] = str(exc)[:120]
    return out


def two_cone_check(asm, x, vmask=None) -> Optional[TwoConeCheck]:
    """Distance to the closest exact two-cone isometry (:class:`TwoConeCheck`); None for other scenes or
    when no candidate has a consistent placement.  Ties (to a relative 1e-9) keep the first candidate: the
    mirror makes ``(up1, up2)`` and ``(not up1, not up2)`` equally close, and for two equal circles the
    swapped assignment is the same surface."""
    cands = two_cone_candidates(asm)
    if not cands:
        return None
    X = asm.model.X
    vmask = outside_vertices(asm) if vmask is None else vmask
    table, best = {}, None
    for label, iso in cands.items():
        if isinstance(iso, str):
            table[label] = {"error": iso}
            continue
        rms = shape_rms(x, iso.map(X), vmask)
        table[label] = {"shape_rms": rms}
        if best is None or rms < best[0] * (1.0 - 1e-9):         # a tie (to rounding) keeps the first
            best = (rms, label, iso)
    if best is None:
        return None
    rms, label, iso = best
    family = {"orthogonal": "hyperbolic", "bisector": "elliptic"}[asm.scene.interfaces[0].family]
    return TwoConeCheck(family=family, shape_rms=rms, branch=label, relative="up2=up1" if iso.up1 == iso.up2
                        else "up2=not up1", center1=label.split()[0][2:], candidates=table)


# ----------------------------------------------------------------------------------------------
# crease curvature
# ----------------------------------------------------------------------------------------------
def crease_strip(thickness: float, edge: float) -> float:
    """Half-width of the strip around an interface whose angle deficits are summed:
    ``max(10 h, 3 edge)`` -- the interface's blunted zone (the strain mask's 10 h, where the bending
    spreads the crease), and at least three rows of vertices on each side on a coarse mesh."""
    return max(BLUNT_FACTOR * float(thickness), CREASE_STRIP_EDGES * float(edge))


def crease_bin_length(edge: float) -> float:
    """Target bin length along an interface: ``max(0.1, 3 edge)``.  A bin holds at least three interface
    vertices (the binned deficits scatter by about one vertex's share per bin end), and stays at 0.1
    (a twentieth of the disc diameter) on fine meshes, so that this sampling noise falls with the edge
    and the error converges; below ~0.1 the profile is smeared by the strip anyway."""
    return max(CREASE_BIN_MIN, CREASE_BIN_EDGES * float(edge))


@dataclass
class CreaseProfile:
    """Measured against predicted concentrated Gaussian curvature along one interface (see
    :func:`crease_profiles`).  Arrays are per bin (``l``: bin centres, reference arc length); ``used``
    marks the bins the errors are over; dense ``dense_l`` / ``dense_f`` is the prediction on the curve
    points (NaN between pieces)."""

    interface: int
    between: List[str]
    family: str
    kind: str
    left: str
    right: str
    side_agreement: float
    strip: float
    bin: float
    l: np.ndarray
    measured: np.ndarray
    predicted: np.ndarray
    crease_gc_bin: np.ndarray
    bulk: np.ndarray
    programmed_crease: np.ndarray
    used: np.ndarray
    bins_used: int
    pred_rms: float
    rms_abs: float
    l2_rel: Optional[float]
    total_measured: float
    total_predicted: float
    programmed_vs_crease_gc_l2: Optional[float]
    closed_form_max_rel: Optional[float]
    paper_sign_l2_rel: Optional[float]
    dense_l: np.ndarray
    dense_f: np.ndarray


def crease_error(measured, predicted, used, widths):
    """Length-weighted errors over the ``used`` bins: ``(l2_rel, rms_abs, pred_rms)`` with
    ``rms_abs = sqrt(sum w (m - p)^2 / sum w)``, ``pred_rms = sqrt(sum w p^2 / sum w)`` (rad / length) and
    ``l2_rel = rms_abs / pred_rms``, None when ``pred_rms < ZERO_GC`` (a zero prediction has no relative
    error).  ``widths``: bin lengths (the weights; the discrete L2 norm along the curve).  NaN without
    used bins."""
    u = np.asarray(used, bool)
    if not np.any(u):
        return None, math.nan, math.nan
    w = np.asarray(widths, float)[u]
    m, p = np.asarray(measured, float)[u], np.asarray(predicted, float)[u]
    rms_abs = float(np.sqrt(np.sum(w * (m - p) ** 2) / np.sum(w)))
    pred_rms = float(np.sqrt(np.sum(w * p ** 2) / np.sum(w)))
    return (rms_abs / pred_rms if pred_rms >= ZERO_GC else None), rms_abs, pred_rms


def interface_sides(asm, i: int):
    """``(left region, right region, agreement)`` of interface ``i`` from the mesh's oriented interface
    edges (the majority region on each side; ``agreement``: the fraction of edges that agree with both),
    or None when the mesh holds no edge of it."""
    sel = np.asarray(asm.mesh.curve_id) == i
    lr = np.asarray(asm.mesh.region)[asm.mesh.interface_tris[sel, 0]]
    rr = np.asarray(asm.mesh.region)[asm.mesh.interface_tris[sel, 1]]
    if not len(lr):
        return None
    left, right = int(np.bincount(lr).argmax()), int(np.bincount(rr).argmax())
    return left, right, float(np.mean((lr == left) & (rr == right)))


def _crease_kind(pl, pr, family, ml=None, mr=None):
    """The ``crease_gc`` kind of an interface between patterns ``pl``, ``pr`` of materials ``ml``, ``mr``, or
    None where it has no prediction: both sides passive, a gel side, or two LCEs of different stretches."""
    from .patterns import LCE, Passive

    passive = [isinstance(p, Passive) for p in (pl, pr)]
    if all(passive):
        return None
    active = [m for p, m in ((pl, ml), (pr, mr)) if not isinstance(p, Passive)]
    if any(m is not None and not isinstance(m, LCE) for m in active) or (len(active) == 2 and ml != mr):
        return None
    if any(passive):
        return "active_passive"
    return "continuous" if family == "continuous" else "twinning"


def _split_at_centres(points, centres, radius):
    """Pieces (>= 6 points) of a polyline with the points within ``radius`` of any centre removed, each
    with the arc length (along the whole polyline) of its first point."""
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
    return pieces


def _closed_form(asm, spec, pl, P, material):
    """Eq. 4.9 / 4.10 at the curve points when the scene is the paper's standard configuration (two
    log-spirals at (-c, 0) and (c, 0), the interface x = 0 or y = 0), else None."""
    from .curvature import spiral_continuous_gc_example, spiral_twinning_gc_example
    from .patterns import LogSpiral

    pa, pb = (asm.patterns[n] for n in spec.between)
    if not (isinstance(pa, LogSpiral) and isinstance(pb, LogSpiral)):
        return None
    ca, cb = np.asarray(pa.center, float), np.asarray(pb.center, float)
    c = float(cb[0])
    if not (ca[1] == 0 and cb[1] == 0 and ca[0] == -cb[0] and c > 0):
        return None
    # crease_gc is invariant under reversing the traversal together with swapping the sides, and changes
    # sign when the patterns swap sides
    sign = 1.0 if pl is pa else -1.0
    if spec.family == "continuous" and pa.alpha_const == pb.alpha_const and np.allclose(P[:, 1], 0, atol=1e-9):
        # eq. 4.10's sign: the spiral at (-c, 0) above the axis, traversal towards +x
        return sign * np.sign(np.median(np.diff(P[:, 0]))) * spiral_continuous_gc_example(P[:, 0], pa.alpha_const, c,
                                                                                         material)
    if spec.family != "continuous" and pa.alpha_const == -pb.alpha_const and np.allclose(P[:, 0], 0, atol=1e-9):
        # eq. 4.9: the spiral at (-c, 0) with +alpha fills x < 0, on the left of the upward traversal
        return sign * np.sign(np.median(np.diff(P[:, 1]))) * spiral_twinning_gc_example(P[:, 1], pa.alpha_const, c,
                                                                                       material)
    return None


def _predict_dense(asm, spec, pl, pr, kind, P, radius, material):
    """The prediction on the pieces of the curve ``P`` farther than ``radius`` from every centre (it
    diverges at the centres): ``(L, F, F_paper, closed_form_max_rel)`` -- arc lengths and ``crease_gc``,
    NaN between pieces; ``F_paper`` eq. 4.5 with the paper's printed sign of the ``xi'`` term (twinning
    only, else None); the largest relative difference of ``crease_gc`` to eq. 4.9 / 4.10 (None unless
    the scene is their configuration)."""
    from .curvature import crease_gc

    Ls, Fs, Fp, cf_err = [], [], [], []
    for piece, a0 in _split_at_centres(P, [np.asarray(c) for c in asm.centers], radius):
        try:
            l, f = crease_gc(pl, pr, material, piece, kind=kind)
        except ValueError:
            continue
        Ls += [a0 + l, [np.nan]]
        Fs += [f, [np.nan]]
        if kind == "twinning":
            Fp += [2 * crease_gc(pl, pr, material, piece, kind="continuous")[1] - f, [np.nan]]
        cf = _closed_form(asm, spec, pl, piece, material)
        if cf is not None:
            fin = np.isfinite(cf) & np.isfinite(f)
            cf_err.append(float(np.max(np.abs(cf[fin] - f[fin])) / max(np.max(np.abs(cf[fin])), ZERO_GC)))
    L = np.concatenate(Ls) if Ls else np.array([np.nan])
    F = np.concatenate(Fs) if Fs else np.array([np.nan])
    return L, F, (np.concatenate(Fp) if Fp else None), (max(cf_err) if cf_err else None)


def _bin_means(L, F, edges) -> np.ndarray:
    """Mean of the dense samples ``F(L)`` over each bin (trapezoid integral / bin length), NaN where the
    samples cover less than 80 % of the bin (or fewer than 3 fall in it)."""
    from .curvature import total_gc

    out = np.full(len(edges) - 1, np.nan)
    ok = np.isfinite(L) & np.isfinite(F)
    for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        m = ok & (L >= a) & (L <= b)
        if np.count_nonzero(m) >= 3 and (L[m].max() - L[m].min()) > 0.8 * (b - a):
            q = np.linspace(a, b, 33)
            out[j] = total_gc(q, np.interp(q, L[m], F[m])) / (b - a)
    return out


def _dual_segment_sums(s, values, total, edges, closed):
    """Per bin, the sum of ``values`` at curve points of arc length ``s`` (vertices on the curve), each
    spread uniformly over its dual segment (half-way to its neighbours along the curve; periodic when
    ``closed``); NaN values are skipped.  Spreading, rather than putting each value at its point, keeps a
    bin edge that falls on a vertex from moving a whole vertex's share into one bin."""
    ok = np.isfinite(values) & np.isfinite(s)
    s, v = np.asarray(s, float)[ok], np.asarray(values, float)[ok]
    out = np.zeros(len(edges) - 1)
    if len(s) < 2:
        return out
    o = np.argsort(s)
    s, v = s[o], v[o]
    if closed:
        prev, nxt = np.r_[s[-1] - total, s[:-1]], np.r_[s[1:], s[0] + total]
    else:
        prev, nxt = np.r_[2 * s[0] - s[1], s[:-1]], np.r_[s[1:], 2 * s[-1] - s[-2]]
    lo, hi = 0.5 * (prev + s), 0.5 * (s + nxt)
    a, b = edges[:-1][None, :], edges[1:][None, :]
    for shift in ((-total, 0.0, total) if closed else (0.0,)):
        frac = np.clip(np.minimum(hi[:, None] + shift, b) - np.maximum(lo[:, None] + shift, a), 0.0, None)
        out += (v / np.maximum(hi - lo, 1e-300)) @ frac
    return out


def _measure(asm, x, i, Pc, closed, strip, edges):
    """Binned angle deficits per reference length within ``strip`` of interface ``i``: of the deformed
    sheet (``measured``), and of the programmed metric (rest lengths) off the interface (``bulk``, the
    smooth Gaussian curvature the strip holds besides the crease) and on it (``programmed``).  The
    interface's own vertices count over their dual segments along it (:func:`_dual_segment_sums`), every
    other vertex in the strip at its closest point (:func:`morphsim.analysis.profile_along_curve`)."""
    from .analysis import length_angle_deficits, profile_along_curve, vertex_angle_deficits
    from .polyline import closest_on_polyline

    V, T = asm.model.X, asm.model.T
    mesh = asm.mesh
    ids = np.unique(mesh.interface_edges[np.asarray(mesh.curve_id) == i].reshape(-1))
    on = np.zeros(len(V), bool)
    on[ids] = True
    s = closest_on_polyline(V[ids], Pc, closed=closed)[1]
    total = float(np.sum(np.linalg.norm(np.diff(np.vstack([Pc, Pc[:1]]) if closed else Pc, axis=0), axis=1)))
    widths = np.diff(edges)
    out = []
    for d in (vertex_angle_deficits(x, T), length_angle_deficits(asm.programmed.rest1, T, len(V))):
        lc, off = profile_along_curve(V, np.where(on, np.nan, d), Pc, strip, edges, closed=closed)
        out.append((off, _dual_segment_sums(s, d[ids], total, edges, closed) / widths))
    (m_off, m_on), (p_off, p_on) = out
    return lc, m_off + m_on, p_off, p_on


def _used_bins(asm, P, arc, lc, strip, bin_len):
    """Bins whose whole strip region (within ``strip + bin/2`` of the bin's midpoint) lies inside the domain
    and outside the blunted discs (10 h) around the pattern centres and the junctions of interfaces."""
    clear = strip + 0.5 * bin_len
    mid = np.stack([np.interp(lc, arc, P[:, 0]), np.interp(lc, arc, P[:, 1])], -1)
    use = asm.domain.level(mid) > clear
    for c in [np.asarray(c) for c in asm.centers] + junctions(asm):
        use &= np.hypot(*(mid - c).T) > BLUNT_FACTOR * asm.model.thickness + clear
    return use


def _programmed_l2(prog, crease_bin, use, bin_len):
    """L2-relative distance of the programmed metric's crease deficits to ``crease_gc``, in groups of bins
    at least 0.2 long (its deficits sit on the interface vertices only: grouping against aliasing)."""
    g = max(1, int(round(0.2 / bin_len)))
    pc = np.isfinite(prog) & np.isfinite(crease_bin) & use
    k = len(pc) // g * g
    grp = pc[:k].reshape(-1, g).all(axis=1)
    if not np.any(grp):
        return None
    pg = prog[:k].reshape(-1, g)[grp].sum(axis=1)
    cg = crease_bin[:k].reshape(-1, g)[grp].sum(axis=1)
    if np.sqrt(np.mean(cg ** 2)) / g < ZERO_GC:
        return None
    return float(np.sqrt(np.sum((pg - cg) ** 2) / np.sum(cg ** 2)))


def _interface_bins(itf, bin_len):
    """The interface's polyline without repeated points, the open part for binning, closedness, arc
    lengths and equal bin edges of about ``bin_len``."""
    P = np.asarray(itf.points, float)
    P = P[np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-12]]   # a continued curve repeats a centre
    closed = bool(getattr(itf, "closed", False)) and np.allclose(P[0], P[-1])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    edges = np.linspace(0.0, arc[-1], max(1, int(round(arc[-1] / bin_len))) + 1)
    return P, (P[:-1] if closed else P), closed, arc, edges


def crease_profile(asm, x, i: int, strip: Optional[float] = None, bin_len: Optional[float] = None):
    """:class:`CreaseProfile` of interface ``i`` (None for an interface between two passive regions or one
    the mesh does not hold).

    The one definition of the crease-curvature error, per unit reference length:

    * **measured**: the angle deficits of the deformed mesh (:func:`morphsim.analysis.vertex_angle_deficits`)
      at the interior vertices within ``strip`` (default :func:`crease_strip`, ``max(10 h, 3 edge)``) of the
      interface, summed in equal bins of about ``bin_len`` along it (default :func:`crease_bin_length`,
      ``max(0.1, 3 edge)``) and divided by the bin length; the interface's own vertices over their dual
      segments along it, the others at their closest point on it;
    * **predicted**: :func:`morphsim.crease_gc` with the pattern on the left of the curve's point order as
      pattern 1 (the sides read from the mesh's oriented interface edges; a passive side: eq. 4.3), averaged
      over the same bins, plus the strip's smooth Gaussian curvature off the interface (the programmed
      metric's angle deficits there: zero up to discretisation for log-spirals, not for alpha(r) patterns);
    * **used bins**: those whose whole strip region lies inside the domain and outside the blunted discs
      (10 h) around the pattern centres and junctions -- bin midpoint farther than ``strip + bin/2`` from
      the boundary and ``10 h + strip + bin/2`` from those points (the tips' own curvature; boundary
      vertices have no deficit);
    * **error**: :func:`crease_error`, the length-weighted L2 norm of measured - predicted over the used
      bins relative to that of the prediction (an absolute rms when the prediction is ~0, ``ZERO_GC``).
    """
    h, edge = asm.model.thickness, asm.scene.edge
    strip = crease_strip(h, edge) if strip is None else float(strip)
    bin_len = crease_bin_length(edge) if bin_len is None else float(bin_len)
    itf, spec = asm.interfaces[i], asm.scene.interfaces[i]
    sides = interface_sides(asm, i)
    if sides is None:
        return None
    left, right, agree = sides
    from .patterns import Passive

    pl, pr = asm.region_pattern(left), asm.region_pattern(right)
    ml, mr = asm.material_of(asm.names[left]), asm.material_of(asm.names[right])
    kind = _crease_kind(pl, pr, spec.family, ml, mr)
    if kind is None:
        return None
    P, Pc, closed, arc, edges = _interface_bins(itf, bin_len)
    widths = np.diff(edges)
    lc, meas, bulk, prog = _measure(asm, x, i, Pc, closed, strip, edges)
    L, F, Fp, cf_err = _predict_dense(asm, spec, pl, pr, kind, P, BLUNT_FACTOR * h,
                                      mr if isinstance(pl, Passive) else ml)
    crease_bin = _bin_means(L, F, edges)
    pred = crease_bin + bulk
    use = np.isfinite(pred) & np.isfinite(meas) & _used_bins(asm, P, arc, lc, strip, float(widths[0]))
    l2, rms_abs, pred_rms = crease_error(meas, pred, use, widths)
    paper_l2 = None
    if Fp is not None:
        paper = _bin_means(L, Fp, edges) + bulk
        pu = use & np.isfinite(paper)
        paper_l2 = crease_error(meas, paper, pu, widths)[0] if np.any(pu) else None
    return CreaseProfile(
        interface=i, between=list(spec.between), family=spec.family, kind=kind, left=asm.names[left],
        right=asm.names[right], side_agreement=agree, strip=strip, bin=float(widths[0]), l=lc, measured=meas,
        predicted=pred, crease_gc_bin=crease_bin, bulk=bulk, programmed_crease=prog, used=use,
        bins_used=int(np.count_nonzero(use)), pred_rms=pred_rms, rms_abs=rms_abs, l2_rel=l2,
        total_measured=float(np.sum((meas * widths)[use])), total_predicted=float(np.sum((pred * widths)[use])),
        programmed_vs_crease_gc_l2=_programmed_l2(prog, crease_bin, use, float(widths[0])),
        closed_form_max_rel=cf_err, paper_sign_l2_rel=paper_l2, dense_l=L, dense_f=F)


def crease_profiles(asm, x, strip: Optional[float] = None, bin_len: Optional[float] = None) -> List[CreaseProfile]:
    """:func:`crease_profile` of every interface with a director pattern on at least one side."""
    out = [crease_profile(asm, x, i, strip, bin_len) for i in range(len(asm.interfaces))]
    return [c for c in out if c is not None]
