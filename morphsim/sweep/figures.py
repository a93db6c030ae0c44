"""The figures a sweep can collect per run (``collect:`` in a sweep file): their names, what they mean, and
how each is read from a run's ``summary.json`` or, for the checks against the theory, from the final state
through :func:`morphsim.validation.check_scenes.analyse` (the validation table's own definitions, no re-derivation).

Units: lengths in the scene's unit, angles in degrees, concentrated Gaussian curvature per unit reference
length (rad / length), times in seconds, energies in units of mu h length^2.  A figure that does not apply
to a run's scene (a cone angle of a two-pattern scene) is None (an empty cell).
"""
from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Optional

__all__ = ["FIGURES", "SUMMARY_PREFIX", "needs_analysis", "summary_figures", "analysis_figures", "lookup"]

#: ``collect: [summary.<dotted path>]`` reads that path of ``summary.json`` (e.g. summary.phases.newton.iterations)
SUMMARY_PREFIX = "summary."


def lookup(d: Any, path: str):
    """The value at the dotted ``path`` of nested mappings / lists (a list entry by its index), or None."""
    for part in path.split("."):
        if isinstance(d, dict) and part in d:
            d = d[part]
        elif isinstance(d, list) and part.isdigit() and int(part) < len(d):
            d = d[int(part)]
        else:
            return None
    return d


def _s(path: str) -> Callable[[dict], Any]:
    return lambda s: lookup(s, path)


#: figures read from summary.json: name -> (description, reader)
_SUMMARY: Dict[str, tuple] = {
    "converged": ("the run reached an equilibrium (the solver's tolerance)", _s("converged")),
    "strain_ok": ("the final strain p95 outside the blunted zones is within the bar (0.003)", _s("strain_ok")),
    "reason": ("the solver's stop reason (converged, max_steps, blowup, ...)", _s("reason")),
    "steps": ("dynamic-relaxation steps", _s("steps")),
    "newton_iterations": ("Newton iterations of the finish (on the scene's mesh)",
                          lambda s: (lookup(s, "phases.newton.iterations") or 0) if s.get("phases") is not None else None),
    "wall_s": ("the run inside its process: meshing, set-up, solve, outputs (s)", _s("wall_s")),
    "solve_s": ("the solver loop (s)", _s("solve_s")),
    "setup_s": ("kernel set-up (s)", _s("setup_s")),
    "triangles": ("triangles of the scene's mesh", _s("triangles")),
    "strain_rms": ("strain rms outside the blunted zones", _s("strain.outside.rms")),
    "strain_p95": ("strain 95th percentile outside the blunted zones (the bar: 0.003)", _s("strain.outside.p95")),
    "strain_max": ("strain maximum outside the blunted zones", _s("strain.outside.max")),
    "residual": ("final max vertex force / (mu h edge)", _s("residual")),
    "stretch_energy": ("stretching energy (mu h length^2)", _s("stretch_energy")),
    "bend_energy": ("bending energy (mu h length^2)", _s("bend_energy")),
    "energy": ("stretching plus bending energy (mu h length^2)",
               lambda s: None if s.get("stretch_energy") is None or s.get("bend_energy") is None
               else s["stretch_energy"] + s["bend_energy"]),
}


def _rms_used(c: dict, key: str) -> Optional[float]:
    """Length-weighted rms over the used bins of a crease record's per-bin ``key`` (equal bins: plain rms)."""
    vals = [v for v, u in zip(c[key], c["used"]) if u and v is not None and math.isfinite(v)]
    return math.sqrt(sum(v * v for v in vals) / len(vals)) if vals else None


def _mid(c: dict, key: str) -> Optional[float]:
    """The per-bin ``key`` of the used bin nearest the middle of the interface (reference arc length)."""
    l, used = list(c["l"]), list(c["used"])
    if not any(used):
        return None
    half = 0.5 * (l[-1] + 0.5 * c["bin"])
    i = min((i for i in range(len(l)) if used[i]), key=lambda i: abs(l[i] - half))
    v = c[key][i]
    return float(v) if v is not None and math.isfinite(v) else None


def _crease(fn):
    def get(rec):
        cr = rec.get("crease") or []
        return fn(cr) if cr else None
    return get


def _worst_l2(cr):
    vals = [c["l2_rel"] for c in cr if c.get("l2_rel") is not None]
    return max(vals) if vals else None


def _cone(key):
    return lambda rec: (rec.get("cone") or {}).get(key)


def _branch(rec):
    b = rec.get("branches") or []
    return ", ".join(f"{x['pattern']}:{x['side']}/{x['local']}" for x in b) or None


def _exact(rec):
    from morphsim.validation.check_scenes import exact_rms

    return exact_rms(rec)


#: figures from the final state against the theory: name -> (description, reader of the analyse() record)
_ANALYSIS: Dict[str, tuple] = {
    "cone_angle_deg": ("fitted cone half-angle (single log-spiral / circle scenes; degrees)", _cone("half_angle_deg")),
    "cone_angle_exact_deg": ("exact cone half-angle, morphsim.cone (degrees)", _cone("exact_deg")),
    "cone_angle_error_deg": ("fitted minus exact cone half-angle (degrees)", _cone("half_angle_error_deg")),
    "exact_shape_rms": ("RMS distance to the exact shape (cone, twisted cone or two-cone isometry; length)", _exact),
    "crease_error": ("crease curvature relative L2 error against crease_gc (validation.crease_profile; the "
                     "worst interface)", _crease(_worst_l2)),
    "crease_rms_abs": ("crease curvature rms of measured - predicted, first interface (rad / length)",
                       _crease(lambda cr: cr[0]["rms_abs"])),
    "crease_measured_rms": ("rms of the measured crease curvature over the used bins, first interface "
                            "(rad / length)", _crease(lambda cr: _rms_used(cr[0], "measured"))),
    "crease_predicted_rms": ("rms of the predicted (crease_gc + bulk) crease curvature over the used bins, first "
                             "interface (rad / length)", _crease(lambda cr: cr[0]["pred_rms"])),
    "crease_measured_mid": ("measured crease curvature in the used bin nearest the middle of the first interface "
                            "(rad / length)", _crease(lambda cr: _mid(cr[0], "measured"))),
    "crease_predicted_mid": ("predicted crease curvature in the same bin (rad / length)",
                             _crease(lambda cr: _mid(cr[0], "predicted"))),
    "branch": ("per pattern centre: up/down against the rim plane, peak/pit/flat against its ring", _branch),
}

#: every figure name -> its description (the one list the sweep file's collect is checked against)
FIGURES: Dict[str, str] = {k: v[0] for k, v in list(_SUMMARY.items()) + list(_ANALYSIS.items())}


def needs_analysis(collect: List[str]) -> bool:
    """Whether any collected figure needs the final state (and so the assembled scene)."""
    return any(name in _ANALYSIS for name in collect)


def needs_crease(collect: List[str]) -> bool:
    return any(name.startswith("crease") for name in collect)


def summary_figures(collect: List[str], summary: Optional[dict]) -> Dict[str, Any]:
    """The collected figures read from ``summary`` (None: every one None); analysis figures are left out."""
    out = {}
    for name in collect:
        if name in _ANALYSIS:
            continue
        if summary is None:
            out[name] = None
        elif name in _SUMMARY:
            out[name] = _SUMMARY[name][1](summary)
        else:
            out[name] = lookup(summary, name[len(SUMMARY_PREFIX):])
    return out


def analysis_figures(collect: List[str], record: Optional[dict]) -> Dict[str, Any]:
    """The collected analysis figures from a :func:`morphsim.validation.check_scenes.analyse` record (JSON-ready:
    :func:`morphsim.validation.check_scenes.record_json` applied by the caller)."""
    return {name: (_ANALYSIS[name][1](record) if record is not None else None) for name in collect if name in _ANALYSIS}
