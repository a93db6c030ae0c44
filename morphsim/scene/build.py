"""A validated scene's specs -> the objects of the theory and geometry layers (domain, materials, patterns)."""
from __future__ import annotations
from morphsim.scene.expressions import alpha_function, swelling_function, xy_function


# ----------------------------------------------------------------------------------------------
# scene -> physics objects (no meshing, no tracing here)
# ----------------------------------------------------------------------------------------------
def make_domain(domain):
    from morphsim.geometry import domain as dm

    kind, v = domain
    if kind == "disc":
        return dm.Disc(v["radius"], tuple(v["center"]))
    if kind == "rectangle":
        return dm.Rectangle(v["width"], v["height"], tuple(v["center"]))
    if kind == "ellipse":
        return dm.Ellipse(v["a"], v["b"], tuple(v["center"]))
    return dm.Polygon(v["vertices"])


def make_material(spec, center=(0.0, 0.0)):
    """The material object of ``spec``: :class:`~morphsim.theory.patterns.LCE`, :class:`~morphsim.theory.patterns.Gel`
    (an expression's ``r`` measured from ``center``) or :class:`~morphsim.theory.patterns.PassiveMaterial`."""
    from morphsim.theory.patterns import LCE, Gel, PassiveMaterial

    if spec.kind == "passive":
        return PassiveMaterial()
    if spec.kind == "gel":
        if isinstance(spec.swelling, dict):
            from morphsim.scene.designed import scene_gel_design

            return scene_gel_design(spec.swelling, center, f"{spec.path}.swelling").gel
        if not isinstance(spec.swelling, str):
            return Gel(spec.swelling)
        return Gel(swelling_function(spec.swelling, f"{spec.path}.swelling", center))
    return LCE(spec.lambda_par, spec.lambda_perp)


def make_pattern(spec, material=None):
    """The pattern object of ``spec``; ``material`` (its region's material object) decides what an
    ``isotropic`` region is: passive (:class:`~morphsim.theory.patterns.Passive`) or a gel's region."""
    from morphsim.theory import patterns as pt

    c = tuple(spec.center)
    if spec.kind == "designed":
        from morphsim.scene.designed import scene_pattern

        return scene_pattern(spec, material)
    if spec.kind == "isotropic":
        return pt.Passive() if isinstance(material, pt.PassiveMaterial) else pt.Isotropic(c)
    if spec.kind == "circle":
        return pt.Circle(c)
    if spec.kind == "radial":
        return pt.Radial(c)
    if spec.kind == "log_spiral":
        return pt.LogSpiral(spec.alpha, c)
    if spec.kind == "axisymmetric":
        return pt.Axisymmetric(alpha_function(spec.alpha_of_r, f"patterns.{spec.name}.alpha_of_r"), c)
    if spec.kind == "uniform":
        return pt.Uniform(spec.angle)
    if spec.kind == "field":
        return pt.Field(xy_function(spec.angle_of_xy, f"patterns.{spec.name}.angle"), c if spec.has_center else None)
    if spec.kind == "data":
        if spec.grid is not None:
            from morphsim.io.data import grid_angle

            fn = grid_angle(spec.file, spec.grid[0], spec.grid[1], f"patterns.{spec.name}.file")
            return pt.Field(fn, c if spec.has_center else None)
        from morphsim.io.data import CellPattern, read_cell_data

        return CellPattern(read_cell_data(spec.file, f"patterns.{spec.name}.file"), c if spec.has_center else None)
    return pt.Passive()
