"""YAML or a mapping -> a validated :class:`Scene` (plain dataclasses, no numerics beyond checking values):
``parse`` (schema, defaults, the allowed names), ``values`` (the checks of one value), ``expressions``
(the one expression compiler), ``designed`` (kind: designed resolved through the theory's inverse maps),
``build`` (specs -> domain, material and pattern objects).

May import: ``morphsim.io``, ``morphsim.theory``, ``morphsim.geometry``, ``morphsim.base``.
"""
from morphsim.base.lazy import lazy_exports

_EXPORTS = {
    "SceneError": "morphsim.base.errors",
    "Scene": "parse", "load_scene": "parse", "parse_scene": "parse", "DEFAULTS": "parse", "PATTERN_KINDS": "parse", "MATERIAL_KINDS": "parse", "FAMILIES": "parse",
    "make_domain": "build", "make_material": "build", "make_pattern": "build",
    "domain_extent": "designed", "scene_swelling": "designed", "scene_gel_design": "designed", "pattern_design": "designed", "scene_design": "designed",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
