"""The JSON Schema of scene files (draft-07, the draft editors' YAML plug-ins read), built from the parser's own
defaults and allowed names: :data:`~morphsim.scene.parse.DEFAULTS` gives the keys and defaults of ``model``,
``solver`` and ``output``; the registries give every enum (pattern, material and domain kinds, backends,
stretch terms, families, sides, fixes, target kinds); ``TOP_KEYS``, ``SHEET_KEYS`` and ``MATERIAL_KEYS`` of
:mod:`morphsim.scene.parse` give the top level's and the materials' keys.  Every object has
``additionalProperties: false``, so a misspelled key fails naming it.

The schema is for editors and for checking files outside Python (``morphsim schema scene``); the parser
(:func:`morphsim.scene.parse.load_scene`) stays the judge: it checks what a schema cannot (a pattern's key
against its kind, a point inside the domain, an expression's names).

**Adding a scene key.**  A key of ``model`` / ``solver`` / ``output`` is read from ``DEFAULTS``: give it a
line in :data:`SECTION_KEYS` (its schema and description).  A key the parser lists in a ``check_keys`` call
(a pattern's, the mesh's, a domain's, an interface's, a constraint's, the loads', the contact's): one line in
the matching table below (:data:`PATTERN_KEYS`, :data:`MESH_KEYS`, :data:`DOMAIN_KEYS`,
:data:`INTERFACE_KEYS`, :data:`CONSTRAINT_KEYS`, :data:`SELECTION_KEYS`, :data:`LOAD_KEYS`,
:data:`FORCE_KEYS`, :data:`CONTACT_KEYS`, :data:`TABLE_KEYS`, :data:`SLIDES_KEYS`, :data:`MATERIAL_PROPS`,
:data:`PATTERN_MATERIAL_EXTRA`).  ``tests/test_schema.py`` compares every key set the parser checks with the
schema's, so a key added to one and not the other fails there; then run ``python tools/make_schemas.py``.

Units: lengths in the scene's unit (the domain's), angles in radians, ``mu`` and ``density`` the units of
stress and mass density (default 1), forces in ``mu`` x length^2, accelerations in ``mu`` / (``density`` x
length).
"""
from __future__ import annotations

import copy
from typing import Any, Dict

from morphsim.scene.experiment import BOUNDARY, FIXES, PENETRATION, SIDES
from morphsim.scene.parse import (BACKENDS, BUCKLES, DAMPINGS, DEFAULTS, DEVICES, DOMAINS, FAMILIES, FINISHES,
                                  MATERIAL_KEYS, MATERIAL_KINDS, MESH_FITS, METRICS, PATTERN_KINDS, PRECISIONS, SHEET_KEYS,
                                  STRETCHES, TOP_KEYS)
from morphsim.scene.designed import SWELLING_KEYS
from morphsim.theory.targets import TARGET_KINDS

__all__ = ["scene_schema", "section_schema", "material_schema", "pattern_schema", "domain_schema", "mesh_schema",
           "target_schema", "dump", "SCHEMA_DRAFT", "SECTION_KEYS", "MATERIAL_PROPS", "PATTERN_MATERIAL_EXTRA",
           "PATTERN_KEYS", "BOTTOM_EXCLUDED", "DOMAIN_KEYS", "MESH_KEYS", "INTERFACE_KEYS", "SELECTION_KEYS",
           "CONSTRAINT_KEYS", "FORCE_KEYS", "LOAD_KEYS", "TABLE_KEYS", "SLIDES_KEYS", "CONTACT_KEYS",
           "object_schema", "NUMBER", "POSITIVE", "POINT", "VECTOR3", "RANGE"]

SCHEMA_DRAFT = "http://json-schema.org/draft-07/schema#"


# ----------------------------------------------------------------------------------------------
# small value schemas
# ----------------------------------------------------------------------------------------------
def _d(schema: dict, text: str) -> dict:
    return dict(schema, description=text)


NUMBER = {"type": "number"}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
EXPRESSION = {"type": "string", "minLength": 1}
POINT = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2}
VECTOR3 = {"type": "array", "items": NUMBER, "minItems": 3, "maxItems": 3}
RANGE = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2}
NUMBER_OR_EXPR = {"type": ["number", "string"]}


def _enum(names, text: str) -> dict:
    return {"enum": list(names), "description": f"{text}; one of {', '.join(map(str, names))}"}


def _object(props: Dict[str, dict], required=(), **extra) -> dict:
    out = {"type": "object", "properties": copy.deepcopy(props), "additionalProperties": False}
    if required:
        out["required"] = list(required)
    out.update(extra)
    return out


#: an object of these properties, no others (the schemas of other file kinds build on it)
object_schema = _object


def _auto_or(schema: dict, *words) -> dict:
    return {"anyOf": [schema, {"enum": list(words or ("auto",))}]}


# ----------------------------------------------------------------------------------------------
# model, solver, output: their keys are DEFAULTS'; here each one's schema and meaning
# ----------------------------------------------------------------------------------------------
#: section -> key -> (schema, description); the keys themselves (and the defaults) come from ``DEFAULTS``
SECTION_KEYS: Dict[str, Dict[str, tuple]] = {
    "model": {
        "metric": (_enum(METRICS, "x"), "where the programmed metric is sampled: edge (at the edges' midpoints) "
                   "or centroid (at the triangle's centroid)"),
        "stretch": (_enum(STRETCHES, "x"), "the membrane (stretch) term: auto (springs, or neo_hookean under "
                    "strong programmed contraction) or a stretch term's name"),
        "gauss_points": ({"type": "integer", "minimum": 1, "maximum": 10},
                         "quadrature points per triangle for the programmed metric"),
    },
    "solver": {
        "backend": (_enum(BACKENDS, "x"), "kernel backend of the dynamics (warp: the default; taichi: "
                    "multithreaded CPU kernels)"),
        "device": (_enum(DEVICES, "x"), "where the kernels run"),
        "precision": (_enum(PRECISIONS, "x"), "floating point precision of the kernels"),
        "threads": ({"type": ["integer", "null"], "minimum": 1}, "CPU threads (null: all)"),
        "damping": (_enum(DAMPINGS, "x"), "dynamic relaxation's damping: fire, viscous or kinetic"),
        "finish": (_enum(FINISHES, "x"), "after the ramp: newton (a second-order finish) or dynamic "
                   "(dynamic relaxation only)"),
        "finish_after": (_auto_or({"type": "integer", "minimum": 0}),
                         "steps at full actuation before the Newton finish (auto: at the ramp's end)"),
        "finish_tol": (POSITIVE, "the finish's target: max vertex force / (mu h edge), dimensionless"),
        "finish_max_iter": ({"type": "integer", "minimum": 0}, "Newton iterations at most"),
        "coarse": ({"anyOf": [POSITIVE, {"enum": ["auto", "off", True, False]}]},
                   "ramp on coarser meshes first: auto (levels of 3, 9 ... edges down to about 2,000 "
                   "triangles), off, or one coarse mesh's edge length (scene length, larger than mesh.edge; needs "
                   "finish: newton); a coarse sheet thinner than a tenth of its edge is thickened to that, "
                   "except with loads or contact"),
        "ramp_steps": (_auto_or({"type": "integer", "minimum": 0}),
                       "steps of the actuation ramp s: 0 -> 1 (auto: from the stable step and the sheet's size)"),
        "max_steps": ({"type": "integer", "minimum": 1}, "step limit of the dynamics"),
        "dt_safety": ({"type": "number", "exclusiveMinimum": 0, "maximum": 2.0},
                      "time step as a multiple of the Gershgorin stable-step bound"),
        "tol_force": (POSITIVE, "convergence: max vertex force / (mu h edge), dimensionless"),
        "tol_kinetic": (POSITIVE, "convergence: kinetic energy / (mu h area), dimensionless"),
        "viscous": ({"type": ["number", "null"], "minimum": 0},
                    "damping rate gamma of damping: viscous (1 / time; null: from the slowest bending mode)"),
        "initial_amplitude": ({"type": "number", "minimum": 0},
                              "symmetry-breaking bump height, a fraction of the domain's size"),
        "initial_width": (POSITIVE, "the bump's width, a fraction of the domain's size"),
    },
    "output": {
        "dir": ({"type": ["string", "null"]}, "output folder (null: out/<name>)"),
        "every": ({"type": "integer", "minimum": 1}, "record a frame every this many steps (the Rerun "
                  "recording's frames)"),
        "record": ({"type": "boolean"}, "write the Rerun recording (recording.rrd)"),
        "vtu": ({"type": "boolean"}, "write final.vtu (and final_<s>.vtu per stage of a staged actuation)"),
        "vtu_every": ({"type": ["integer", "null"], "minimum": 1},
                      "a ParaView time series: a VTU every this many recorded frames (output.every steps each) "
                      "plus the final state, listed in series.pvd with the actuation level s as time (null: none)"),
    },
}


def section_schema(section: str) -> dict:
    """The schema of ``model`` / ``solver`` / ``output``: one property per ``DEFAULTS[section]`` key, with
    its default; a key without a line in :data:`SECTION_KEYS` gets an empty schema (and no description,
    which ``tests/test_schema.py`` reports)."""
    table = SECTION_KEYS.get(section, {})
    props = {}
    for key, default in DEFAULTS[section].items():
        schema, text = table.get(key, ({}, None))
        p = copy.deepcopy(schema)
        p.pop("description", None)
        if text is not None:
            p["description"] = text
        p["default"] = default
        props[key] = p
    return _object(props, description=f"the {section} settings; every key optional (defaults given)")


# ----------------------------------------------------------------------------------------------
# materials, targets, patterns
# ----------------------------------------------------------------------------------------------
#: every key a material may take: its schema and meaning
MATERIAL_PROPS: Dict[str, dict] = {
    "kind": _enum(MATERIAL_KINDS, "the material: lce (stretches along / across the director), gel "
                  "(isotropic swelling) or passive (no shape change); default lce"),
    "lambda_par": _d(POSITIVE, "LCE: programmed stretch along the director (dimensionless)"),
    "lambda_perp": _d({"type": ["number", "null"], "exclusiveMinimum": 0},
                      "LCE: programmed stretch across the director (default lambda_par ** -0.5)"),
    "swelling": {"description": "gel: in-plane linear stretch: a number, an expression in x, y and r (r: the "
                                "distance from the pattern's centre), or a designed swelling {target, at_center, "
                                "range}",
                 "anyOf": [POSITIVE, EXPRESSION, {"$comment": "designed swelling"}]},
    "thickness": _d(POSITIVE, "sheet thickness h (scene length)"),
    "mu": _d(POSITIVE, "shear modulus (the unit of stress; default 1)"),
    "density": _d(POSITIVE, "mass density (default 1)"),
}
#: keys of the whole sheet's material a pattern's own material may also give (its region's own values;
#: left out, it inherits the sheet's)
PATTERN_MATERIAL_EXTRA: tuple = SHEET_KEYS


def target_schema() -> dict:
    """A designed target: exactly one of :data:`~morphsim.theory.targets.TARGET_KINDS` (its parameters in
    scene length; a cone's half_angle in radians), optionally ``handedness: 1 | -1``."""
    kinds = {}
    for kind, (req, opt) in TARGET_KINDS.items():
        if kind == "points":
            kinds[kind] = _d({"type": "array", "items": POINT, "minItems": 2},
                             "samples [rho, f] of the target's profile (distance from the axis, height)")
            continue
        kinds[kind] = _object({k: _d(NUMBER, f"the {kind}'s {k.replace('_', ' ')}"
                                     + (" (radians)" if k == "half_angle" else " (scene length)"
                                        if k != "curvature" else " (1 / scene length)"))
                               for k in req + opt}, required=req, description=f"target: a {kind}")
    props = dict(kinds, handedness=_d({"enum": [1, -1]}, "the sign of alpha: 1 or -1 (mirror twists)"))
    return _object(props, minProperties=1, description="the target surface of revolution: one of "
                   f"{', '.join(TARGET_KINDS)} (and optionally handedness)")


def _designed_swelling() -> dict:
    texts = {"target": "the target surface (as for kind designed)",
             "at_center": "the linear stretch at the pattern's centre (default 1)",
             "range": "[lo, hi]: the stretches the gel can reach (default: any positive)"}
    props = {k: texts.get(k, "") for k in SWELLING_KEYS}
    schemas = {"target": target_schema(), "at_center": POSITIVE, "range": RANGE}
    return _object({k: _d(schemas.get(k, {}), t) for k, t in props.items()}, required=("target",),
                   description="a designed swelling")


def material_schema(sheet: bool = True) -> dict:
    """The top-level ``material`` (``sheet``: it carries the sheet's thickness, mu and density) or a
    pattern's own material (inheriting those)."""
    keys = set(k for ks in MATERIAL_KEYS.values() for k in ks) | {"kind"}
    keys |= set(SHEET_KEYS) if sheet else set(PATTERN_MATERIAL_EXTRA)
    props = {k: copy.deepcopy(v) for k, v in MATERIAL_PROPS.items() if k in keys}
    for k in keys - set(props):
        props[k] = {}
    props["swelling"]["anyOf"][2] = _designed_swelling()
    text = ("the sheet's material (its thickness, mu and density are every region's default)" if sheet else
            "the region's own material (it inherits the sheet's thickness, mu and density unless it gives its own)")
    return _object(props, required=("thickness",) if sheet else (), description=text)


def _curvature() -> dict:
    comp = NUMBER_OR_EXPR
    return {"description": "programmed curvature bbar (1 / scene length, reference coordinates; positive curves "
                           "towards +z): a number K (bbar = K abar), [b11, b12, b22] or [[b11, b12], [b12, b22]]; "
                           "each a number or an expression in x, y, r",
            "anyOf": [comp, {"type": "array", "items": comp, "minItems": 3, "maxItems": 3},
                      {"type": "array", "minItems": 2, "maxItems": 2,
                       "items": {"type": "array", "items": comp, "minItems": 2, "maxItems": 2}}]}


#: a pattern's keys (``patterns.<P>``): schema and meaning; ``material``, ``target``, ``curvature`` and
#: ``bottom`` are filled in by :func:`pattern_schema`
PATTERN_KEYS: Dict[str, dict] = {
    "kind": _enum(PATTERN_KINDS, "the director pattern (isotropic: the default of a gel or passive region)"),
    "center": _d(POINT, "the pattern's centre [x, y] (scene length; default [0, 0])"),
    "alpha": _d(NUMBER, "log_spiral: the angle from the radial direction to the director (radians)"),
    "alpha_of_r": _d(EXPRESSION, "axisymmetric: alpha as an expression in r, the distance from the centre"),
    "angle": _d(NUMBER_OR_EXPR, "uniform: the director's angle from the x axis (radians); field: an "
                "expression in x, y"),
    "buckle": _enum(BUCKLES, "the sign of the initial bump at the centre (default up; auto where the "
                    "pattern programs a curvature)"),
    "material": {},
    "file": _d({"type": "string", "minLength": 1}, "data: a mesh with cell data or a sampled grid (.npy, .csv), "
               "relative to the scene file's folder"),
    "grid": _d(_object({"x": _d(RANGE, "[x0, x1]: the grid's x range"), "y": _d(RANGE, "[y0, y1]: the grid's y range")},
                       required=("x", "y")),
               "data: a grid's x and y ranges {x: [x0, x1], y: [y0, y1]} (scene length)"),
    "target": {},
    "curvature": {},
    "bottom": {},
}
#: the keys a bilayer's bottom half may not take (the parser's ``_bottom_layer`` rejects them)
BOTTOM_EXCLUDED = ("material", "buckle", "curvature", "bottom", "target")


def pattern_schema(bottom: bool = False) -> dict:
    """``patterns.<P>`` (``bottom``: a bilayer's bottom half, the director keys only)."""
    props = copy.deepcopy(PATTERN_KEYS)
    props["material"] = material_schema(sheet=False)
    props["target"] = dict(target_schema(), description="designed: the target surface, e.g. {sphere: {radius: 1.5}}")
    props["curvature"] = _curvature()
    if bottom:
        for k in BOTTOM_EXCLUDED:
            props.pop(k, None)
        return _object(props, description="a bilayer's bottom half: its director pattern (the same material; "
                       "its centre defaults to the top's)")
    props["bottom"] = pattern_schema(bottom=True)
    return _object(props, description="a region's pattern of shape change")


# ----------------------------------------------------------------------------------------------
# domain, mesh, interfaces, regions, actuation
# ----------------------------------------------------------------------------------------------
#: ``domain.<kind>``: the parameters of each kind (lengths in the scene's unit); polygon: a list of vertices
DOMAIN_KEYS: Dict[str, Dict[str, dict]] = {
    "disc": {"radius": _d(POSITIVE, "radius (scene length)")},
    "rectangle": {"width": _d(POSITIVE, "width (scene length)"), "height": _d(POSITIVE, "height (scene length)")},
    "ellipse": {"a": _d(POSITIVE, "semi-axis along x (scene length)"),
                "b": _d(POSITIVE, "semi-axis along y (scene length)")},
}


def domain_schema() -> dict:
    props = {}
    for kind in DOMAINS:
        if kind == "polygon":
            props[kind] = _d({"type": "array", "items": POINT, "minItems": 3},
                             "the polygon's vertices [[x, y], ...] (scene length)")
            continue
        fields = DOMAIN_KEYS.get(kind, {})
        props[kind] = _object(dict(fields, center=_d(POINT, "centre [x, y] (default [0, 0])")),
                              required=tuple(fields), description=f"a {kind}")
    return _object(props, minProperties=1, maxProperties=1,
                   description=f"the reference sheet: exactly one of {', '.join(DOMAINS)} (left out with mesh.file)")


#: ``mesh``: its keys (``file`` alone, or ``edge`` and ``min_angle``)
MESH_KEYS: Dict[str, dict] = {
    "edge": _d(POSITIVE, "target edge length of the triangulation (scene length; at most a quarter of the "
               "domain's size)"),
    "min_angle": _d({"type": "number", "minimum": 0, "maximum": 34.0},
                    f"minimum triangle angle (degrees; default {DEFAULTS['mesh']['min_angle']:g})"),
    "fit": _enum(MESH_FITS, "flip the mesh's edges to the programmed metric: auto (where it makes slivers, "
                 "the default), programmed (always) or reference (never)"),
    "file": _d({"type": "string", "minLength": 1}, "a mesh file whose triangles are the sheet (relative to the "
               "scene file's folder); alone: no edge, no min_angle, no domain"),
}


def mesh_schema() -> dict:
    return _object(MESH_KEYS, description="the triangulation: {edge, min_angle} or {file}",
                   anyOf=[{"required": ["file"], "maxProperties": 1}, {"required": ["edge"]}])


INTERFACE_KEYS: Dict[str, dict] = {
    "between": _d({"type": "array", "items": {"type": "string"}, "minItems": 2, "maxItems": 2},
                  "the two patterns [A, B] the interface separates"),
    "family": _enum(FAMILIES, "which of the compatible interfaces"),
    "through": _d(POINT, "a point [x, y] the interface passes through (inside the domain)"),
    "towards": _d({"anyOf": [POINT, {"type": "null"}]}, "trace only the half heading towards this point"),
}


# ----------------------------------------------------------------------------------------------
# constraints, loads, contact (morphsim.scene.experiment)
# ----------------------------------------------------------------------------------------------
SELECTION_KEYS: Dict[str, dict] = {
    "point": _d(POINT, "the vertex nearest to [x, y]"),
    "box": _d({"type": "array", "items": POINT, "minItems": 2, "maxItems": 2},
              "every vertex inside [[x0, y0], [x1, y1]]"),
}
CONSTRAINT_KEYS: Dict[str, dict] = {
    "clamp": {"description": f"which vertices: {BOUNDARY} (the whole outer boundary), a side of a rectangle "
                             f"({', '.join(SIDES)}), {{point: [x, y]}} or {{box: [[x0, y0], [x1, y1]]}}",
              "anyOf": [{"enum": [BOUNDARY] + list(SIDES)}, _object(SELECTION_KEYS, minProperties=1, maxProperties=1)]},
    "fix": _enum(FIXES, "what is held: all (three coordinates, the default) or z (the height only)"),
}
FORCE_KEYS: Dict[str, dict] = {
    "point": _d(POINT, "the force acts on the vertex nearest to [x, y]"),
    "force": _d(VECTOR3, "[fx, fy, fz] (mu x length^2)"),
}
LOAD_KEYS: Dict[str, dict] = {
    "gravity": _d(VECTOR3, "an acceleration [gx, gy, gz] (mu / (density x length)); each vertex carries its "
                  "lumped mass"),
    "forces": _d({"type": "array", "items": _object(FORCE_KEYS, required=("point", "force"))},
                 "point forces [{point: [x, y], force: [fx, fy, fz]}]"),
    "pressure": _d(NUMBER, "a uniform pressure (units of mu) pushing the sheet along its normal (+z in the "
                   "reference plane); hold the rim in z for a blister or a pouch"),
}
TABLE_KEYS: Dict[str, dict] = {
    "z": _d(NUMBER, "the table's height (scene length; default 0; the sheet stays above it)"),
    "penetration": _d({"type": "number", "exclusiveMinimum": 0, "maximum": 1e-2},
                      f"the largest penetration under the total load, a fraction of the domain's size (default "
                      f"{PENETRATION:g})"),
}
SLIDES_KEYS: Dict[str, dict] = {
    "gap": _d(POSITIVE, "the upper slide's height above the lower one at s = 1 (scene length; for the "
              "mid-surface: spacers of height G hold a sheet of thickness h at gap G - h)"),
    "z": _d(NUMBER, "the lower slide, the plane z (scene length; default 0)"),
    "start": _d({"type": ["number", "null"], "exclusiveMinimum": 0},
                "the upper slide's height above the lower one at s = 0 (scene length, at least the gap; "
                "default: the domain's size)"),
    "penetration": _d({"type": "number", "exclusiveMinimum": 0, "maximum": 1e-2},
                      f"the largest penetration of either slide, a fraction of the domain's size (default "
                      f"{PENETRATION:g})"),
}
CONTACT_KEYS: Dict[str, dict] = {
    "table": _d({"anyOf": [_object(TABLE_KEYS), {"type": "null"}]}, "a rigid plane z = table.z below the sheet"),
    "slides": _d(_object(SLIDES_KEYS, required=("gap",)), "two parallel glass slides; the upper one moves down "
                 "with the actuation from z + start to z + gap"),
}


# ----------------------------------------------------------------------------------------------
# the scene
# ----------------------------------------------------------------------------------------------
def _top_props() -> Dict[str, dict]:
    level = {"type": "number", "exclusiveMinimum": 0, "maximum": 1}
    return {
        "name": _d({"type": "string", "pattern": r"^[^/\\\s]+$"}, "the scene's name (no spaces or slashes; "
                   "the output folder out/<name>)"),
        "description": _d({"type": "string"}, "free text"),
        "material": material_schema(sheet=True),
        "domain": domain_schema(),
        "mesh": mesh_schema(),
        "model": section_schema("model"),
        "patterns": {"type": "object", "minProperties": 1, "additionalProperties": pattern_schema(),
                     "description": "the regions' patterns by name (each region seeded at its pattern's centre "
                                    "unless regions says otherwise)"},
        "interfaces": {"type": "array", "items": _object(INTERFACE_KEYS, required=("between", "family", "through")),
                       "description": "the interfaces between the patterns (at least one where there are several)"},
        "regions": {"type": "object", "additionalProperties": POINT,
                    "description": "a seed point [x, y] per pattern name (default: the pattern's centre)"},
        "actuation": {"anyOf": [level, {"type": "array", "items": level, "minItems": 1}],
                      "description": "staged actuation: increasing levels s in (0, 1], an equilibrium written at "
                                     "each (s = 1: the programmed metric); default [1]"},
        "constraints": {"type": "array", "items": _object(CONSTRAINT_KEYS, required=("clamp",)),
                        "description": "clamped or pinned vertices: [{clamp: SELECTION, fix: all | z}]"},
        "loads": _object(LOAD_KEYS, description="gravity and point forces"),
        "contact": _object(CONTACT_KEYS, minProperties=1, maxProperties=1,
                           description=f"what the sheet touches: one of {', '.join(CONTACT_KEYS)}"),
        "solver": section_schema("solver"),
        "output": section_schema("output"),
    }


def scene_schema() -> dict:
    """The JSON Schema (draft-07) of a scene file: every key the parser accepts, with ``description`` (units
    where they apply), ``enum`` from the registries, ``default`` from ``DEFAULTS`` and
    ``additionalProperties: false`` on every mapping."""
    props = _top_props()
    for k in TOP_KEYS:
        props.setdefault(k, {})
    props = {k: props[k] for k in TOP_KEYS if k in props}
    return dict({"$schema": SCHEMA_DRAFT, "title": "morphsim scene file"},
                **_object(props, required=("name", "material", "mesh", "patterns"),
                          description="A morphsim scene: a flat active sheet, its patterns of shape change and "
                                      "how to simulate it (morphsim scene FILE)."))


def dump(schema: Any) -> str:
    """The text of a schema as written and printed: JSON, two-space indents, keys in their order, a final
    newline."""
    import json

    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"
