"""A simulated sheet against theory: exact references and branches (``references``), crease curvature
measured against crease_gc (``crease``), what they share (``sheet``), distances to design targets
(``targets``) and the validation table command (``check_scenes``).

May import: ``morphsim.viz``, ``morphsim.pipeline`` and below.
"""
from morphsim.base.lazy import lazy_exports

_EXPORTS = {
    "outside_vertices": "sheet", "vertex_regions": "sheet", "junctions": "sheet", "BLUNT_FACTOR": "sheet", "ZERO_GC": "sheet",
    "Branch": "references", "centre_branches": "references", "fit_cone_half_angle": "references", "shape_rms": "references", "cone_r_min": "references", "ConeCheck": "references", "cone_check": "references", "TwistedConeCheck": "references", "twisted_cone_check": "references", "TwoConeCheck": "references", "two_cone_candidates": "references", "two_cone_check": "references", "rim_plane": "references",
    "CreaseProfile": "crease", "crease_strip": "crease", "crease_bin_length": "crease", "crease_profile": "crease", "crease_profiles": "crease", "interface_sides": "crease", "crease_error": "crease",
    "surface_distance": "targets", "SurfaceDistance": "targets", "measured_total": "targets", "MeasuredTotal": "targets",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
