"""Inverse design verified by simulation: a target surface or crease -> a pattern (the theory's direct maps)
-> a scene run through the pipeline -> the distance to the target (``command``: ``morphsim design``); any
disc-topology target (a mesh or a height field, issue 20): ``surface(target, material, ...)``
(``surface_design``: conformal gel swelling, LCE local/global director, adjoint refinement in ``adjoint``).

The names of the former ``morphsim.design`` module are re-exported here.
May import: ``morphsim.validation`` and below.
"""
from morphsim.base.lazy import lazy_exports

_EXPORTS = {
    "parse_target": "morphsim.theory.targets", "revolution": "morphsim.theory.targets", "crease": "morphsim.theory.targets", "TARGET_KINDS": "morphsim.theory.targets",
    "DesignError": "morphsim.base.errors",
    "surface_distance": "morphsim.validation.targets", "SurfaceDistance": "morphsim.validation.targets",
    "surface": "morphsim.design.surface_design", "SurfaceDesign": "morphsim.design.surface_design",
    "domain_extent": "morphsim.scene.designed", "scene_swelling": "morphsim.scene.designed", "scene_gel_design": "morphsim.scene.designed", "pattern_design": "morphsim.scene.designed", "scene_design": "morphsim.scene.designed",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
