"""morphsim: stitched patterns of spontaneous shape change in active sheets, and their simulation.

Public names are imported lazily, so that ``import morphsim`` stays cheap and a scene pays only for
what it uses (no ODE tracing, mesher, rerun or kernel framework unless asked for).

The package is layered; each subpackage imports only the layers below it (``lint-imports`` keeps it so,
the contract is in ``pyproject.toml``), from the top down::

    cli  >  sweep  >  design  >  validation  >  viz  >  pipeline  >  solvers  >  sim  >  scene  >  io
         >  theory  >  geometry  >  base                         (and kernels, a leaf library, below all)
"""
from morphsim.base.lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    # patterns and materials (theory/patterns.py)
    **{n: "morphsim.theory.patterns" for n in ("LCE", "Gel", "PassiveMaterial", "Uniform", "Circle", "Radial", "LogSpiral",
                                               "Axisymmetric", "Passive", "Field", "Isotropic", "metric",
                                               "spontaneous_deformation")},
    # compatibility at a point (theory/compat.py)
    **{n: "morphsim.theory.compat" for n in ("compatible_directions", "compatibility", "twinning_quadratic",
                                             "critical_twinning_angle", "active_passive_angle")},
    # domains (geometry/domain.py)
    **{n: "morphsim.geometry.domain" for n in ("Disc", "Rectangle", "Ellipse", "Polygon")},
    # interfaces (theory/interface.py), cones (theory/cones.py) and crease curvature (theory/curvature.py)
    "trace_interface": "morphsim.theory.interface", "Interface": "morphsim.theory.interface",
    "cone": "morphsim.theory.cones", "flat_spiral_alpha": "morphsim.theory.cones",
    "two_cone_isometry": "morphsim.theory.cones",
    "crease_gc": "morphsim.theory.curvature", "geodesic_curvature": "morphsim.theory.curvature",
    # scenes and runs (scene/parse.py, pipeline/run.py)
    "load_scene": "morphsim.scene.parse", "parse_scene": "morphsim.scene.parse", "Scene": "morphsim.scene.parse",
    "run_scene": "morphsim.pipeline.run", "RunResult": "morphsim.pipeline.run",
    # errors (base/errors.py)
    **{n: "morphsim.base.errors" for n in ("MorphsimError", "SceneError", "DataError", "DesignError", "StartError",
                                           "SweepError")},
}

__all__ = sorted(_EXPORTS) + ["__version__"]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
