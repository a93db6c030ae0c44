"""The JSON Schema (draft-07) of design files (``morphsim design FILE``, :mod:`morphsim.design.command`): a
design file (``design: surface | crease``, its keys :data:`~morphsim.design.command.DESIGN_KEYS`) or a scene
with designed patterns (then the scene schema, :func:`morphsim.scene.schema.scene_schema`).  The material,
mesh, solver and surface target are the scene schema's.  A key added to ``DESIGN_KEYS`` needs one line in
:data:`DESIGN_PROPS`; a crease target's key one line in :data:`CREASE_TARGET_KEYS`.

Lengths in the scene's unit, angles and curvatures (a crease's total) in radians.
"""
from __future__ import annotations

import copy
from typing import Dict

from morphsim.design.command import DESIGN_KEYS
from morphsim.scene.schema import (NUMBER, POINT, POSITIVE, RANGE, SCHEMA_DRAFT, VECTOR3, material_schema,
                                   mesh_schema, object_schema as _object, scene_schema, section_schema,
                                   target_schema)

__all__ = ["design_schema", "DESIGN_PROPS", "CREASE_TARGET_KEYS", "DESIGNS"]

#: the kinds of design file (``design:``)
DESIGNS = ("surface", "crease")

#: a crease design's ``target``: its keys
CREASE_TARGET_KEYS: Dict[str, dict] = {
    "total": {"type": "number", "description": "the crease's total Gaussian curvature on the span (radians)"},
    "profile": {"type": "array", "items": {"type": "array", "items": {"type": "number"}, "minItems": 2,
                                           "maxItems": 2},
                "description": "[[y, dOmega/dl], ...]: the crease curvature along the interface (per length)"},
    "half_length": {"type": "number", "exclusiveMinimum": 0,
                    "description": "the span |y| <= half_length the target is for (scene length; default 0.6)"},
}


#: the design file's keys (``DESIGN_KEYS``): schema and meaning (material, target, mesh, solver filled in by
#: :func:`design_schema`)
DESIGN_PROPS: Dict[str, dict] = {
    "design": {"enum": list(DESIGNS), "description": "surface (a target surface of revolution) or crease (a "
                                                     "twinned log-spiral pair for a crease curvature)"},
    "name": {"type": "string", "pattern": r"^[^/\\\s]+$", "description": "the designed scene's name"},
    "description": {"type": "string", "description": "free text"},
    "material": {},
    "target": {},
    "disc": {"type": ["number", "null"], "exclusiveMinimum": 0,
             "description": "the reference disc's radius (scene length; surface default: min(1, 0.9 x the "
                            "reachable radius); crease default 1)"},
    "mesh": {},
    "solver": {},
    "spacing": {"type": ["number", "null"], "exclusiveMinimum": 0,
                "description": "crease: half the distance of the spirals' centres (scene length; null: free; "
                               "default 0.4)"},
    "cones_only": {"type": "boolean", "description": "crease: only pairs whose spirals make cones (default true)"},
    "center": dict(POINT, description="surface: the pattern's centre [x, y] (default [0, 0])"),
}


def _design_file() -> dict:
    props = {k: copy.deepcopy(DESIGN_PROPS.get(k, {})) for k in DESIGN_KEYS}
    mat = material_schema(sheet=True)
    mat.pop("required", None)
    mat["required"] = ["lambda_par"]
    props["material"] = mat
    props["mesh"] = mesh_schema()
    props["solver"] = section_schema("solver")
    crease = {"type": "object", "properties": CREASE_TARGET_KEYS, "additionalProperties": False,
              "minProperties": 1, "description": "crease: {total: RADIANS} or {profile: [[y, dOmega/dl], ...]}, "
                                                 "and optionally half_length"}
    props["target"] = {"description": "surface: a target surface (e.g. {sphere: {radius: 1.5}}); crease: "
                                      "{total} or {profile}, and half_length"}
    return {"type": "object", "properties": props, "additionalProperties": False,
            "required": ["design", "name", "material", "target"],
            "if": {"properties": {"design": {"const": "crease"}}},
            "then": {"properties": {"target": copy.deepcopy(crease)}},
            "else": {"properties": {"target": target_schema()}}}


def _domain_schema() -> dict:
    disc = _object({"radius": dict(POSITIVE, description="scene length (default 1)"),
                    "center": dict(POINT, description="[x, y]")}, description="a disc")
    rect = _object({"width": dict(POSITIVE, description="scene length"),
                    "height": dict(POSITIVE, description="scene length"), "center": dict(POINT, description="[x, y]")},
                   required=("width", "height"), description="a rectangle")
    return _object({"disc": disc, "rectangle": rect}, minProperties=1, maxProperties=1,
                   description="the height field's domain: {disc: {radius, center}} or {rectangle: {width, height, "
                               "center}} (default the unit disc)")


def _surface_any() -> dict:
    """A design file of a target surface of any shape (``design: surface`` with ``target: {height}`` or
    ``{mesh}``; :mod:`morphsim.design.surface_design`, its keys :data:`~morphsim.design.surface_design.SURFACE_KEYS`
    and :data:`~morphsim.design.surface_design.MATERIAL_KEYS`)."""
    target = _object({
        "height": {"type": "string", "description": "z = f(x, y), an expression in x and y (scene length)"},
        "domain": _domain_schema(),
        "mesh": {"type": "string", "description": "a disc-topology surface mesh (STL, OBJ, PLY, VTU, ...; relative "
                                                  "to the design file's folder)"},
        "scale": dict(POSITIVE, description="the target's scale (default 1)"),
        "offset": dict(VECTOR3, description="[x, y, z] added after scaling (default 0)")},
        minProperties=1, description="the target surface: {height, domain} or {mesh}, with scale and offset")
    material = _object({
        "kind": {"enum": ["gel", "lce"], "description": "gel (isotropic swelling) or lce (fixed stretches)"},
        "lambda_par": dict(POSITIVE, description="lce: the stretch along the director (required for lce)"),
        "lambda_perp": dict(POSITIVE, description="lce: across it (default lambda_par^-1/2)"),
        "thickness": dict(POSITIVE, description="sheet thickness (scene length; default 0.005 x the diameter)"),
        "range": dict(RANGE, description="gel: [lo, hi], the printable swelling"),
        "clip": {"type": "boolean", "description": "gel: clip the swelling to range and report the metric error"},
        "method": {"enum": ["dirichlet", "lscm"], "description": "the conformal flattening (default dirichlet)"},
        "flat": {"enum": ["free", "fixed"], "description": "lce: whether the refinement moves the flat sheet"}},
        required=("kind",), description="the material: {kind: gel | lce, ...}")
    refine = {"description": "the adjoint refinement: true (default), false, or {max_iter, smooth}",
              "anyOf": [{"type": "boolean"}, _object({
                  "max_iter": {"type": "integer", "minimum": 0, "description": "evaluations (default 40)"},
                  "smooth": dict(NUMBER, description="the smoothness weight")})]}
    props = {"design": {"const": "surface", "description": "surface"},
             "name": copy.deepcopy(DESIGN_PROPS["name"]), "description": copy.deepcopy(DESIGN_PROPS["description"]),
             "material": material, "target": target, "mesh": mesh_schema(), "solver": section_schema("solver"),
             "refine": refine}
    return {"type": "object", "properties": props, "additionalProperties": False,
            "required": ["design", "name", "material", "target"]}


def design_schema() -> dict:
    """The JSON Schema (draft-07) of ``morphsim design`` files: with ``patterns``, a scene (the scene schema);
    without, a design file."""
    scene = {k: v for k, v in scene_schema().items() if k not in ("$schema", "title")}
    return {"$schema": SCHEMA_DRAFT, "title": "morphsim design file",
            "description": "A design file (design: surface | crease) or a scene with kind: designed patterns "
                           "(morphsim design FILE).",
            "if": {"type": "object", "required": ["patterns"]}, "then": scene,
            "else": {"if": {"type": "object", "required": ["target"],
                            "properties": {"target": {"type": "object", "anyOf": [{"required": ["height"]},
                                                                                  {"required": ["mesh"]}]}}},
                     "then": _surface_any(), "else": _design_file()}}
