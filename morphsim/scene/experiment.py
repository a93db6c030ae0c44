"""The scene's experiment keys: ``constraints`` (clamped or pinned vertices) and ``loads`` (gravity, point
forces), validated into plain specs.  Which vertices a selection takes is decided on the mesh
(:mod:`morphsim.pipeline.loads`).

``constraints``: a list of ``{clamp: SELECTION, fix: all | z}``; SELECTION is ``boundary`` (the whole outer
boundary of any domain), a side of a rectangle domain (``left``, ``right``, ``bottom``, ``top``), ``{point: [x, y]}`` (the nearest vertex) or ``{box: [[x0, y0],
[x1, y1]]}`` (every vertex inside).  ``fix: all`` (default) holds the three coordinates, ``z`` only the
height (the vertex slides in the plane).  ``loads``: ``{gravity: [gx, gy, gz]}`` (an acceleration; each
vertex carries its lumped mass ``density h area / 3`` per triangle), ``forces: [{point: [x, y], force:
[fx, fy, fz]}]`` (on the nearest vertex), ``pressure: p`` (a uniform pressure on the sheet's side the
reference normal +z points away from: it pushes along +n; :meth:`morphsim.sim.model.Model.pressure_energy`).  ``contact: {table: {z, penetration}}``: a rigid plane the sheet
rests on, a penalty ``k/3 max(0, z - z_i)^3`` per vertex with ``k`` set so that the total load on one
vertex would sink it by ``penetration`` times the domain's size (:mod:`morphsim.pipeline.loads`).
``contact: {slides: {gap, z, start, penetration}}``: two parallel glass slides, the lower one the plane
``z`` (default 0) and the upper one moving down with the actuation from ``z + start`` (default: the domain's
size) at s = 0 to ``z + gap`` at s = 1; the mid-surface stays between them (a sheet of thickness h between
spacers of height G: ``gap: G - h``).  A soft penalty in the dynamic phase, stiffened in the finish until no
vertex is outside the gap by more than ``penetration`` times the size.  Units: the scene's length, ``mu``, ``density``; a force in
``mu`` x length^2, an acceleration in ``mu`` / (``density`` x length).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

from morphsim.base.errors import SceneError
from morphsim.scene.values import as_mapping, as_number, as_point, check_keys, fail

__all__ = ["ConstraintSpec", "LoadSpec", "TableSpec", "SlidesSpec", "CONTACTS", "BOUNDARY", "parse_constraints", "parse_loads", "parse_contact", "SIDES",
           "FIXES", "PENETRATION"]

#: the table's default maximum penetration, a fraction of the domain's size (issue 19's bar: 1e-6)
PENETRATION = 1e-6

#: the named sides of a rectangle domain (and ``boundary``: the whole outer boundary of any domain), and
#: what a constraint holds
SIDES = ("left", "right", "bottom", "top")
BOUNDARY = "boundary"
FIXES = ("all", "z")


@dataclass(frozen=True)
class ConstraintSpec:
    select: Tuple                      # ("side", name) | ("point", (x, y)) | ("box", ((x0, y0), (x1, y1)))
    fix: str = "all"                   # all | z


@dataclass(frozen=True)
class LoadSpec:
    gravity: Optional[Tuple[float, float, float]] = None
    forces: Tuple = ()                 # ((x, y), (fx, fy, fz)), ...
    pressure: Optional[float] = None   # a uniform pressure on the sheet's +normal side (mu units), or None


@dataclass(frozen=True)
class TableSpec:
    z: float = 0.0                     # the plane z = z (normal +z: the sheet stays above it)
    penetration: float = PENETRATION   # the largest penetration under the total load, a fraction of the size


@dataclass(frozen=True)
class SlidesSpec:
    gap: float                         # the upper slide's height above the lower one at s = 1 (mid-surface)
    z: float = 0.0                     # the lower slide, the plane z = z
    start: Optional[float] = None      # the upper slide's height above the lower at s = 0 (None: the size)
    penetration: float = PENETRATION   # the largest penetration of either slide, a fraction of the size


#: the kinds of ``contact``
CONTACTS = ("table", "slides")


def parse_contact(v):
    """``contact: {table: {z: 0.0, penetration: 1e-6}}`` (a rigid plane below the sheet, a
    :class:`TableSpec`), ``contact: {slides: {gap: g, ...}}`` (a :class:`SlidesSpec`), or None."""
    if v is None:
        return None
    as_mapping(v, "contact")
    check_keys(v, "contact", CONTACTS)
    if len(v) != 1:
        fail("contact", v, "one of " + " or ".join(CONTACTS))
    if "slides" in v:
        return _slides(v["slides"])
    t = v["table"] if v["table"] is not None else {}
    as_mapping(t, "contact.table")
    check_keys(t, "contact.table", ("z", "penetration"))
    return TableSpec(z=as_number(t.get("z", 0.0), "contact.table.z"),
                     penetration=as_number(t.get("penetration", PENETRATION), "contact.table.penetration",
                                           lo=0.0, lo_open=True, hi=1e-2))


def _slides(t) -> SlidesSpec:
    as_mapping(t, "contact.slides")
    check_keys(t, "contact.slides", ("gap", "z", "start", "penetration"), required=("gap",))
    gap = as_number(t["gap"], "contact.slides.gap", lo=0.0, lo_open=True)
    start = None
    if t.get("start") is not None:
        start = as_number(t["start"], "contact.slides.start", lo=0.0, lo_open=True)
        if start < gap:
            fail("contact.slides.start", start, f"at least the gap ({gap:g}): the upper slide moves down to it")
    return SlidesSpec(gap=gap, z=as_number(t.get("z", 0.0), "contact.slides.z"), start=start,
                      penetration=as_number(t.get("penetration", PENETRATION), "contact.slides.penetration",
                                            lo=0.0, lo_open=True, hi=1e-2))


def _vector3(v, path):
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        fail(path, v, "expected [x, y, z]")
    return tuple(as_number(c, f"{path}[{i}]") for i, c in enumerate(v))


def _selection(v, path: str, domain_kind: str) -> Tuple:
    if isinstance(v, str):
        if v == BOUNDARY:
            return ("side", v)
        if v not in SIDES:
            fail(path, v, f"boundary, a side of the rectangle ({', '.join(SIDES)}), {{point: [x, y]}} or "
                          "{box: [[x0, y0], [x1, y1]]}")
        if domain_kind != "rectangle":
            raise SceneError(f"{path} = {v!r}: a named side needs domain: rectangle (this domain is {domain_kind}); "
                             "give {point: [x, y]} or {box: [[x0, y0], [x1, y1]]}")
        return ("side", v)
    as_mapping(v, path)
    check_keys(v, path, ("point", "box"))
    if len(v) != 1:
        fail(path, v, "one of point or box")
    if "point" in v:
        return ("point", as_point(v["point"], f"{path}.point"))
    b = v["box"]
    if not isinstance(b, (list, tuple)) or len(b) != 2:
        fail(f"{path}.box", b, "expected [[x0, y0], [x1, y1]]")
    lo, hi = as_point(b[0], f"{path}.box[0]"), as_point(b[1], f"{path}.box[1]")
    if not (lo[0] < hi[0] and lo[1] < hi[1]):
        fail(f"{path}.box", b, "expected x0 < x1 and y0 < y1")
    return ("box", (lo, hi))


def parse_constraints(v, domain_kind: str) -> Tuple[ConstraintSpec, ...]:
    """``constraints`` of a scene (``domain_kind``: the domain's kind, for named sides)."""
    if v is None:
        return ()
    if not isinstance(v, list):
        fail("constraints", v, "expected a list of {clamp: ..., fix: all | z}")
    out = []
    for i, c in enumerate(v):
        path = f"constraints[{i}]"
        as_mapping(c, path)
        check_keys(c, path, ("clamp", "fix"), required=("clamp",))
        fix = c.get("fix", "all")
        if fix not in FIXES:
            fail(f"{path}.fix", fix, f"allowed: {', '.join(FIXES)}")
        out.append(ConstraintSpec(select=_selection(c["clamp"], f"{path}.clamp", domain_kind), fix=fix))
    return tuple(out)


def parse_loads(v) -> Optional[LoadSpec]:
    """``loads`` of a scene, or None."""
    if v is None:
        return None
    as_mapping(v, "loads")
    check_keys(v, "loads", ("gravity", "forces", "pressure"))
    gravity = _vector3(v["gravity"], "loads.gravity") if "gravity" in v else None
    pressure = as_number(v["pressure"], "loads.pressure") if v.get("pressure") is not None else None
    forces = []
    for i, f in enumerate(v.get("forces") or []):
        path = f"loads.forces[{i}]"
        as_mapping(f, path)
        check_keys(f, path, ("point", "force"), required=("point", "force"))
        forces.append((as_point(f["point"], f"{path}.point"), _vector3(f["force"], f"{path}.force")))
    return LoadSpec(gravity=gravity, forces=tuple(forces), pressure=pressure)
