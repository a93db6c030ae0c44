"""Crease curvature of a simulated sheet along each traced interface: the measured profile (angle deficits
in bins along the interface) against crease_gc, and its error."""
from __future__ import annotations
import math
from dataclasses import dataclass
from typing import List, Optional
import numpy as np
from morphsim.validation.sheet import BLUNT_FACTOR, ZERO_GC, junctions


#: crease measurement: strip at least this many mesh edges wide on each side; bins this many edges long,
#: and never shorter than CREASE_BIN_MIN (scene length unit)
CREASE_STRIP_EDGES = 3.0


CREASE_BIN_EDGES = 3.0


CREASE_BIN_MIN = 0.1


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
    from morphsim.theory.patterns import LCE, Passive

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
    from morphsim.theory.curvature import spiral_continuous_gc_example, spiral_twinning_gc_example
    from morphsim.theory.patterns import LogSpiral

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
    from morphsim.theory.curvature import crease_gc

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
    from morphsim.theory.curvature import total_gc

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
    other vertex in the strip at its closest point (:func:`morphsim.sim.measures.profile_along_curve`)."""
    from morphsim.sim.measures import length_angle_deficits, profile_along_curve, vertex_angle_deficits
    from morphsim.geometry.polyline import closest_on_polyline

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

    * **measured**: the angle deficits of the deformed mesh (:func:`morphsim.sim.measures.vertex_angle_deficits`)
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
    from morphsim.theory.patterns import Passive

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
