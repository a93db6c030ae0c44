"""morphsim: stitched patterns of spontaneous shape change in active sheets, and their simulation.

Public names are imported lazily, so that ``import morphsim`` stays cheap and a scene pays only for
what it uses (no ODE tracing, mesher, rerun or kernel framework unless asked for).
"""
from importlib import import_module

__version__ = "0.1.0"

_EXPORTS = {
    # patterns and materials (patterns.py)
    "LCE": "patterns", "Gel": "patterns", "PassiveMaterial": "patterns", "Uniform": "patterns",
    "Circle": "patterns", "Radial": "patterns", "LogSpiral": "patterns", "Axisymmetric": "patterns",
    "Passive": "patterns", "Field": "patterns", "Isotropic": "patterns", "metric": "patterns", "spontaneous_deformation": "patterns",
    # compatibility at a point (compat.py)
    "compatible_directions": "compat", "compatibility": "compat", "twinning_quadratic": "compat",
    "critical_twinning_angle": "compat", "active_passive_angle": "compat",
    # domains (domain.py)
    "Disc": "domain", "Rectangle": "domain", "Ellipse": "domain", "Polygon": "domain",
    # interfaces (interface.py)
    "trace_interface": "interface", "Interface": "interface",
    # cones (cone.py) and crease curvature (curvature.py)
    "cone": "cones", "flat_spiral_alpha": "cones", "two_cone_isometry": "cones",
    "crease_gc": "curvature", "geodesic_curvature": "curvature",
    # scenes and runs (scene.py, run.py)
    "load_scene": "scene", "parse_scene": "scene", "Scene": "scene", "SceneError": "scene",
    "run_scene": "run", "RunResult": "run",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'morphsim' has no attribute {name!r}")
    value = getattr(import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
