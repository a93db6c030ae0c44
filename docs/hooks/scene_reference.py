"""MkDocs hook: the scene reference page (``scene_reference.md``) generated at build time from the JSON Schema
of scene files, :func:`morphsim.scene.schema.scene_schema` -- one section per top-level key, one table row
per key path (type, allowed values, default, required, the schema's description).  Nothing is written into
docs/: the page exists only in the built site.  Imports mkdocs only when mkdocs runs it (``tests/test_docs.py``
renders the page without it).
"""
from __future__ import annotations

import json
from typing import Iterator, List, Tuple

PAGE = "scene_reference.md"

INTRO = """# Scene reference

Every key of a scene file, generated from the JSON Schema that `morphsim.scene.schema.scene_schema()` builds from
the parser's own defaults and allowed names (the same schema an editor reads; see [Scene files](scenes.md) for
the meaning, with examples).  A key path `patterns.<name>.alpha` reads: under `patterns`, any pattern name, its
key `alpha`; `interfaces[]` is an entry of the list; *required* means within the mapping above it.  Units: lengths in the scene's unit (the domain's), angles in
radians, `mu` and `density` the units of stress and mass density.  The parser stays the judge: it checks what a
schema cannot (a pattern's keys against its kind, a point inside the domain, an expression's names).
"""


def _type(node: dict) -> str:
    """A short type text: ``number``, ``string | null``, ``one of a, b``, ``[number, ...] (2)``."""
    if "enum" in node:
        return "one of " + ", ".join(f"`{json.dumps(v)}`" for v in node["enum"])
    t = node.get("type")
    if isinstance(t, list):
        text = " or ".join(t)
    elif t == "array":
        items = node.get("items", {})
        inner = _type(items) if isinstance(items, dict) and items else "any"
        n = (node.get("minItems"), node.get("maxItems"))
        size = f" ({n[0]})" if n[0] is not None and n[0] == n[1] else ""
        text = f"list of {inner}{size}"
    elif t:
        text = t
    elif "anyOf" in node:
        text = " or ".join(_type(o) for o in node["anyOf"])
    else:
        text = "any"
    bounds = [f"> {node['exclusiveMinimum']}" if "exclusiveMinimum" in node else "",
              f">= {node['minimum']}" if "minimum" in node else "",
              f"<= {node['maximum']}" if "maximum" in node else ""]
    bounds = [b for b in bounds if b]
    return text + (f" ({', '.join(bounds)})" if bounds else "")


def _cell(text: str) -> str:
    """Table-cell text: pipes escaped, angle brackets as entities (``out/<name>`` is not an HTML tag)."""
    return str(text).replace("|", "\\|").replace("\n", " ").replace("<", "&lt;").replace(">", "&gt;")


def _rows(node: dict, path: str, required: bool) -> Iterator[Tuple[str, dict, bool]]:
    """(key path, schema node, required) of ``node`` and of every key below it, depth first."""
    yield path, node, required
    req = set(node.get("required", ()))
    for key, sub in node.get("properties", {}).items():
        yield from _rows(sub, f"{path}.{key}", key in req)
    extra = node.get("additionalProperties")
    if isinstance(extra, dict) and extra:
        yield from _rows(extra, f"{path}.<name>", False)
    items = node.get("items")
    if isinstance(items, dict) and (items.get("properties") or items.get("anyOf")):
        yield from _rows(items, f"{path}[]", False)
    for option in node.get("anyOf", ()):             # a mapping form of a key (e.g. a designed swelling)
        req = set(option.get("required", ()))
        for key, sub in option.get("properties", {}).items():
            yield from _rows(sub, f"{path}.{key}", key in req)


def render(schema: dict) -> str:
    """The Markdown page of ``schema`` (a scene schema: an object with ``properties``)."""
    out: List[str] = [INTRO]
    top_required = set(schema.get("required", ()))
    for key, node in schema["properties"].items():
        out.append(f"\n## `{key}`\n")
        desc = node.get("description", "")
        out.append(f"{_cell(desc)}{' (required)' if key in top_required else ''}; type {_cell(_type(node))}\n")
        rows = list(_rows(node, key, key in top_required))
        if len(rows) > 1:                            # the section's own row repeats the text above
            rows = rows[1:]
        out.append("| key | type | default | required | description |")
        out.append("|---|---|---|---|---|")
        for path, sub, req in rows:
            default = f"`{json.dumps(sub['default'])}`" if "default" in sub else ""
            out.append(f"| `{path}` | {_cell(_type(sub))} | {_cell(default)} | {'yes' if req else ''} | "
                       f"{_cell(sub.get('description', ''))} |")
    return "\n".join(out) + "\n"


def on_files(files, config):
    """Add the generated page to the site's files (mkdocs calls this once per build)."""
    from mkdocs.structure.files import File

    from morphsim.scene.schema import scene_schema

    files.append(File.generated(config, PAGE, content=render(scene_schema())))
    return files
