"""Design targets as plain maths: named target surfaces of revolution (their spelling and parameters) and the
public entry points of the direct inverse maps, :func:`revolution` and :func:`crease`."""
from __future__ import annotations
import math
from typing import Optional
import numpy as np
from morphsim.theory.patterns import LCE, Gel
from morphsim.base.checks import check_positive
from morphsim.theory import revolution as rv
from morphsim.base.errors import DesignError


#: named targets: kind -> (required parameters, optional parameters)
TARGET_KINDS = {
    "sphere": (("radius",), ()),
    "paraboloid": (("curvature",), ()),
    "gaussian": (("height", "width"), ()),
    "cone": (("half_angle",), ()),
    "catenoid": (("neck",), ("height",)),
    "points": ((), ()),
}


def target_number(v, path, positive=True, nonzero=False):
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
    :class:`~morphsim.theory.revolution.Profile`.  Raises :class:`DesignError` naming ``path``."""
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
        return rv.sphere(target_number(spec["radius"], f"{kp}.radius")), hand
    if kind == "paraboloid":
        return rv.paraboloid(target_number(spec["curvature"], f"{kp}.curvature")), hand
    if kind == "gaussian":
        return rv.gaussian(target_number(spec["height"], f"{kp}.height", positive=False, nonzero=True),
                           target_number(spec["width"], f"{kp}.width")), hand
    if kind == "cone":
        a = target_number(spec["half_angle"], f"{kp}.half_angle")
        if a > math.pi / 2:
            raise DesignError(f"{kp}.half_angle = {a!r}: must be in (0, pi/2] radians")
        return rv.cone_profile(a), hand
    return rv.catenoid(target_number(spec["neck"], f"{kp}.neck"),
                       target_number(spec["height"], f"{kp}.height") if "height" in spec else None), hand


def _material_text(material) -> str:
    return f"lambda_par {material.lambda_par:g}, lambda_perp {material.lambda_perp:.4g}"


def revolution(profile, material, radius: Optional[float] = None, center=(0.0, 0.0), handedness: Optional[int] = None,
               lam_range=None, path: str = "profile"):
    """The axisymmetric pattern (LCE) or swelling field (Gel) whose programmed metric is isometric to the
    target surface of revolution ``profile`` (see the module doc for the accepted forms).

    ``material``: :class:`~morphsim.LCE` -> :class:`~morphsim.theory.revolution.LCEDesign`; :class:`~morphsim.Gel`
    with a number ``lam`` (the stretch at the centre; ``lam_range``: the stretches the gel can reach) ->
    :class:`~morphsim.theory.revolution.GelDesign`.  ``radius``: the reference radius the pattern must cover (a disc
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
    """The twinned log-spiral pair for a crease target: :func:`morphsim.theory.crease_design.crease` (``total=`` or
    ``profile=``, ``half_length``, ``spacing``, ``cones_only``)."""
    from morphsim.theory.crease_design import crease as _crease

    return _crease(material, **target)
