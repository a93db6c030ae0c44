"""A scene's designed patterns (``kind: designed``) and designed gel swellings, resolved through the theory's
direct inverse maps (:mod:`morphsim.theory.targets`, :mod:`morphsim.theory.revolution`): the target's spelling
checked at parse time (:func:`scene_target`, :func:`scene_swelling`), the target's reachable radius checked
against the scene's domain (:func:`check_scene_designs`, :func:`domain_extent`), and the pattern or gel built
(:func:`scene_pattern`, :func:`scene_gel_design`, :func:`pattern_design`).  Errors are :class:`SceneError`
naming the scene key.  Nothing here simulates; verifying a design by simulation is :mod:`morphsim.design`.

Lengths in the scene's unit, angles in radians.
"""
from __future__ import annotations


import numpy as np

from morphsim.theory.patterns import LCE, Gel
from morphsim.base.errors import DesignError
from morphsim.theory.targets import TARGET_KINDS, parse_target, revolution
from morphsim.theory.targets import target_number

__all__ = ["domain_extent", "scene_target", "scene_design", "scene_pattern", "scene_swelling", "scene_gel_design",
           "pattern_design", "check_scene_designs"]
















# ----------------------------------------------------------------------------------------------
# a scene's designed patterns
# ----------------------------------------------------------------------------------------------
def domain_extent(domain_spec, dom, center) -> float:
    """Largest distance (scene length unit) from ``center`` to a point of the domain (``domain_spec``: the
    scene's ``(kind, values)``; ``dom``: its :mod:`morphsim.geometry.domain` object)."""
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
    from morphsim.base.errors import SceneError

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
        lam0 = target_number(swelling.get("at_center", 1.0), f"{path}.at_center")
        rng = swelling.get("range")
        if rng is not None:
            if not isinstance(rng, (list, tuple)) or len(rng) != 2:
                raise DesignError(f"{path}.range = {rng!r}: expected [lo, hi], the stretches the gel can reach")
            lo, hi = target_number(rng[0], f"{path}.range[0]", positive=False), target_number(rng[1], f"{path}.range[1]")
            if not 0 <= lo < lam0 <= hi:
                raise DesignError(f"{path}.range = {list(rng)!r}: expected 0 <= lo < at_center = {lam0:g} <= hi")
            rng = [lo, hi]
    except DesignError as exc:
        raise _scene_error(exc) from None
    return {"target": dict(swelling["target"]), "at_center": lam0, "range": rng}


def scene_gel_design(swelling: dict, center, path: str):
    """The :class:`~morphsim.theory.revolution.GelDesign` of a validated designed swelling (:func:`scene_swelling`)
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






