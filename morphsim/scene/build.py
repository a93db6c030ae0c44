"""A validated scene's specs -> the objects of the theory and geometry layers (domain, materials, patterns).

The registries of the scene's kinds live here, one builder per name: :data:`DOMAIN_BUILDERS`,
:data:`MATERIAL_BUILDERS`, :data:`PATTERN_BUILDERS`.  The parser's allowed names (``DOMAINS``,
``MATERIAL_KINDS``, ``PATTERN_KINDS`` in :mod:`morphsim.scene.parse`) are their keys, in this order, so a
kind added here is accepted, listed in every message and built, with no other list to edit.  No meshing
and no tracing here; the theory's objects are imported on use.
"""
from __future__ import annotations

from morphsim.scene.expressions import alpha_function, swelling_function, xy_function

__all__ = ["make_domain", "make_material", "make_pattern", "DOMAIN_BUILDERS", "MATERIAL_BUILDERS",
           "PATTERN_BUILDERS"]


# ----------------------------------------------------------------------------------------------
# domains: kind -> builder of the validated parameters (lengths in the scene's unit)
# ----------------------------------------------------------------------------------------------
def _disc(v):
    from morphsim.geometry.domain import Disc

    return Disc(v["radius"], tuple(v["center"]))


def _rectangle(v):
    from morphsim.geometry.domain import Rectangle

    return Rectangle(v["width"], v["height"], tuple(v["center"]))


def _ellipse(v):
    from morphsim.geometry.domain import Ellipse

    return Ellipse(v["a"], v["b"], tuple(v["center"]))


def _polygon(v):
    from morphsim.geometry.domain import Polygon

    return Polygon(v["vertices"])


DOMAIN_BUILDERS = {"disc": _disc, "rectangle": _rectangle, "ellipse": _ellipse, "polygon": _polygon}


def make_domain(domain):
    """The domain object of ``(kind, parameters)`` (the parser's ``Scene.domain``)."""
    kind, v = domain
    return DOMAIN_BUILDERS[kind](v)


# ----------------------------------------------------------------------------------------------
# materials: kind -> builder of the MaterialSpec (an expression's r measured from ``center``)
# ----------------------------------------------------------------------------------------------
def _lce(spec, center):
    from morphsim.theory.patterns import LCE

    return LCE(spec.lambda_par, spec.lambda_perp)


def _gel(spec, center):
    from morphsim.theory.patterns import Gel

    if isinstance(spec.swelling, dict):
        from morphsim.scene.designed import scene_gel_design

        return scene_gel_design(spec.swelling, center, f"{spec.path}.swelling").gel
    if not isinstance(spec.swelling, str):
        return Gel(spec.swelling)
    return Gel(swelling_function(spec.swelling, f"{spec.path}.swelling", center))


def _passive(spec, center):
    from morphsim.theory.patterns import PassiveMaterial

    return PassiveMaterial()


MATERIAL_BUILDERS = {"lce": _lce, "gel": _gel, "passive": _passive}


def make_material(spec, center=(0.0, 0.0)):
    """The material object of ``spec``: :class:`~morphsim.theory.patterns.LCE`, :class:`~morphsim.theory.patterns.Gel`
    (an expression's ``r`` measured from ``center``) or :class:`~morphsim.theory.patterns.PassiveMaterial`."""
    return MATERIAL_BUILDERS[spec.kind](spec, center)


# ----------------------------------------------------------------------------------------------
# patterns: kind -> builder of the PatternSpec, given its region's material object
# ----------------------------------------------------------------------------------------------
def _centre(spec):
    """The pattern's centre, or None for a field or data pattern whose scene gave none."""
    return tuple(spec.center) if spec.has_center else None


def _designed(spec, material):
    from morphsim.scene.designed import scene_pattern

    return scene_pattern(spec, material)


def _isotropic(spec, material):
    from morphsim.theory import patterns as pt

    return pt.Passive() if isinstance(material, pt.PassiveMaterial) else pt.Isotropic(tuple(spec.center))


def _field(spec, material):
    from morphsim.theory.patterns import Field

    return Field(xy_function(spec.angle_of_xy, f"patterns.{spec.name}.angle"), _centre(spec))


def _data(spec, material):
    from morphsim.theory.patterns import Field

    if spec.grid is not None:
        from morphsim.io.data import grid_angle

        return Field(grid_angle(spec.file, spec.grid[0], spec.grid[1], f"patterns.{spec.name}.file"), _centre(spec))
    from morphsim.io.data import CellPattern, read_cell_data

    return CellPattern(read_cell_data(spec.file, f"patterns.{spec.name}.file"), _centre(spec))


def _simple(cls_name: str, *fields):
    """A builder ``theory.patterns.<cls_name>(*spec.<fields>, centre)`` (``fields`` before the centre)."""
    def build(spec, material):
        from morphsim.theory import patterns as pt

        return getattr(pt, cls_name)(*(getattr(spec, f) for f in fields), tuple(spec.center))
    return build


def _axisymmetric(spec, material):
    from morphsim.theory.patterns import Axisymmetric

    return Axisymmetric(alpha_function(spec.alpha_of_r, f"patterns.{spec.name}.alpha_of_r"), tuple(spec.center))


def _uniform(spec, material):
    from morphsim.theory.patterns import Uniform

    return Uniform(spec.angle)


def _passive_pattern(spec, material):
    from morphsim.theory.patterns import Passive

    return Passive()


PATTERN_BUILDERS = {
    "circle": _simple("Circle"), "radial": _simple("Radial"), "log_spiral": _simple("LogSpiral", "alpha"),
    "axisymmetric": _axisymmetric, "designed": _designed, "uniform": _uniform, "field": _field, "data": _data,
    "isotropic": _isotropic, "passive": _passive_pattern,
}


def make_pattern(spec, material=None):
    """The pattern object of ``spec``; ``material`` (its region's material object) decides what an
    ``isotropic`` region is: passive (:class:`~morphsim.theory.patterns.Passive`) or a gel's region."""
    return PATTERN_BUILDERS[spec.kind](spec, material)
