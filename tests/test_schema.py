"""The JSON Schemas of scene, sweep and design files (morphsim/scene/schema.py, morphsim/sweep/schema.py,
morphsim/design/schema.py): the shipped files are the generators' output, every shipped file validates, a
misspelled key fails naming it, and -- the test that keeps schema and parser together -- every key set the
scene parser checks (``check_keys``, recorded while parsing every shipped scene) equals the schema's
properties at that path."""
from __future__ import annotations

import copy
import json
import os
import pathlib
import re
import sys

import jsonschema
import pytest
import yaml

from morphsim.cli import SCHEMAS, main, schema_text
from morphsim.design.schema import design_schema
from morphsim.io.examples import EXAMPLES_DIR, examples
from morphsim.scene.schema import BOTTOM_EXCLUDED, scene_schema
from morphsim.sweep.schema import sweep_schema

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "morphsim" / "io" / "schemas"


def _kind(rel: str) -> str:
    top = rel.split("/")[0] if "/" in rel else ""
    return {"design": "design", "sweeps": "sweep"}.get(top, "scene")


def _files():
    """``(kind, path)`` of every YAML file of scenes/ and of the packaged examples (in a checkout the same
    folder: each file once), data/ excluded."""
    out, seen = [], set()
    for base in (ROOT / "scenes", pathlib.Path(EXAMPLES_DIR)):
        for p in sorted(base.rglob("*.yaml")):
            rel = p.relative_to(base).as_posix()
            if not rel.startswith("data/") and os.path.realpath(p) not in seen:
                seen.add(os.path.realpath(p))
                out.append((_kind(rel), str(p)))
    return out


FILES = _files()
SCHEMA_OF = {"scene": scene_schema, "sweep": sweep_schema, "design": design_schema}


def _validator(kind):
    schema = SCHEMA_OF[kind]()
    jsonschema.Draft7Validator.check_schema(schema)
    return jsonschema.Draft7Validator(schema)


# ----------------------------------------------------------------------------------------------
# shipped, printed
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_the_shipped_schema_is_the_generators_output(kind):
    """``morphsim/io/schemas/<kind>.schema.json`` equals what the generator emits now (else: python
    tools/make_schemas.py) and is a valid draft-07 schema."""
    path = SHIPPED / f"{kind}.schema.json"
    assert path.read_text(encoding="utf-8") == schema_text(kind), f"{path} is stale: run python tools/make_schemas.py"
    jsonschema.Draft7Validator.check_schema(json.loads(path.read_text(encoding="utf-8")))


def test_the_schemas_are_package_data():
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '"morphsim.io" = ["schemas/*.schema.json"]' in text


@pytest.mark.parametrize("kind", sorted(SCHEMAS))
def test_morphsim_schema_prints_the_schema(kind, capsys):
    assert main(["schema", kind]) == 0
    assert json.loads(capsys.readouterr().out) == SCHEMA_OF[kind]()


def test_morphsim_schema_refuses_an_unknown_kind(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["schema", "scenes"])
    assert exc.value.code == 2 and "invalid choice: 'scenes'" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------
# every shipped file validates; a misspelled key fails naming it
# ----------------------------------------------------------------------------------------------
def test_the_shipped_files_are_found():
    kinds = [k for k, _ in FILES]
    assert kinds.count("design") >= 3 and kinds.count("sweep") >= 1 and kinds.count("scene") >= 40
    assert any("/stability/" in p for _, p in FILES)


@pytest.mark.parametrize("kind,path", FILES, ids=[os.path.relpath(p, ROOT) for _, p in FILES])
def test_every_shipped_file_validates(kind, path):
    raw = yaml.safe_load(open(path, encoding="utf-8"))
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in _validator(kind).iter_errors(raw)]
    assert not errors, "\n".join(errors[:5])


def _misspell(kind, path, edit):
    raw = yaml.safe_load(open(ROOT / path, encoding="utf-8"))
    edit(raw)
    return jsonschema.exceptions.best_match(_validator(kind).iter_errors(raw))


def _rename(d, old, new):
    d[new] = d.pop(old)


@pytest.mark.parametrize("kind,path,edit,key,where", [
    ("scene", "scenes/spirals.yaml", lambda r: _rename(r, "material", "materail"), "materail", []),
    ("scene", "scenes/spirals.yaml", lambda r: _rename(r["mesh"], "edge", "edg"), "edg", ["mesh"]),
    ("scene", "scenes/spirals.yaml", lambda r: r["solver"].update(tol_forse=1e-5), "tol_forse", ["solver"]),
    ("scene", "scenes/spirals.yaml", lambda r: r["patterns"]["A"].update(alhpa=1.0), "alhpa", ["patterns", "A"]),
    ("scene", "scenes/spirals.yaml", lambda r: r["interfaces"][0].update(famly="plus"), "famly", ["interfaces", 0]),
    ("scene", "scenes/spirals.yaml", lambda r: r["domain"]["disc"].update(raduis=1.0), "raduis", ["domain", "disc"]),
    ("scene", "scenes/spirals.yaml", lambda r: r.update(output={"vtu_evry": 2}), "vtu_evry", ["output"]),
    ("scene", "scenes/cone_on_table.yaml", lambda r: r["contact"]["table"].update(zz=0.0), "zz",
     ["contact", "table"]),
    ("sweep", "scenes/sweeps/crease_vs_angle.yaml", lambda r: _rename(r, "collect", "colect"), "colect", []),
    ("design", "scenes/design/crease.yaml", lambda r: _rename(r, "spacing", "spaceing"), "spaceing", []),
    ("design", "scenes/design/sphere.yaml", lambda r: r["target"]["sphere"].update(radus=1.0), "radus",
     ["target", "sphere"]),
    ("design", "scenes/designed_sphere.yaml", lambda r: r["patterns"]["A"].update(targt={}), "targt",
     ["patterns", "A"]),
    ("design", "scenes/design/saddle_gel.yaml", lambda r: _rename(r, "refine", "refien"), "refien", []),
    ("design", "scenes/design/sculpted_lce.yaml", lambda r: r["material"].update(lamda_par=0.8), "lamda_par",
     ["material"]),
])
def test_a_misspelled_key_fails_naming_it(kind, path, edit, key, where):
    """The best error (``jsonschema.exceptions.best_match``) names the misspelled key and the mapping it is in."""
    err = _misspell(kind, path, edit)
    assert err is not None, f"{key} was accepted"
    assert f"'{key}' was unexpected" in err.message and list(err.absolute_path) == where, (err.message,
                                                                                           list(err.absolute_path))


def test_the_parser_also_refuses_those_keys():
    """The schema and the parser agree on a misspelled key (the parser's message names its path)."""
    from morphsim.base.errors import SceneError
    from morphsim.scene.parse import parse_scene

    raw = yaml.safe_load(open(ROOT / "scenes/spirals.yaml", encoding="utf-8"))
    raw["patterns"]["A"]["alhpa"] = 1.0
    with pytest.raises(SceneError, match=r"^patterns\.A\.alhpa: unknown key"):
        parse_scene(raw)


def test_every_property_has_a_description():
    """Every key of every schema says what it means (the scene reference page is generated from them)."""
    missing = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in (node.get("properties") or {}).items():
                if not (isinstance(v, dict) and v.get("description")):
                    missing.append(f"{path}.{k}")
            for k, v in node.items():
                if k != "if":                       # a condition's properties are tests, not keys
                    walk(v, f"{path}.{k}" if k != "properties" else path)
        elif isinstance(node, list):
            for v in node:
                walk(v, path)

    for kind, fn in SCHEMA_OF.items():
        walk(fn(), kind)
    assert not missing, missing


def test_a_value_outside_the_enum_fails():
    raw = yaml.safe_load(open(ROOT / "scenes/spirals.yaml", encoding="utf-8"))
    raw["solver"]["backend"] = "cuda_magic"
    err = jsonschema.exceptions.best_match(_validator("scene").iter_errors(raw))
    assert list(err.absolute_path) == ["solver", "backend"] and "cuda_magic" in err.message


# ----------------------------------------------------------------------------------------------
# the parser's key sets against the schema's
# ----------------------------------------------------------------------------------------------
#: scene mappings that reach the parser's key checks no shipped scene reaches: a bilayer's bottom half, a
#: {point} and a {box} clamp, point forces
EXTRA_SCENES = [
    {"name": "bilayer", "material": {"lambda_par": 0.99, "thickness": 0.01},
     "domain": {"rectangle": {"width": 2.0, "height": 0.4}}, "mesh": {"edge": 0.05},
     "patterns": {"A": {"kind": "uniform", "angle": 0.0, "bottom": {"kind": "uniform", "angle": 1.5}}},
     "constraints": [{"clamp": {"point": [-1.0, 0.0]}}, {"clamp": {"box": [[0.9, -0.2], [1.0, 0.2]]}, "fix": "z"}],
     "loads": {"forces": [{"point": [1.0, 0.0], "force": [0.0, 0.0, -1e-6]}]}},
]


def _recorded_key_sets(monkeypatch, widen=None):
    """``[(path, allowed keys)]`` of every ``check_keys`` call while parsing every shipped scene (and the
    scenes of :data:`EXTRA_SCENES`); ``widen(path, allowed)``: the parser's allowed keys as changed by a
    test.  ``mesh``: the parser checks ``file`` apart (``_parse_mesh_file``), so it is added here."""
    import morphsim.scene.values as values
    from morphsim.scene.parse import load_scene, parse_scene

    seen, orig = [], values.check_keys

    def spy(d, path, allowed, required=()):
        allowed = tuple(widen(path, allowed) if widen else allowed)
        seen.append((path, allowed + (("file",) if path == "mesh" else ())))
        return orig(d, path, allowed, required)

    for mod in list(sys.modules.values()):
        if getattr(mod, "check_keys", None) is orig:
            monkeypatch.setattr(mod, "check_keys", spy)
    for kind, path in FILES:
        raw = yaml.safe_load(open(path, encoding="utf-8"))
        if kind == "scene" or (kind == "design" and "patterns" in raw):
            load_scene(path)
    for raw in EXTRA_SCENES:
        parse_scene(copy.deepcopy(raw))
    return seen


def _tokens(path: str):
    """``patterns.A.bottom`` -> ['patterns', 'A', 'bottom']; ``interfaces[0]`` -> ['interfaces', '[]']."""
    out = []
    for part in re.sub(r"\[\d+\]", ".[]", path).split("."):
        out.append(part)
    return [t for t in out if t]


def _objects(node):
    """The object schemas a schema node stands for (itself, or its anyOf branches)."""
    if node.get("type") == "object" or "properties" in node:
        yield node
    for b in node.get("anyOf", []):
        yield from _objects(b)


def _at(schema: dict, path: str) -> dict:
    """The object schema at a parser's key path (``scene`` is the root; a pattern's name or a region's goes
    through ``additionalProperties``; ``[i]`` through ``items``)."""
    toks = _tokens(path)
    node = schema
    for t in toks[1:] if toks[0] == "scene" else toks:
        if t == "[]":
            node = node["items"]
            continue
        nxt = None
        for obj in _objects(node):
            if t in obj.get("properties", {}):
                nxt = obj["properties"][t]
            elif isinstance(obj.get("additionalProperties"), dict):
                nxt = obj["additionalProperties"]
            if nxt is not None:
                break
        if nxt is None:
            return None
        node = nxt
    objs = [o for o in _objects(node) if "properties" in o]
    return objs[0] if objs else None


def _normal(path: str) -> str:
    path = re.sub(r"\[\d+\]", "[]", path)
    return re.sub(r"^patterns\.[^.]+", "patterns.*", path)


def test_the_parsers_key_sets_are_the_schemas(monkeypatch):
    """Every ``(path, allowed keys)`` the parser checks equals the schema's properties at that path; a key
    added to the parser and not to the schema (or the other way round) fails here, naming path and key."""
    schema = scene_schema()
    seen = _recorded_key_sets(monkeypatch)
    problems = set()
    for path, allowed in seen:
        keys = set(allowed) - (set(BOTTOM_EXCLUDED) if path.endswith(".bottom") else set())
        node = _at(schema, path)
        if node is None:
            problems.add(f"{_normal(path)}: the parser checks this mapping's keys ({', '.join(allowed)}), the schema "
                         "(morphsim/scene/schema.py) has no such mapping")
            continue
        props = set(node["properties"])
        for k in sorted(keys - props):
            problems.add(f"{_normal(path)}.{k}: the parser accepts it, the schema (morphsim/scene/schema.py) lacks it")
        for k in sorted(props - keys):
            problems.add(f"{_normal(path)}.{k}: in the schema, the parser refuses it")
    assert not problems, "\n".join(sorted(problems))
    covered = {_normal(p) for p, _ in seen}
    for section in ("scene", "material", "mesh", "model", "solver", "output", "domain.disc", "domain.rectangle",
                    "patterns.*", "patterns.*.material", "patterns.*.grid", "patterns.*.bottom", "interfaces[]",
                    "constraints[]", "constraints[].clamp", "loads", "loads.forces[]", "contact", "contact.table"):
        assert section in covered, f"no shipped or extra scene reaches the parser's check of {section}"


def test_the_key_comparison_fails_on_a_key_the_schema_lacks(monkeypatch):
    """The comparison can fail: with a key added to the parser's allowed pattern keys (and not to the schema)
    the same walk finds it."""
    def wider(path, allowed):
        return tuple(allowed) + (("thickness",) if re.fullmatch(r"patterns\.[^.]+", path) else ())

    seen = _recorded_key_sets(monkeypatch, widen=wider)
    schema = scene_schema()
    lacking = {(_normal(p), k) for p, allowed in seen if not p.endswith(".bottom") and _at(schema, p) is not None
               for k in set(allowed) - set(_at(schema, p)["properties"])}
    assert ("patterns.*", "thickness") in lacking
