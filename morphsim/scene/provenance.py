"""Provenance of a run's outputs: the morphsim version and the scene's hash, written into ``summary.json``,
the field data of every VTU and the Rerun recording's properties.

The hash, ``scene_sha256``, is the SHA-256 of the **canonical parsed scene**, not of the file's bytes: the
mapping the scene was parsed from (after any override: ``Scene.with_overrides``, the command line's
``--backend`` / ``--steps``..., a sweep's ``set`` and ``vary``), its ``model``, ``solver`` and ``output``
sections with every default filled in (so leaving a key out and writing its default give one hash), without
``output.dir`` (where a run is written does not change what is simulated), serialised as JSON with sorted
keys and no spaces.  So two runs with one hash simulated the same scene with the same settings; comments,
key order and formatting of the file do not change it; a data file the scene names (``mesh.file``, a data
pattern's ``file``) enters by its path, not its content.  A scene built in code (no mapping) is hashed from
its fields.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from typing import Dict

__all__ = ["canonical_scene", "scene_sha256", "provenance"]


def canonical_scene(scene) -> dict:
    """The mapping that :func:`scene_sha256` hashes (see the module's docstring)."""
    if scene.raw is None:
        fields = dataclasses.asdict(scene)
        fields.pop("path", None)
        fields.pop("raw", None)
        out = fields
    else:
        out = dict(scene.raw, model=dict(scene.model), solver=dict(scene.solver), output=dict(scene.output))
    out["output"] = {k: v for k, v in dict(out.get("output") or {}).items() if k != "dir"}
    return out


def scene_sha256(scene) -> str:
    """SHA-256 (64 hex digits) of the canonical parsed scene (:func:`canonical_scene`)."""
    text = json.dumps(canonical_scene(scene), sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def provenance(scene) -> Dict[str, str]:
    """``{"morphsim_version": ..., "scene_sha256": ...}`` of a run of ``scene`` (a parsed Scene)."""
    import morphsim

    return {"morphsim_version": morphsim.__version__, "scene_sha256": scene_sha256(scene)}
