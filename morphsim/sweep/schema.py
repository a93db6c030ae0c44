"""The JSON Schema (draft-07) of sweep files (:mod:`morphsim.sweep.spec`), built from the parser's own names:
the top-level keys (``SWEEP_KEYS``), the spaced-value forms (``SPACES``), the figures ``collect`` may name
(:data:`morphsim.sweep.figures.FIGURES`, or ``summary.<dotted path>``) and, for an inline ``base``, the scene
schema (:func:`morphsim.scene.schema.scene_schema`).  ``set`` and ``vary`` take dotted scene keys, which the
schema checks for their spelling as paths only: whether the scene has the key is the parser's check (it
names the key).  A key added to ``SWEEP_KEYS`` needs one line in :data:`TOP_PROPS`.
"""
from __future__ import annotations

from typing import Dict

from morphsim.scene.schema import SCHEMA_DRAFT, scene_schema
from morphsim.sweep.figures import FIGURES, SUMMARY_PREFIX
from morphsim.sweep.spec import SPACES, SWEEP_DEFAULTS, SWEEP_KEYS

__all__ = ["sweep_schema", "TOP_PROPS"]

#: a dotted scene key (``material.thickness``, ``patterns.A.alpha``, ``interfaces.0.family``)
DOTTED = r"^[^.\s]+(\.[^.\s]+)*$"


def _values() -> dict:
    """One ``vary`` entry: a non-empty list, or ``{linspace | logspace: [start, stop, count]}``."""
    spaced = {s: {"type": "array", "minItems": 3, "maxItems": 3,
                  "items": [{"type": "number"}, {"type": "number"}, {"type": "integer", "minimum": 1}],
                  "description": f"[start, stop, count]: count values from start to stop, both included"
                                 + (" (geometric: the end values themselves, > 0, not exponents)"
                                    if s == "logspace" else "")}
              for s in SPACES}
    return {"anyOf": [{"type": "array", "minItems": 1},
                      {"type": "object", "properties": spaced, "additionalProperties": False,
                       "minProperties": 1, "maxProperties": 1}],
            "description": f"the values: a list, or {{{' | '.join(SPACES)}: [start, stop, count]}}"}


def _zip_group() -> dict:
    return {"type": "object", "minProperties": 1, "propertyNames": {"pattern": DOTTED},
            "additionalProperties": _values(),
            "description": "scene keys whose lists (of one length) vary together"}


def _vary() -> dict:
    group = _zip_group()
    return {"type": "object", "propertyNames": {"pattern": DOTTED},
            "properties": {
                "zip": {"anyOf": [{"type": "array", "items": group}, group],
                        "description": "groups of keys that vary together (one axis each)"},
                "base": {"type": "array", "minItems": 1, "items": {"type": "string"},
                         "description": "vary the scene file itself (relative to the sweep file)"}},
            "additionalProperties": _values(),
            "description": "scene keys by their dotted path (each an axis of the grid, the last changing fastest)"}


def _collect() -> dict:
    name = {"anyOf": [{"enum": list(FIGURES)},
                      {"type": "string", "pattern": "^" + SUMMARY_PREFIX.replace(".", r"\.") + ".+"}]}
    return {"type": "array", "minItems": 1, "items": name,
            "description": f"the figures of each run: {', '.join(FIGURES)}, or {SUMMARY_PREFIX}<dotted path in "
                           "summary.json>"}


#: the sweep file's keys (``SWEEP_KEYS``): schema and meaning
TOP_PROPS: Dict[str, dict] = {
    "name": {"type": "string", "pattern": r"^[^/\\\s]+$",
             "description": "the sweep's name (default: the file's stem; no spaces or slashes)"},
    "description": {"type": "string", "description": "free text"},
    "base": {"anyOf": [{"type": "string", "minLength": 1}, {"$comment": "inline scene"}],
             "description": "the scene: a scene file relative to the sweep file, or an inline scene mapping"},
    "set": {"type": "object", "propertyNames": {"pattern": DOTTED, "not": {"const": "base"}},
            "description": "scene keys (dotted paths) set for every run (defaults: "
                           + ", ".join(f"{k}: {v}" for k, v in SWEEP_DEFAULTS.items()) + ")"},
    "vary": {},
    "collect": {},
    "timeout_s": {"type": "number", "exclusiveMinimum": 0,
                  "description": "seconds; a run taking longer is stopped and is a failed row"},
    "runner": {"type": "string", "pattern": ".:.",
               "description": "a run function instead of morphsim's: 'file.py:function' or 'module:function'"},
}


def sweep_schema() -> dict:
    """The JSON Schema (draft-07) of a sweep file: ``additionalProperties: false`` at its top level and in
    its spaced values; an inline ``base`` checked as a scene."""
    props = {k: dict(TOP_PROPS.get(k, {})) for k in SWEEP_KEYS}
    props["vary"] = _vary()
    props["collect"] = _collect()
    inline = {k: v for k, v in scene_schema().items() if k not in ("$schema", "title")}
    props["base"]["anyOf"] = [{"type": "string", "minLength": 1}, inline]
    return {"$schema": SCHEMA_DRAFT, "title": "morphsim sweep file", "type": "object", "properties": props,
            "additionalProperties": False, "required": ["base"],
            "description": "A family of runs of one scene (morphsim sweep FILE): the grid of the varied keys."}
