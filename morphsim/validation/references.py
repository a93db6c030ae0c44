"""Comparisons of a simulated sheet with what the theory predicts: the checks behind the validation table
(``morphsim check-scenes``, ``tools/validate_scenes.py``), the error-against-run-time sweep
(``tools/error_vs_runtime.py``) and the gallery.  Pure functions of an assembled scene
(:class:`morphsim.pipeline.assemble.Assembly`) and a deformed state ``x`` (n, 3); no I/O, no simulation.

Units and conventions
---------------------
* Lengths in the scene's length unit (the shipped scenes: disc radius 1); angles in radians unless a
  name ends in ``_deg``; concentrated Gaussian curvature per unit *reference* length in rad / length.
* **Blunted zones**: 10 thicknesses ``h`` around the pattern centres and the interfaces
  (:meth:`Assembly.outside_blunted`, :func:`morphsim.sim.measures.blunted_mask`).  The vertices "outside"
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
from morphsim.validation.sheet import junctions, outside_vertices, vertex_regions

__all__ = ["Branch", "centre_branches", "fit_cone_half_angle", "shape_rms", "cone_r_min", "ConeCheck",
           "cone_check", "TwistedConeCheck", "twisted_cone_check", "TwoConeCheck", "two_cone_candidates",
           "two_cone_check", "rim_plane"]

#: cone fit: the rings start at max(CONE_R_MIN, CONE_R_MIN_H * thickness)
CONE_R_MIN = 0.2
CONE_R_MIN_H = 12.0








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
    from morphsim.geometry.align import rigid_align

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
    from morphsim.theory.cones import cone
    from morphsim.theory.patterns import LCE, LogSpiral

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
    surface (:func:`morphsim.validation.targets.surface_distance`, over the vertices outside the blunted zones):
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
    from morphsim.scene.designed import pattern_design
    from morphsim.validation.targets import surface_distance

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
    from morphsim.theory.cones import cone
    from morphsim.theory.patterns import LogSpiral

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
    from morphsim.theory.patterns import Circle

    sc = asm.scene
    if len(asm.names) != 2 or len(sc.interfaces) != 1:
        return None
    spec = sc.interfaces[0]
    if spec.family not in ("orthogonal", "bisector") or not all(isinstance(asm.patterns[n], Circle) for n in asm.names):
        return None
    return spec if _one_lce(asm) else None


def _one_lce(asm) -> bool:
    """Every region is of the sheet's LCE (the exact references assume one material)."""
    from morphsim.theory.patterns import LCE

    return isinstance(asm.material, LCE) and all(asm.material_of(n) == asm.material for n in asm.names)


def two_cone_candidates(asm) -> Dict[str, object]:
    """The exact two-cone isometries of a two-circle scene (:func:`morphsim.two_cone_isometry`, hyperbolic
    for the orthogonal family, elliptic for the bisector one): every assignment of the centres and both
    ``up`` choices, ``{label: TwoConeIsometry or the ValueError's message}``, labels like
    ``"1=A up1=True up2=False"``.  Empty for other scenes."""
    from morphsim.theory.cones import two_cone_isometry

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


































