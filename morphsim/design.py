"""Inverse design (issue 13): from a target surface of revolution to the axisymmetric LCE pattern (or gel
swelling field) that makes it, from a target crease curvature to the twinned pair of log-spiral patterns,
and the comparison of a simulated sheet with the target.

Public API
----------
* :func:`revolution` ``(profile, material, radius=None, center=(0, 0), handedness=1)`` -> an
  :class:`~morphsim.revolution.LCEDesign` (``.pattern`` an :class:`~morphsim.Axisymmetric`,
  ``.reachable_radius``, ``.predicted()`` the forward map's surface, ``.target_map(points)``) for an
  :class:`~morphsim.LCE`, or a :class:`~morphsim.revolution.GelDesign` for a :class:`~morphsim.Gel` (its
  ``lam``, a number, is the stretch at the centre).  ``profile``: a named target as in a scene file
  (``{"sphere": {"radius": 1.5}}``, ``{"paraboloid": {"curvature": 1.0}}``, ``{"gaussian": {"height": 0.3,
  "width": 0.4}}``, ``{"cone": {"half_angle": 1.0}}``, ``{"catenoid": {"neck": 0.5}}``, ``{"points": [[rho,
  f], ...]}``), an ``(N, 2)`` array of ``(rho, f)`` samples, or a :class:`~morphsim.revolution.Profile`.
* :func:`crease` (in :mod:`morphsim.crease_design`): the twinned log-spiral pair for a target total crease
  curvature or a target profile along the interface.
* :func:`surface_distance`: a simulated sheet against the target surface, after rigid alignment.

The maths (forward and inverse maps, reachability) is :mod:`morphsim.revolution`; its derivation is there.
Lengths in the scene's unit, angles in radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .patterns import LCE, Gel, check_positive
from . import revolution as rv

__all__ = ["DesignError", "parse_target", "revolution", "crease", "surface_distance", "SurfaceDistance",
           "TARGET_KINDS", "domain_extent", "scene_swelling", "scene_gel_design", "pattern_design"]


class DesignError(ValueError):
    """A bad or unreachable design target: the message names the key, the value and what is allowed."""


#: named targets: kind -> (required parameters, optional parameters)
TARGET_KINDS = {
    "sphere": (("radius",), ()),
    "paraboloid": (("curvature",), ()),
    "gaussian": (("height", "width"), ()),
    "cone": (("half_angle",), ()),
    "catenoid": (("neck",), ("height",)),
    "points": ((), ()),
}


def _num(v, path, positive=True, nonzero=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise DesignError(f"{path} = {v!r}: expected a finite number")
    v = float(v)
    if positive and v <= 0:
        raise DesignError(f"{path} = {v!r}: must be > 0")
    if nonzero and v == 0:
        raise DesignError(f"{path} = {v!r}: must be non-zero (> 0 a bump, < 0 a dimple)")
    return v


def parse_target(target, path: str = "profile"):
    """``(profile, handedness)`` of a target: a mapping with exactly one of :data:`TARGET_KINDS` (and
    optionally ``handedness: 1 | -1``, the sign of ``alpha``), an ``(N, 2)`` array of ``(rho, f)``, or a
    :class:`~morphsim.revolution.Profile`.  Raises :class:`DesignError` naming ``path``."""
    if isinstance(target, rv.Profile):
        return target, 1
    if not isinstance(target, dict):
        try:
            arr = np.asarray(target, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.ndim != 2:
            raise DesignError(f"{path} = {target!r}: expected a mapping with one of {', '.join(TARGET_KINDS)} "
                              "(e.g. {sphere: {radius: 1.5}}) or an (N, 2) array of (rho, f) samples")
        try:
            return rv.profile_from_points(arr, path), 1
        except rv.ProfileError as exc:
            raise DesignError(str(exc)) from None
    hand = target.get("handedness", 1)
    if hand not in (1, -1) or isinstance(hand, bool):
        raise DesignError(f"{path}.handedness = {hand!r}: allowed: 1 or -1 (the sign of alpha: mirror twists)")
    kinds = [k for k in target if k != "handedness"]
    if len(kinds) != 1 or kinds[0] not in TARGET_KINDS:
        raise DesignError(f"{path} = {target!r}: expected exactly one of {', '.join(TARGET_KINDS)} "
                          "(and optionally handedness)")
    kind = kinds[0]
    spec = target[kind]
    kp = f"{path}.{kind}"
    if kind == "points":
        try:
            return rv.profile_from_points(spec, kp), hand
        except rv.ProfileError as exc:
            raise DesignError(str(exc)) from None
    if not isinstance(spec, dict):
        raise DesignError(f"{kp} = {spec!r}: expected a mapping of {', '.join(TARGET_KINDS[kind][0])}")
    req, opt = TARGET_KINDS[kind]
    for k in spec:
        if k not in req + opt:
            raise DesignError(f"{kp}.{k}: unknown key; allowed keys: {', '.join(req + opt)}")
    for k in req:
        if k not in spec:
            raise DesignError(f"{kp}.{k}: missing (required); allowed keys: {', '.join(req + opt)}")
    if kind == "sphere":
        return rv.sphere(_num(spec["radius"], f"{kp}.radius")), hand
    if kind == "paraboloid":
        return rv.paraboloid(_num(spec["curvature"], f"{kp}.curvature")), hand
    if kind == "gaussian":
        return rv.gaussian(_num(spec["height"], f"{kp}.height", positive=False, nonzero=True),
                           _num(spec["width"], f"{kp}.width")), hand
    if kind == "cone":
        a = _num(spec["half_angle"], f"{kp}.half_angle")
        if a > math.pi / 2:
            raise DesignError(f"{kp}.half_angle = {a!r}: must be in (0, pi/2] radians")
        return rv.cone_profile(a), hand
    return rv.catenoid(_num(spec["neck"], f"{kp}.neck"),
                       _num(spec["height"], f"{kp}.height") if "height" in spec else None), hand


def _material_text(material) -> str:
    return f"lambda_par {material.lambda_par:g}, lambda_perp {material.lambda_perp:.4g}"


def revolution(profile, material, radius: Optional[float] = None, center=(0.0, 0.0), handedness: Optional[int] = None,
               lam_range=None, path: str = "profile"):
    """The axisymmetric pattern (LCE) or swelling field (Gel) whose programmed metric is isometric to the
    target surface of revolution ``profile`` (see the module doc for the accepted forms).

    ``material``: :class:`~morphsim.LCE` -> :class:`~morphsim.revolution.LCEDesign`; :class:`~morphsim.Gel`
    with a number ``lam`` (the stretch at the centre; ``lam_range``: the stretches the gel can reach) ->
    :class:`~morphsim.revolution.GelDesign`.  ``radius``: the reference radius the pattern must cover (a disc
    of that radius about ``center``); :class:`DesignError` if the target is not reachable that far, naming
    the reachable radius.  ``handedness`` (LCE): +1 or -1, the sign of ``alpha`` (default: the target's, else
    +1)."""
    prof, hand = parse_target(profile, path)
    try:
        if isinstance(material, Gel):
            if callable(material.lam):
                raise DesignError(f"material = {material!r}: expected a Gel with a number lam (the stretch at the "
                                  "centre); the design returns the stretch field")
            d = rv.design_gel(prof, material.lam, lam_range, center)
            what = f"{prof.text} with a gel of central stretch {material.lam:g}"
            if lam_range is not None:
                what += f" and stretches in [{d.lam_range[0]:g}, {d.lam_range[1]:g}]"
        elif isinstance(material, LCE):
            d = rv.design_lce(prof, material, center, handedness=handedness or hand)
            what = f"{prof.text} with {_material_text(material)}"
        else:
            raise DesignError(f"material = {material!r}: expected a morphsim.LCE or morphsim.Gel")
    except rv.ProfileError as exc:
        raise DesignError(str(exc).replace("target:", f"{path}:", 1)) from None
    if radius is not None:
        R = check_positive("radius", radius)
        if R > d.reachable_radius * (1 + 1e-9):
            raise DesignError(f"{path}: {what} is reachable out to reference radius {d.reachable_radius:.4g}, "
                              f"{d.limit}; radius = {R:g} exceeds it: design a smaller disc, or a target with "
                              "less curvature" + (", or a material with more contrast (lambda_par further from 1)"
                                                  if isinstance(material, LCE) else ", or widen lam_range"))
    d.text = what
    return d


def crease(material, **target):
    """The twinned log-spiral pair for a crease target: :func:`morphsim.crease_design.crease` (``total=`` or
    ``profile=``, ``half_length``, ``spacing``, ``cones_only``)."""
    from .crease_design import crease as _crease

    return _crease(material, **target)


# ----------------------------------------------------------------------------------------------
# a scene's designed patterns
# ----------------------------------------------------------------------------------------------
def domain_extent(domain_spec, dom, center) -> float:
    """Largest distance (scene length unit) from ``center`` to a point of the domain (``domain_spec``: the
    scene's ``(kind, values)``; ``dom``: its :mod:`morphsim.domain` object)."""
    kind, v = domain_spec
    c = np.asarray(center, float)
    if kind == "disc":
        return float(np.hypot(*(np.asarray(v["center"]) - c)) + v["radius"])
    if kind == "rectangle":
        cx, cy = v["center"]
        corners = np.array([[cx + sx * v["width"] / 2, cy + sy * v["height"] / 2] for sx in (-1, 1) for sy in (-1, 1)])
        return float(np.max(np.hypot(*(corners - c).T)))
    if kind == "polygon" and "vertices" in v:
        return float(np.max(np.hypot(*(np.asarray(v["vertices"], float) - c).T)))
    b = dom.boundary(1e-3 * dom.bbox_diag())
    return float(np.max(np.hypot(*(b - c).T)) + 1e-3 * dom.bbox_diag())


def _domain_key(domain_spec) -> str:
    kind, v = domain_spec
    return {"disc": f"domain.disc.radius = {v.get('radius')!r}", "rectangle": "domain.rectangle",
            "ellipse": "domain.ellipse", "polygon": "domain.polygon"}.get(kind, "the sheet")


def _scene_error(exc):
    from .scene import SceneError

    return SceneError(str(exc))


def scene_target(target, path: str) -> dict:
    """Validate a scene's ``patterns.<P>.target`` (the :func:`parse_target` forms as YAML); returns it as a
    plain mapping.  Raises :class:`~morphsim.SceneError` naming ``path``."""
    if not isinstance(target, dict):
        raise _scene_error(f"{path} = {target!r}: expected a mapping with one of {', '.join(TARGET_KINDS)}, e.g. "
                           "{sphere: {radius: 1.5}}")
    try:
        parse_target(target, path)
    except DesignError as exc:
        raise _scene_error(exc) from None
    return dict(target)


_CACHE: dict = {}


def _lce_of(spec, material=None):
    """The LCE of a designed pattern: ``material`` (the region's material object) or its spec's."""
    if isinstance(material, LCE):
        return material
    m = spec.material
    if m is None or getattr(m, "kind", "lce") != "lce":
        kind = getattr(m, "kind", None)
        raise _scene_error(f"patterns.{spec.name}.kind = 'designed': designs an LCE director; the region's material is "
                           f"{kind!r} (a designed gel swelling is available from morphsim.design.revolution with a Gel)")
    return LCE(m.lambda_par, m.lambda_perp)


def scene_design(spec, material=None):
    """The design of a scene's designed pattern ``spec`` (a PatternSpec; cached on the target, the stretches
    and the centre).  Raises :class:`~morphsim.SceneError` naming ``patterns.<P>.target``."""
    import json

    mat = _lce_of(spec, material)
    key = (json.dumps(spec.target, sort_keys=True, default=str), mat.lambda_par, mat.lambda_perp,
           tuple(float(c) for c in spec.center))
    if key not in _CACHE:
        try:
            _CACHE[key] = revolution(spec.target, mat, center=tuple(spec.center), path=f"patterns.{spec.name}.target")
        except DesignError as exc:
            raise _scene_error(exc) from None
    return _CACHE[key]


def scene_pattern(spec, material=None):
    """The :class:`~morphsim.Axisymmetric` pattern of a designed scene pattern (``make_pattern``'s branch)."""
    return scene_design(spec, material).pattern


SWELLING_KEYS = ("target", "at_center", "range")


def scene_swelling(swelling, path: str) -> dict:
    """Validate a designed gel's ``swelling: {target: <a target as for kind designed>, at_center: 1.0,
    range: [lo, hi]}`` (``at_center``: the linear stretch at the pattern's centre, default 1; ``range``:
    the stretches the gel can reach, default any positive); returns it as a plain mapping with defaults.
    Raises :class:`~morphsim.SceneError` naming ``path``."""
    for k in swelling:
        if k not in SWELLING_KEYS:
            raise _scene_error(f"{path}.{k}: unknown key; allowed keys: {', '.join(SWELLING_KEYS)} (a designed "
                               "swelling), or give swelling a number or an expression in x, y, r")
    if "target" not in swelling:
        raise _scene_error(f"{path}.target: missing (required for a designed swelling); allowed keys: "
                           f"{', '.join(SWELLING_KEYS)}")
    scene_target(swelling["target"], f"{path}.target")
    try:
        lam0 = _num(swelling.get("at_center", 1.0), f"{path}.at_center")
        rng = swelling.get("range")
        if rng is not None:
            if not isinstance(rng, (list, tuple)) or len(rng) != 2:
                raise DesignError(f"{path}.range = {rng!r}: expected [lo, hi], the stretches the gel can reach")
            lo, hi = _num(rng[0], f"{path}.range[0]", positive=False), _num(rng[1], f"{path}.range[1]")
            if not 0 <= lo < lam0 <= hi:
                raise DesignError(f"{path}.range = {list(rng)!r}: expected 0 <= lo < at_center = {lam0:g} <= hi")
            rng = [lo, hi]
    except DesignError as exc:
        raise _scene_error(exc) from None
    return {"target": dict(swelling["target"]), "at_center": lam0, "range": rng}


def scene_gel_design(swelling: dict, center, path: str):
    """The :class:`~morphsim.revolution.GelDesign` of a validated designed swelling (:func:`scene_swelling`)
    about ``center`` (cached).  Raises :class:`~morphsim.SceneError` naming ``path``."""
    import json

    key = ("gel", json.dumps(swelling, sort_keys=True, default=str), tuple(float(c) for c in center))
    if key not in _CACHE:
        try:
            _CACHE[key] = revolution(swelling["target"], Gel(swelling["at_center"]), center=tuple(center),
                                     lam_range=swelling["range"], path=f"{path}.target")
        except DesignError as exc:
            raise _scene_error(exc) from None
    return _CACHE[key]


def pattern_design(spec):
    """The design behind a scene pattern ``spec``: its ``designed`` target's (LCE) or its region's designed
    gel swelling's; None for any other pattern."""
    if spec.kind == "designed":
        return scene_design(spec)
    m = spec.material
    if m is not None and m.kind == "gel" and isinstance(m.swelling, dict):
        return scene_gel_design(m.swelling, spec.center, f"{m.path}.swelling")
    return None


def check_scene_designs(patterns, domain_spec, dom):
    """Every designed pattern (or designed gel swelling) of a scene must reach the whole domain: else
    :class:`~morphsim.SceneError` naming ``patterns.<P>.target`` (or the swelling's key), the domain key, the
    reachable radius and what to change."""
    for spec in patterns.values():
        d = pattern_design(spec)
        if d is None:
            continue
        gel = spec.kind != "designed"
        ext = domain_extent(domain_spec, dom, spec.center)
        if ext > d.reachable_radius * (1 + 1e-9):
            key = f"{spec.material.path}.swelling.target" if gel else f"patterns.{spec.name}.target"
            raise _scene_error(
                f"{key}: {d.text} is reachable out to reference radius {d.reachable_radius:.4g}, "
                f"{d.limit}; {_domain_key(domain_spec)} reaches {ext:.4g} from the pattern centre "
                f"{list(spec.center)}: shrink the domain to within {d.reachable_radius:.4g} of the centre, or choose "
                "a target with less curvature or " + ("widen the swelling's range" if gel else
                                                      "a material with more contrast (lambda_par further from 1)"))


# ----------------------------------------------------------------------------------------------
# simulated against target
# ----------------------------------------------------------------------------------------------
@dataclass
class SurfaceDistance:
    """A simulated sheet against the target surface, after the best rigid alignment (mirror image tried) of
    the target onto the simulation over the vertices outside the blunted zones.  Lengths in the scene's
    unit: ``rms`` / ``max`` point-to-point distance (simulated vertex to its own target point, so tangential
    slip counts too); ``normal_max`` / ``normal_rms`` the distance of each aligned simulated vertex to the
    target *surface* (for a sphere: ``| |x - c| - R |``; else to the nearest of the target's points on a
    dense sampling); ``aligned``: the target points after alignment (n, 3), all vertices."""

    rms: float
    max: float
    normal_rms: float
    normal_max: float
    vertices: int
    aligned: np.ndarray


def _center_of(design):
    return design.pattern.center if hasattr(design, "pattern") else design.center


def surface_distance(design, X, x, mask=None, sphere_radius: Optional[float] = None) -> SurfaceDistance:
    """Compare the simulated vertices ``x`` (n, 3) of reference points ``X`` (n, 2) with the target surface of
    ``design`` (:meth:`LCEDesign.target_map`).  ``mask``: vertices compared (default all)."""
    from scipy.spatial import cKDTree

    from .analysis import rigid_align

    sel = np.ones(len(x), bool) if mask is None else np.asarray(mask, bool)
    exact = design.target_map(X)
    best = None
    for flip in (1.0, -1.0):
        e = exact.copy()
        e[:, 2] *= flip
        R, t, rms = rigid_align(e[sel], x[sel])
        if best is None or rms < best[2]:
            best = (R, t, rms, flip)
    R, t, rms, flip = best
    e = exact.copy()
    e[:, 2] *= flip
    aligned = e @ R.T + t
    d = np.linalg.norm(aligned[sel] - x[sel], axis=1)
    if sphere_radius is not None:          # the sphere's centre: the aligned pole minus R along the axis
        c = (np.array([0.0, 0.0, -sphere_radius * flip]) @ R.T) + t
        nd = np.abs(np.linalg.norm(x[sel] - c, axis=1) - sphere_radius)
    else:                                  # to the tangent plane at the nearest point of a dense sampling
        c0 = np.asarray(_center_of(design), float)
        r_max = float(np.hypot(*(X[sel] - c0).T).max())
        # 400 radii x 720 angles: the tangent plane of the nearest sample is within kappa d^2 / 2 ~ 1e-5 of the
        # surface (d: half the sample spacing, <= 0.0035 on a unit disc)
        Rg, Tg = np.meshgrid(np.linspace(0.0, 1.0, 400) * r_max, np.linspace(-math.pi, math.pi, 721)[:-1])
        P = np.stack([c0[0] + Rg.ravel() * np.cos(Tg.ravel()), c0[1] + Rg.ravel() * np.sin(Tg.ravel())], -1)
        h = 1e-6 * max(r_max, 1e-3)

        def placed(Q):
            q = design.target_map(Q)
            q[:, 2] *= flip
            return q @ R.T + t

        S = placed(P)
        nrm = np.cross(placed(P + [h, 0.0]) - placed(P - [h, 0.0]), placed(P + [0.0, h]) - placed(P - [0.0, h]))
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
        j = cKDTree(S).query(x[sel])[1]
        nd = np.abs(np.sum((x[sel] - S[j]) * nrm[j], axis=1))
    return SurfaceDistance(rms=float(np.sqrt(np.mean(d ** 2))), max=float(d.max()),
                           normal_rms=float(np.sqrt(np.mean(nd ** 2))), normal_max=float(nd.max()),
                           vertices=int(sel.sum()), aligned=aligned)
