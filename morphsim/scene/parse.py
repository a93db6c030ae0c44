"""Scene files: schema, defaults (the one place they live) and validation.

A scene is a YAML mapping (see ``scenes/*.yaml`` and the README).  ``load_scene(path)`` parses and
validates it *before* anything is meshed or compiled; any problem raises :class:`SceneError` with one
message naming the key path, the value and what is allowed.  The result is a tree of plain
dataclasses; nothing here does numerics beyond checking values.

Units: lengths in the scene's unit (the domain's); thickness in the same unit; angles in radians
(alpha from the radial direction to the director); ``mu`` and ``density`` default to 1.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from morphsim.base.errors import SceneError
from morphsim.base.files import read_yaml
from morphsim.base.term_names import names_of_role
from morphsim.scene.experiment import parse_constraints, parse_contact, parse_loads
from kernels import BACKENDS as BACKEND_REGISTRY
from morphsim.scene.build import DOMAIN_BUILDERS, MATERIAL_BUILDERS, PATTERN_BUILDERS, make_domain
from morphsim.scene.expressions import xyr_code, alpha_function, xy_function
from morphsim.scene.expressions import EXPR_NAMES
from morphsim.scene.values import as_bool, as_choice, fail, check_keys, as_mapping, as_number, as_point

__all__ = ["Scene", "load_scene", "parse_scene", "DEFAULTS", "PATTERN_KINDS", "MATERIAL_KINDS", "FAMILIES",
           "DOMAINS", "BACKENDS", "DEVICES", "PRECISIONS", "DAMPINGS", "FINISHES", "METRICS", "STRETCHES",
           "STRETCH_AUTO", "BUCKLES", "TOP_KEYS", "SHEET_KEYS", "MATERIAL_KEYS", "MESH_FITS"]




# ----------------------------------------------------------------------------------------------
# defaults: the one place
# ----------------------------------------------------------------------------------------------
DEFAULTS: Dict[str, Dict[str, Any]] = {
    "material": {"lambda_perp": None, "mu": 1.0, "density": 1.0},
    # fit auto: the mesh's edges flipped to the programmed metric where it makes slivers
    # (morphsim.pipeline.assemble.fit_mesh, morphsim.geometry.metric_flips)
    "mesh": {"min_angle": 30.0, "fit": "auto"},
    # stretch auto: springs, or neo_hookean under strong programmed contraction (morphsim.pipeline.assemble.choose_stretch)
    "model": {"metric": "edge", "stretch": "auto", "gauss_points": 3},
    "solver": {
        # warp: the default (the Newton finish's Hessian kernels are Warp, so a run pays for one kernel framework;
        # same throughput as Taichi on 2 cores, 0.4 s set-up against 1.2 s); taichi: multithreaded CPU kernels
        "backend": "warp", "device": "cpu", "precision": "f64", "threads": None,
        "damping": "fire",          # fire | viscous | kinetic
        "finish": "newton",         # newton: second-order finish after the ramp (morphsim/solvers/newton.py) | dynamic
        "finish_after": "auto",     # steps at full actuation before the finish (auto: solver.AUTO_SETTLE, the ramp's end)
        "finish_tol": 1e-8,         # finish target: max vertex force / (mu h edge)
        "finish_max_iter": 300,     # Newton iterations
        "coarse": "auto",           # ramp on a coarser mesh, then Newton there and on the scene's mesh (morphsim/pipeline/coarse.py): auto | off | an edge length
        "ramp_steps": "auto",       # steps of the actuation ramp s: 0 -> 1; auto: solver.auto_ramp_steps
        "max_steps": 200000,
        "dt_safety": 1.2,           # multiple of the Gershgorin stable-step bound (measured limit: 1.5-1.8x it)
        "tol_force": 1e-5,          # max vertex force / (mu h edge)
        "tol_kinetic": 1e-10,       # kinetic energy / (mu h area)
        "viscous": None,            # damping rate gamma for 'viscous' (None: from the slowest bending mode)
        "initial_amplitude": 0.1,   # symmetry-breaking bump height / domain size
        "initial_width": 0.5,       # bump width / domain size
    },
    # vtu_every: a VTU every N recorded frames plus the final state, and series.pvd (morphsim/io/series.py)
    "output": {"dir": None, "every": 100, "record": True, "vtu": True, "vtu_every": None},
}

#: the allowed names, each read from its registry: pattern, material and domain kinds from their builders
#: (:mod:`morphsim.scene.build`), backends from ``kernels/__init__.py``, stretch terms from the term files
PATTERN_KINDS = tuple(PATTERN_BUILDERS)
GRID_EXTENSIONS = (".npy", ".csv")
MATERIAL_KINDS = tuple(MATERIAL_BUILDERS)
_SHEET_KEYS = ("thickness", "mu", "density")
_MATERIAL_KEYS = {"lce": ("lambda_par", "lambda_perp"), "gel": ("swelling",), "passive": ()}
#: ``model.stretch``: ``auto`` (chosen from the programmed contraction) or a stretch term's name
STRETCH_AUTO = "auto"
STRETCHES = (STRETCH_AUTO,) + tuple(names_of_role("stretch"))
#: ``patterns.<P>.buckle``: the sign of the initial bump at the pattern's centre; auto (the default where the
#: pattern programs a curvature): the side that curvature bends to; none: no bump
BUCKLES = ("up", "down", "auto", "none")
FAMILIES = ("bisector", "orthogonal", "continuous", "plus", "minus", "first", "second")
DOMAINS = tuple(DOMAIN_BUILDERS)
BACKENDS = tuple(BACKEND_REGISTRY)
DEVICES = ("cpu", "cuda")
PRECISIONS = ("f64", "f32")
DAMPINGS = ("fire", "viscous", "kinetic")
FINISHES = ("newton", "dynamic")
METRICS = ("edge", "centroid")
#: ``mesh.fit``: auto (flip where the programmed metric makes slivers), programmed (always), reference (never)
MESH_FITS = ("auto", "programmed", "reference")

_TOP_KEYS = ("name", "description", "material", "domain", "mesh", "model", "patterns", "interfaces",
             "regions", "actuation", "constraints", "loads", "contact", "solver", "output")
#: the allowed keys by their public names (the JSON Schema reads them: morphsim/scene/schema.py)
TOP_KEYS = _TOP_KEYS
SHEET_KEYS = _SHEET_KEYS
MATERIAL_KEYS = _MATERIAL_KEYS


# ----------------------------------------------------------------------------------------------
# dataclasses
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MaterialSpec:
    """A material as the scene gives it.  ``kind``: ``lce`` (stretches ``lambda_par`` along the director,
    ``lambda_perp`` across it; default ``lambda_par ** -0.5``), ``gel`` (isotropic in-plane linear stretch
    ``swelling``: a number, or an expression in ``x``, ``y`` and ``r``, the distance from the pattern's
    centre; programmed metric ``swelling^2 I``, actuated thickness ``swelling * thickness``) or ``passive``
    (no shape change); a designed gel's ``swelling`` is ``{target: ..., at_center: 1, range: [lo, hi]}``
    (:func:`morphsim.scene.designed.scene_swelling`).  ``thickness`` (scene length), ``mu`` and ``density`` belong to the whole sheet
    (the top-level ``material``); a pattern's own material inherits them.  ``path``: where it was given."""

    lambda_par: Optional[float]
    thickness: float
    lambda_perp: Optional[float] = None
    mu: float = 1.0
    density: float = 1.0
    kind: str = "lce"
    swelling: Any = None
    path: str = field(default="material", compare=False)


@dataclass(frozen=True)
class PatternSpec:
    name: str
    kind: str
    center: Tuple[float, float] = (0.0, 0.0)
    alpha: Optional[float] = None           # log_spiral
    alpha_of_r: Optional[str] = None        # axisymmetric: an expression in r
    angle: Optional[float] = None           # uniform: absolute director angle
    angle_of_xy: Optional[str] = None       # field: the absolute director angle, an expression in x, y
    has_center: bool = True                 # field, data: whether the scene gave a centre (a singular point)
    file: Optional[str] = None              # data: the file (absolute path): a mesh with cell data, or a grid
    grid: Optional[Tuple[Tuple[float, float], Tuple[float, float]]] = None   # data: a grid's x and y ranges
    buckle: str = "up"                      # up | down | auto | none: the initial bump at the centre (BUCKLES)
    #: programmed curvature (the second fundamental form bbar, 1 / length): ("umbilic", K) for bbar = K abar
    #: (a sphere of radius 1 / |K| in the programmed metric), ("tensor", b11, b12, b22) in reference
    #: coordinates; None: flat rest angles.  Positive curves the sheet towards +z
    curvature: Optional[tuple] = None
    #: a bilayer: this pattern is the top (+z) half and ``bottom`` the director pattern of the bottom half
    #: (same material); the region's metric and curvature are the bilayer's (:mod:`morphsim.theory.bilayer`)
    bottom: Optional["PatternSpec"] = None
    material: Optional[MaterialSpec] = None  # the region's material (its own, or the sheet's)
    target: Optional[dict] = None           # designed: the target surface (morphsim.theory.targets.parse_target)


@dataclass(frozen=True)
class InterfaceSpec:
    between: Tuple[str, str]
    family: str
    through: Tuple[float, float]
    towards: Optional[Tuple[float, float]] = None   # trace only the half heading towards this point


@dataclass(frozen=True)
class Scene:
    name: str
    material: MaterialSpec
    domain: Tuple[str, Any]                 # ("disc", {"radius": 1.0, "center": (0, 0)}) ...
    edge: float
    min_angle: float
    patterns: Dict[str, PatternSpec]
    interfaces: List[InterfaceSpec]
    regions: Dict[str, Tuple[float, float]]
    model: Dict[str, Any]
    solver: Dict[str, Any]
    output: Dict[str, Any]
    description: str = ""
    path: Optional[str] = None
    raw: Optional[dict] = field(default=None, compare=False, repr=False)   # the mapping it was parsed from
    actuation: Tuple[float, ...] = (1.0,)   # the levels s at which equilibria are written (staged actuation)
    mesh_file: Optional[str] = None         # mesh.file (absolute path): the sheet's mesh is this file's triangles
    constraints: Tuple = ()                 # ConstraintSpec, ... (morphsim.scene.experiment)
    loads: Optional[Any] = None             # LoadSpec or None
    contact: Optional[Any] = None           # TableSpec, SlidesSpec or None (morphsim.scene.experiment)
    mesh_fit: str = "auto"                  # mesh.fit (MESH_FITS): edges flipped to the programmed metric?

    def with_overrides(self, changes: Optional[Dict[str, Any]] = None, solver: Optional[dict] = None,
                       output: Optional[dict] = None) -> "Scene":
        """A new scene with keys replaced and validated again, as if the file had said so.  ``changes`` maps
        dotted key paths of the scene file to values (``{"material.thickness": 0.005, "patterns.A.alpha":
        1.1, "interfaces.0.family": "plus", "solver.coarse": "off"}``; a list entry by its index);
        ``solver`` / ``output``: keys of those sections.  Raises :class:`SceneError` naming the key."""
        if self.raw is None:                          # built in code, not parsed: sections only
            if changes:
                raise SceneError(f"{next(iter(changes))}: this scene was not read from a file or mapping; "
                                 "build it with load_scene or parse_scene to override any key")
            s = dict(self.solver, **(solver or {}))
            _check_solver(s, "solver")
            return replace(self, solver=s, output=dict(self.output, **(output or {})))
        import copy

        raw = copy.deepcopy(self.raw)
        items = dict(changes or {})
        items.update({f"solver.{k}": v for k, v in (solver or {}).items()})
        items.update({f"output.{k}": v for k, v in (output or {}).items()})
        for key, value in items.items():
            _set_path(raw, key, value)
        return parse_scene(raw, self.path)
















EXPR_NAMES.update(pi=math.pi, e=math.e, atan2=np.arctan2, atan=np.arctan)
















def _auto_or_count(v, path):
    """``auto`` or an integer >= 0 (a step count)."""
    if v != "auto":
        try:
            as_number(v, path, lo=0, integer=True)
        except SceneError as exc:
            raise SceneError(f"{exc}, or auto") from None


def _check_solver(s, path):
    as_choice(s["backend"], f"{path}.backend", BACKENDS)
    as_choice(s["device"], f"{path}.device", DEVICES)
    as_choice(s["precision"], f"{path}.precision", PRECISIONS)
    as_choice(s["damping"], f"{path}.damping", DAMPINGS)
    as_number(s["threads"], f"{path}.threads", lo=1, integer=True, allow_none=True)
    _auto_or_count(s["ramp_steps"], f"{path}.ramp_steps")
    as_number(s["max_steps"], f"{path}.max_steps", lo=1, integer=True)
    as_number(s["dt_safety"], f"{path}.dt_safety", lo=0, lo_open=True, hi=2.0)
    as_number(s["tol_force"], f"{path}.tol_force", lo=0, lo_open=True)
    as_number(s["tol_kinetic"], f"{path}.tol_kinetic", lo=0, lo_open=True)
    as_number(s["viscous"], f"{path}.viscous", lo=0, allow_none=True)
    as_number(s["initial_amplitude"], f"{path}.initial_amplitude", lo=0)
    as_number(s["initial_width"], f"{path}.initial_width", lo=0, lo_open=True)
    as_choice(s["finish"], f"{path}.finish", FINISHES)
    _auto_or_count(s["finish_after"], f"{path}.finish_after")
    as_number(s["finish_tol"], f"{path}.finish_tol", lo=0, lo_open=True)
    as_number(s["finish_max_iter"], f"{path}.finish_max_iter", lo=0, integer=True)
    if isinstance(s["coarse"], bool):              # YAML 1.1 reads an unquoted off / on as false / true
        s["coarse"] = "auto" if s["coarse"] else "off"
    if s["coarse"] not in ("auto", "off"):
        try:
            as_number(s["coarse"], f"{path}.coarse", lo=0, lo_open=True)
        except SceneError as exc:
            raise SceneError(f"{exc}, or auto, or off (an edge length for the ramp's mesh)") from None
        if s["finish"] == "dynamic":
            fail(f"{path}.coarse", s["coarse"], "a coarse ramp needs solver.finish: newton (the dynamic finish "
                  "relaxes on the scene's mesh); use auto or off")


def _section(raw, key, path=None):
    path = path or key
    given = raw.get(key, {}) or {}
    as_mapping(given, path)
    check_keys(given, path, tuple(DEFAULTS[key]))
    return dict(DEFAULTS[key], **given)


# ----------------------------------------------------------------------------------------------
# the parser
# ----------------------------------------------------------------------------------------------
def _parse_material(raw, path: str = "material", sheet: Optional[MaterialSpec] = None) -> MaterialSpec:
    """The top-level ``material`` (``sheet`` None: it carries the sheet's thickness, mu and density) or a
    pattern's own ``material`` (inheriting those from ``sheet``)."""
    m = as_mapping(raw, path)
    allowed = ("lambda_par", "lambda_perp") + _SHEET_KEYS + ("kind", "swelling")
    check_keys(m, path, allowed, required=("thickness",) if sheet is None else ())
    kind = as_choice(m.get("kind", "lce"), f"{path}.kind", MATERIAL_KINDS)
    own = _MATERIAL_KEYS[kind]
    for k in m:
        if k not in own and k not in _SHEET_KEYS + ("kind",):
            raise SceneError(f"{path}.{k}: not used by material kind {kind!r}" +
                             (f" (it takes {', '.join(own)})" if own else " (a passive material takes only thickness, mu and density)"))
    for k in own[:1]:
        if k not in m:
            raise SceneError(f"{path}.{k}: missing (required for material kind {kind!r})")
    swelling = None
    if kind == "gel":
        swelling = m["swelling"]
        if isinstance(swelling, str):
            xyr_code(swelling, f"{path}.swelling")
        elif isinstance(swelling, dict):              # designed: the swelling that makes a target surface
            from morphsim.scene.designed import scene_swelling

            swelling = scene_swelling(swelling, f"{path}.swelling")
        else:
            swelling = as_number(swelling, f"{path}.swelling", lo=0, lo_open=True)
    # a pattern's own material inherits the sheet's thickness, mu and density unless it gives its own (a
    # region of another thickness or modulus: per-triangle values in the model)
    inherit = {} if sheet is None else {"thickness": sheet.thickness, "mu": sheet.mu, "density": sheet.density}
    base = MaterialSpec(
        lambda_par=None,
        thickness=as_number(m.get("thickness", inherit.get("thickness")), f"{path}.thickness", lo=0, lo_open=True),
        mu=as_number(m.get("mu", inherit.get("mu", 1.0)), f"{path}.mu", lo=0, lo_open=True),
        density=as_number(m.get("density", inherit.get("density", 1.0)), f"{path}.density", lo=0, lo_open=True))
    return replace(base, kind=kind, path=path, swelling=swelling,
                   lambda_par=as_number(m["lambda_par"], f"{path}.lambda_par", lo=0, lo_open=True) if kind == "lce" else None,
                   lambda_perp=as_number(m.get("lambda_perp"), f"{path}.lambda_perp", lo=0, lo_open=True, allow_none=True))



def _parse_domain(raw) -> tuple:
    d = as_mapping(raw["domain"], "domain")
    if len(d) != 1 or next(iter(d)) not in DOMAINS:
        fail("domain", d, f"expected exactly one of: {', '.join(DOMAINS)}")
    kind, spec = next(iter(d.items()))
    if kind == "polygon":
        if not isinstance(spec, list) or len(spec) < 3:
            fail("domain.polygon", spec, "expected a list of at least three [x, y] vertices")
        return ("polygon", {"vertices": tuple(as_point(p, f"domain.polygon[{i}]") for i, p in enumerate(spec))})
    else:
        as_mapping(spec, f"domain.{kind}")
        fields = {"disc": ("radius",), "rectangle": ("width", "height"), "ellipse": ("a", "b")}[kind]
        check_keys(spec, f"domain.{kind}", fields + ("center",), required=fields)
        vals = {k: as_number(spec[k], f"domain.{kind}.{k}", lo=0, lo_open=True) for k in fields}
        vals["center"] = as_point(spec.get("center", [0.0, 0.0]), f"domain.{kind}.center")
        return (kind, vals)


def _parse_mesh(raw, size: float) -> tuple:
    """``(edge, min_angle)``."""
    mesh = as_mapping(raw["mesh"], "mesh")
    check_keys(mesh, "mesh", ("edge", "min_angle", "fit"), required=("edge",))
    edge = as_number(mesh["edge"], "mesh.edge", lo=0, lo_open=True)
    if edge > size / 4:
        fail("mesh.edge", mesh["edge"], f"must be well below the domain size ({size:.3g}): at most {size / 4:.3g}")
    min_angle = as_number(mesh.get("min_angle", DEFAULTS["mesh"]["min_angle"]), "mesh.min_angle", lo=0, hi=34.0)

    return edge, min_angle


def _pattern_kind(p, pp, mat: MaterialSpec) -> str:
    """The pattern's kind, checked against its material: a director kind needs an LCE, ``isotropic`` (the
    default where ``kind`` is left out) a gel or passive material, ``passive`` no material of its own."""
    if "kind" not in p:
        if mat.kind == "lce":
            raise SceneError(f"{pp}.kind: missing (required for an LCE region; allowed: {', '.join(PATTERN_KINDS)}); "
                             "only a gel or passive region may leave it out")
        return "isotropic"
    k = as_choice(p["kind"], f"{pp}.kind", PATTERN_KINDS)
    if k == "passive" and "material" in p and mat.kind != "passive":
        raise SceneError(f"{pp}.material.kind = {mat.kind!r}: a region of kind passive is of passive material; "
                         "its material may give only thickness, mu and density")
    if k == "isotropic" and mat.kind == "lce":
        fail(f"{pp}.kind", k, f"a region without a director needs a gel or passive material ({mat.path}.kind is "
              f"lce); give {pp}.material: {{kind: gel, swelling: ...}}")
    if k not in ("isotropic", "passive", "data") and mat.kind != "lce":
        fail(f"{pp}.kind", k, f"a {mat.kind} region has no director ({mat.path}.kind is {mat.kind}); leave kind out "
              "(or write kind: isotropic)")
    return k


def _parse_patterns(raw, sheet: MaterialSpec, mesh_file: Optional[str] = None,
                    base_dir: str = ".") -> Dict[str, PatternSpec]:
    pats = as_mapping(raw["patterns"], "patterns")
    if not pats:
        fail("patterns", pats, "expected at least one pattern")
    patterns = {}
    for pname, p in pats.items():
        pp = f"patterns.{pname}"
        as_mapping(p, pp)
        check_keys(p, pp, ("kind", "center", "alpha", "alpha_of_r", "angle", "buckle", "material", "file", "grid", "target",
                           "curvature", "bottom"))
        if "bottom" in p and "curvature" in p:
            raise SceneError(f"{pp}.bottom: a bilayer programs its own curvature; give {pp}.bottom or "
                             f"{pp}.curvature, not both")
        own = p.get("material")
        if p.get("kind") == "passive" and isinstance(own, dict) and "kind" not in own:
            own = dict(own, kind="passive")          # a passive region's own thickness, mu or density
        mat = _parse_material(own, f"{pp}.material", sheet) if "material" in p else sheet
        k = _pattern_kind(p, pp, mat)
        need = {"log_spiral": "alpha", "axisymmetric": "alpha_of_r", "uniform": "angle", "field": "angle",
                "designed": "target"}.get(k)
        for extra in ("file", "grid") if k != "data" else ():
            if extra in p:
                raise SceneError(f"{pp}.{extra}: not used by kind {k!r} (only kind data reads a file)")
        for extra in ("alpha", "alpha_of_r", "angle", "target"):
            if extra in p and extra != need:
                raise SceneError(f"{pp}.{extra}: not used by kind {k!r}" +
                                 (f" (it takes {need})" if need else ""))
        if need and need not in p:
            raise SceneError(f"{pp}.{need}: missing (required for kind {k!r})")
        spec = PatternSpec(
            name=str(pname), kind=k, center=as_point(p.get("center", [0.0, 0.0]), f"{pp}.center"),
            alpha=as_number(p["alpha"], f"{pp}.alpha") if k == "log_spiral" else None,
            alpha_of_r=p.get("alpha_of_r") if k == "axisymmetric" else None,
            angle=as_number(p["angle"], f"{pp}.angle") if k == "uniform" else None,
            angle_of_xy=p["angle"] if k == "field" else None,
            has_center=k not in ("field", "data") or "center" in p,
            buckle=as_choice(p.get("buckle", "auto" if "curvature" in p or "bottom" in p or k == "data" else "up"), f"{pp}.buckle",
                             BUCKLES),
            bottom=_bottom_layer(p["bottom"], pname, p, mat, mesh_file, base_dir) if "bottom" in p else None,
            curvature=_curvature(p["curvature"], f"{pp}.curvature") if "curvature" in p else None, material=mat,
            target=_designed_target(p["target"], f"{pp}.target") if k == "designed" else None,
            **(_parse_data_pattern(p, pp, mat, mesh_file, base_dir) if k == "data" else {}))
        if k == "axisymmetric":
            alpha_function(spec.alpha_of_r, f"{pp}.alpha_of_r")
        if k == "field":
            xy_function(spec.angle_of_xy, f"{pp}.angle")
        patterns[str(pname)] = spec

    return patterns


def _bottom_layer(v, pname, p, mat, mesh_file, base_dir) -> "PatternSpec":
    """``patterns.<P>.bottom``: the bottom half's director pattern, parsed as a pattern of the same material
    (kinds with a director; its centre defaults to the top's); errors name ``patterns.<P>.bottom.<key>``."""
    pp = f"patterns.{pname}.bottom"
    as_mapping(v, pp)
    for key in ("material", "buckle", "curvature", "bottom", "target"):
        if key in v:
            raise SceneError(f"{pp}.{key}: not used by a bilayer's bottom half (it takes the director keys: kind, "
                             "center, alpha, alpha_of_r, angle, file, grid)")
    if mat.kind != "lce":
        raise SceneError(f"{pp}: a bilayer of director patterns needs an LCE material (patterns.{pname}'s is "
                         f"{mat.kind!r})")
    sub = dict(v)
    sub.setdefault("center", p.get("center", [0.0, 0.0]))
    spec = _parse_patterns({"patterns": {f"{pname}.bottom": sub}}, mat, mesh_file, base_dir)[f"{pname}.bottom"]
    return replace(spec, material=mat)


def _curvature(v, path: str) -> tuple:
    """``patterns.<P>.curvature``: a number ``K`` (bbar = K abar) or ``[b11, b12, b22]`` /
    ``[[b11, b12], [b12, b22]]`` (reference coordinates), in 1 / length."""
    allowed = ("a number K (bbar = K abar: a sphere of radius 1/K) or [b11, b12, b22] or [[b11, b12], [b12, b22]] "
               "(1 / length, reference coordinates); each a number or an expression in x, y, r")

    def component(c, p):
        if isinstance(c, str):
            xyr_code(c, p)                   # validated here, evaluated on the mesh (morphsim.pipeline.assemble)
            return c
        return as_number(c, p)

    if isinstance(v, str) or (isinstance(v, (int, float)) and not isinstance(v, bool)):
        return ("umbilic", component(v, path))
    if isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(r, (list, tuple)) and len(r) == 2 for r in v):
        b = [[component(v[i][j], f"{path}[{i}][{j}]") for j in range(2)] for i in range(2)]
        if b[0][1] != b[1][0]:
            fail(path, v, "a symmetric tensor (b12 = b21); " + allowed)
        return ("tensor", b[0][0], b[0][1], b[1][1])
    if isinstance(v, (list, tuple)) and len(v) == 3:
        return ("tensor",) + tuple(component(c, f"{path}[{i}]") for i, c in enumerate(v))
    fail(path, v, allowed)


def _designed_target(target, path: str) -> dict:
    """A designed pattern's target, validated by :func:`morphsim.scene.designed.scene_target` (imported only here)."""
    from morphsim.scene.designed import scene_target

    return scene_target(target, path)


def _resolve(value, path: str, base_dir: str) -> str:
    """A file named in the scene, relative to the scene file's folder (or the working folder)."""
    if not isinstance(value, str) or not value.strip():
        fail(path, value, "expected a file path (relative to the scene file's folder)")
    return os.path.normpath(os.path.join(base_dir, os.path.expanduser(value)))


def _parse_data_pattern(p, pp, mat: MaterialSpec, mesh_file: Optional[str], base_dir: str) -> dict:
    """``file`` and ``grid`` of a ``kind: data`` pattern, the file read once here so that a missing file or
    cell-data name fails before anything runs (:mod:`morphsim.io.data`)."""
    from morphsim.io.data import read_cell_data

    if "file" not in p and mesh_file is None:
        raise SceneError(f"{pp}.file: missing (required for kind 'data' unless mesh.file gives the data)")
    path = _resolve(p["file"], f"{pp}.file", base_dir) if "file" in p else mesh_file
    key = f"{pp}.file" if "file" in p else "mesh.file"
    grid = None
    if os.path.splitext(path)[1].lower() in GRID_EXTENSIONS:
        from morphsim.io.data import grid_angle

        if "grid" not in p:
            raise SceneError(f"{pp}.grid: missing (required for a sampled grid: grid: {{x: [x0, x1], y: [y0, y1]}})")
        g = as_mapping(p["grid"], f"{pp}.grid")
        check_keys(g, f"{pp}.grid", ("x", "y"), required=("x", "y"))
        grid = tuple(as_point(g[a], f"{pp}.grid.{a}") for a in ("x", "y"))
        for a, (lo, hi) in zip("xy", grid):
            if not hi > lo:
                fail(f"{pp}.grid.{a}", list((lo, hi)), "expected an increasing range [low, high]")
        grid_angle(path, grid[0], grid[1], key)
        has_stretch = False
    else:
        if "grid" in p:
            raise SceneError(f"{pp}.grid: not used with a mesh file (only with {', '.join(GRID_EXTENSIONS)} grids)")
        data = read_cell_data(path, key)
        has_stretch = data.has_metric() or "lambda_par" in data.cells
    if not has_stretch and mat.kind != "lce":
        raise SceneError(f"{key} = {path!r}: gives director angles only, so the region's material must be an LCE "
                         f"({mat.path}.kind is {mat.kind}); give lambda_par cell data or an LCE material")
    return {"file": path, "grid": grid}


def _parse_mesh_file(raw, base_dir: str) -> tuple:
    """``(file, domain, edge, min_angle)`` of ``mesh: {file: ...}``: the sheet is the file's triangles, its
    domain the polygon of their boundary, its edge their median edge length."""
    from morphsim.io.data import read_cell_data
    from morphsim.geometry.mesh import boundary_loop, mesh_from_triangles

    m = raw["mesh"]
    for k in m:
        if k != "file":
            raise SceneError(f"mesh.{k}: not used with mesh.file (the file's triangles are the sheet's mesh)")
    if "domain" in raw:
        raise SceneError("domain: not used with mesh.file (the sheet is the file's mesh); leave it out")
    path = _resolve(m["file"], "mesh.file", base_dir)
    data = read_cell_data(path, "mesh.file")
    try:
        mesh = mesh_from_triangles(data.V, data.T)
        loop = boundary_loop(mesh)
    except ValueError as exc:
        fail("mesh.file", path, f"{exc}; allowed: one connected sheet of triangles with one boundary curve")
    return path, ("polygon", {"vertices": tuple(map(tuple, loop))}), mesh.edge, DEFAULTS["mesh"]["min_angle"]


def _parse_interfaces(raw, patterns, dom) -> List[InterfaceSpec]:
    interfaces = []
    for i, itf in enumerate(raw.get("interfaces") or []):
        ip = f"interfaces[{i}]"
        as_mapping(itf, ip)
        check_keys(itf, ip, ("between", "family", "through", "towards"), required=("between", "family", "through"))
        b = itf["between"]
        if not isinstance(b, list) or len(b) != 2 or b[0] == b[1]:
            fail(f"{ip}.between", b, "expected two different pattern names [A, B]")
        for j, nm in enumerate(b):
            if str(nm) not in patterns:
                fail(f"{ip}.between[{j}]", nm, f"unknown pattern; defined: {', '.join(patterns)}")
        through = as_point(itf["through"], f"{ip}.through")
        if not dom.contains(np.array([through]))[0]:
            fail(f"{ip}.through", list(through), "must lie inside the domain")
        towards = as_point(itf["towards"], f"{ip}.towards") if itf.get("towards") is not None else None
        interfaces.append(InterfaceSpec((str(b[0]), str(b[1])), as_choice(itf["family"], f"{ip}.family", FAMILIES),
                                        through, towards))
    if len(patterns) > 1 and not interfaces:
        raise SceneError(f"interfaces: missing; {len(patterns)} patterns need at least one interface between them")

    return interfaces


def _parse_regions(raw, patterns, dom) -> Dict[str, Tuple[float, float]]:
    regions = {}
    reg = raw.get("regions") or {}
    as_mapping(reg, "regions")
    for rname, pt in reg.items():
        if str(rname) not in patterns:
            fail(f"regions.{rname}", pt, f"unknown pattern; defined: {', '.join(patterns)}")
        regions[str(rname)] = as_point(pt, f"regions.{rname}")
    for pname, spec in patterns.items():
        seed = regions.setdefault(pname, spec.center)
        if not dom.contains(np.array([seed]))[0]:
            path_ = f"regions.{pname}" if pname in reg else f"patterns.{pname}.center"
            fail(path_, list(seed), "the region seed must lie inside the domain (give regions: "
                  f"{{{pname}: [x, y]}} when the centre is outside)")

    return regions


def _parse_actuation(v) -> Tuple[float, ...]:
    """``actuation``: increasing levels s in (0, 1] (s = 1: the programmed metric), an equilibrium at each."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = [v]
    if not isinstance(v, list) or not v:
        fail("actuation", v, "expected a list of increasing levels in (0, 1], e.g. [0.25, 0.5, 1.0]")
    levels = tuple(as_number(x, f"actuation[{i}]", lo=0, lo_open=True, hi=1.0) for i, x in enumerate(v))
    for i in range(1, len(levels)):
        if levels[i] <= levels[i - 1]:
            fail(f"actuation[{i}]", v[i], f"the levels must increase (after {levels[i - 1]:g})")
    return levels


def parse_scene(raw: Any, path: Optional[str] = None) -> Scene:
    """Validate a parsed YAML mapping and return a :class:`Scene`."""
    as_mapping(raw, "scene")
    check_keys(raw, "scene", _TOP_KEYS, required=("name", "material", "mesh", "patterns"))
    name = raw["name"]
    if not isinstance(name, str) or not name or any(c in name for c in "/\\ \t"):
        fail("name", name, "expected a non-empty name without spaces or slashes")
    base_dir = os.path.dirname(os.path.abspath(path)) if path else os.getcwd()
    material = _parse_material(raw["material"])
    mesh_file, mesh_fit = None, "reference"        # a file's mesh carries its data cell by cell: never flipped
    if isinstance(raw["mesh"], dict) and "file" in raw["mesh"]:
        mesh_file, domain, edge, min_angle = _parse_mesh_file(raw, base_dir)
        dom = make_domain(domain)
    else:
        if "domain" not in raw:
            raise SceneError(f"domain: missing (required unless mesh.file gives the sheet); allowed: {', '.join(DOMAINS)}")
        domain = _parse_domain(raw)
        dom = make_domain(domain)
        edge, min_angle = _parse_mesh(raw, dom.bbox_diag())
        mesh_fit = as_choice(raw["mesh"].get("fit", DEFAULTS["mesh"]["fit"]), "mesh.fit", MESH_FITS)
    patterns = _parse_patterns(raw, material, mesh_file, base_dir)
    if mesh_file is not None and len(patterns) > 1:
        fail("patterns", list(patterns), "a sheet from mesh.file holds one pattern (its cells carry the data); "
              "allowed: one pattern")
    if mesh_file is not None and raw.get("interfaces"):
        raise SceneError("interfaces: not used with mesh.file (the file's mesh has one region)")
    interfaces = _parse_interfaces(raw, patterns, dom)
    regions = _parse_regions(raw, patterns, dom) if mesh_file is None else {n: p.center for n, p in patterns.items()}
    if any(p.kind == "designed" or isinstance(getattr(p.material, "swelling", None), dict) for p in patterns.values()):
        from morphsim.scene.designed import check_scene_designs

        check_scene_designs(patterns, domain, dom)

    model = _section(raw, "model")
    as_choice(model["metric"], "model.metric", METRICS)
    as_choice(model["stretch"], "model.stretch", STRETCHES)
    as_number(model["gauss_points"], "model.gauss_points", lo=1, hi=10, integer=True)

    solver = _section(raw, "solver")
    _check_solver(solver, "solver")
    if solver["coarse"] not in ("auto", "off") and solver["coarse"] <= edge:
        fail("solver.coarse", solver["coarse"], f"the ramp's mesh must be coarser than mesh.edge = {edge:g} "
              "(give a larger edge length, or auto, or off)")

    output = _section(raw, "output")
    as_number(output["every"], "output.every", lo=1, integer=True)
    as_bool(output["record"], "output.record")
    as_bool(output["vtu"], "output.vtu")
    ve = output["vtu_every"]
    if ve is not None and (isinstance(ve, bool) or not isinstance(ve, int) or ve < 1):
        fail("output.vtu_every", ve, "a positive integer")
    if output["dir"] is not None and not isinstance(output["dir"], str):
        fail("output.dir", output["dir"], "expected a folder path")
    if output["dir"] is None:
        output["dir"] = os.path.join("out", name)

    actuation = _parse_actuation(raw.get("actuation", [1.0]))
    constraints = parse_constraints(raw.get("constraints"), domain[0])
    loads = parse_loads(raw.get("loads"))
    contact = parse_contact(raw.get("contact"))
    desc = raw.get("description", "")
    if not isinstance(desc, str):
        fail("description", desc, "expected text")
    import copy

    return Scene(name=name, material=material, domain=domain, edge=edge, min_angle=min_angle,
                 patterns=patterns, interfaces=interfaces, regions=regions, model=model,
                 solver=solver, output=output, description=desc, path=path, raw=copy.deepcopy(raw),
                 actuation=actuation, mesh_file=mesh_file, constraints=constraints, loads=loads,
                 contact=contact, mesh_fit=mesh_fit)


def _set_path(raw: dict, key: str, value) -> None:
    """Set the dotted ``key`` (``"patterns.A.alpha"``, ``"interfaces.0.family"``) of a scene mapping to
    ``value``, creating missing sections; the parser then validates the result."""
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        raise SceneError(f"override {key!r}: expected a dotted key path such as 'material.thickness'")
    node, parts = raw, key.split(".")
    for i, part in enumerate(parts):
        here = ".".join(parts[:i + 1])
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                entries = f"{len(node)} entr{'y' if len(node) == 1 else 'ies'}"
                raise SceneError(f"{here}: {'.'.join(parts[:i]) or 'scene'} is a list of {entries}; "
                                 f"allowed indices 0 to {len(node) - 1}")
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                if node.get(part) is None:
                    if parts[i + 1].isdigit():            # an entry of a list the scene does not have
                        raise SceneError(f"{key}: the scene has no list {here} to index; give the whole list "
                                         f"({here}: [...]) instead")
                    node[part] = {}
                node = node[part]
        else:
            raise SceneError(f"{here}: {'.'.join(parts[:i])} = {node!r} is a value, not a section")


def load_scene(source) -> Scene:
    """Read and validate a scene: a YAML file's path, or an already parsed mapping (the file's content as
    a dict)."""

    if isinstance(source, dict):
        return parse_scene(source)
    path = source
    if not isinstance(path, (str, os.PathLike)):
        raise SceneError(f"scene = {path!r}: expected a scene file's path or a mapping of its content")
    path = os.fspath(path)
    raw = read_yaml(path, "scene file", SceneError)
    return parse_scene(raw, path)






