"""``morphsim sweep report DIR``: the pictures of a sweep's results and a Markdown page with them.

For each collected numeric figure and each varied parameter: the figure against the parameter, one line
per value of the other varied parameters (the second parameter's values, or their combinations).
``strain_p95`` carries the strain bar (0.003) as a dashed line; where the sweep collected a figure and its
exact reference (``cone_angle_deg`` / ``cone_angle_exact_deg``, ``crease_measured_*`` /
``crease_predicted_*``) the reference is drawn dashed in the same panel.  Runs that did not converge are
hollow markers at their value; failed runs are red crosses along the bottom edge, at their parameter.
Writes ``DIR/report.md`` (the counts, the table, the pictures) and ``DIR/report/*.png``.
"""
from __future__ import annotations

import json
import math
import os
from typing import Dict, List, Optional

__all__ = ["report", "plot_figure", "REFERENCES"]

#: a measured figure -> its reference, drawn dashed in the measured figure's panel when both are collected
REFERENCES = {"cone_angle_deg": "cone_angle_exact_deg", "crease_measured_rms": "crease_predicted_rms",
              "crease_measured_mid": "crease_predicted_mid"}
#: figures drawn with the strain bar
BARRED = ("strain_p95",)


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _xaxis(values: list):
    """``(x of each value, tick labels or None, log scale)``: numbers as they are, else categories."""
    if all(_num(v) for v in values):
        xs = [float(v) for v in values]
        pos = [x for x in xs if x > 0]
        return xs, None, len(pos) == len(xs) and len(set(xs)) > 2 and max(xs) / min(xs) >= 10
    cats = list(dict.fromkeys(str(v) for v in values))
    return [float(cats.index(str(v))) for v in values], cats, False


def plot_figure(rows: List[dict], fig_key: str, param: str, others: List[str], path: str, meta: dict,
                reference: Optional[str] = None):
    """One panel: ``fig_key`` against ``param``, a line per combination of ``others``; None when no run
    has a number for it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.transforms import blended_transform_factory

    from morphsim.io.output import STRAIN_BAR

    if not any(_num(r.get(fig_key)) for r in rows):
        return None
    xs, cats, logx = _xaxis([r.get(param) for r in rows])
    groups: Dict[tuple, List[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(tuple(str(r.get(o)) for o in others), []).append(i)
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    bottom = blended_transform_factory(ax.transData, ax.transAxes)
    failed_drawn = hollow_drawn = False
    for g, (key, idx) in enumerate(groups.items()):
        c = colours[g % len(colours)]
        idx = sorted(idx, key=lambda i: xs[i])
        lab = ", ".join(f"{o}={v}" for o, v in zip(others, key)) or (fig_key if reference else None)
        ok = [i for i in idx if rows[i]["status"] == "ok" and _num(rows[i].get(fig_key))]
        nc = [i for i in idx if rows[i]["status"] == "not_converged" and _num(rows[i].get(fig_key))]
        fl = [i for i in idx if rows[i]["status"] == "failed"]
        line = [i for i in idx if _num(rows[i].get(fig_key)) and rows[i]["status"] != "failed"]
        ax.plot([xs[i] for i in line], [rows[i][fig_key] for i in line], "-", color=c, lw=1.2, label=lab)
        ax.plot([xs[i] for i in ok], [rows[i][fig_key] for i in ok], "o", color=c, ms=4.5)
        if nc:
            ax.plot([xs[i] for i in nc], [rows[i][fig_key] for i in nc], "o", mfc="none", color=c, ms=6,
                    label=None if hollow_drawn else "not converged")
            hollow_drawn = True
        if fl:
            ax.plot([xs[i] for i in fl], [0.03] * len(fl), "x", color="red", ms=8, mew=2, transform=bottom,
                    clip_on=False, label=None if failed_drawn else "failed")
            failed_drawn = True
        if reference:
            ref = [i for i in idx if _num(rows[i].get(reference))]
            ax.plot([xs[i] for i in ref], [rows[i][reference] for i in ref], "--", color=c, lw=1.0,
                    label=f"{reference}" + (f" ({lab})" if lab and lab != fig_key else ""))
    if fig_key in BARRED:
        ax.axhline(STRAIN_BAR, color="0.3", ls=":", lw=1.2, label=f"strain bar {STRAIN_BAR:g}")
    vals = [r[fig_key] for r in rows if _num(r.get(fig_key))]
    if vals and min(vals) > 0 and max(vals) / min(vals) >= 100:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    if cats:
        ax.set_xticks(range(len(cats)))
        ax.set_xticklabels(cats, rotation=20, fontsize=7)
    ax.set_xlabel(param, fontsize=9)
    ax.set_ylabel(fig_key, fontsize=9)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if labels:
        ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{meta.get('name', 'sweep')}: {fig_key} against {param}", fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _md_cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v).replace("|", "\\|").replace("\n", " ")


def report(out: str, log=lambda m: None) -> str:
    """Draw the pictures of the sweep in ``out`` and write ``out/report.md``; returns its path."""
    from morphsim.sweep.table import read_table
    from morphsim.base.errors import SweepError

    meta_path = os.path.join(out, "sweep.json")
    if not os.path.isfile(meta_path):
        raise SweepError(f"report DIR = {out!r}: no sweep.json there; allowed: the --out folder of a sweep")
    with open(meta_path, encoding="utf-8") as fh:
        meta = json.load(fh)
    if not any(os.path.isfile(os.path.join(out, f)) for f in ("results.parquet", "results.csv")):
        raise SweepError(f"report DIR = {out!r}: no results table there yet (results.parquet / results.csv)")
    rows = read_table(out)
    keys, collect = meta["keys"], meta["collect"]
    # one picture per axis: a zip group's keys vary together, so against its first key only
    axes = [ax[0] for ax in meta.get("axes") or [[k] for k in keys]]
    refs = {REFERENCES[k] for k in collect if k in REFERENCES and REFERENCES[k] in collect}
    pics = []
    for fk in collect:
        if fk in refs or not any(_num(r.get(fk)) for r in rows):
            continue
        for p in axes:
            others = [k for k in axes if k != p]
            name = f"{fk}__vs__{p}".replace("/", "_")
            got = plot_figure(rows, fk, p, others, os.path.join(out, "report", name + ".png"), meta,
                              REFERENCES.get(fk) if REFERENCES.get(fk) in collect else None)
            if got:
                pics.append((fk, p, os.path.relpath(got, out)))
    counts = {s: sum(r["status"] == s for r in rows) for s in ("ok", "not_converged", "failed")}
    L = [f"# Sweep {meta['name']}", ""]
    if meta.get("description"):
        L += [meta["description"], ""]
    L += [f"Base scene: `{meta['base']}`" + (f"; sweep file `{meta['file']}`" if meta.get("file") else "")
          + f".  Fixed for every run: " + ", ".join(f"`{k}: {v}`" for k, v in meta.get("fixed", {}).items()) + ".",
          "", f"{len(rows)} of {meta['runs']} runs in the table: " + ", ".join(f"{n} {s}" for s, n in counts.items())
          + ".  Figures: " + "; ".join(f"`{k}`: {d}" for k, d in meta.get("figures", {}).items()) + ".", ""]
    for fk, p, rel in pics:
        L += [f"![{fk} against {p}]({rel})", ""]
    cols = keys + collect + ["status", "error"]
    L += ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        L.append("| " + " | ".join(_md_cell(r.get(c)) for c in cols) + " |")
    md = os.path.join(out, "report.md")
    with open(md, "w", encoding="utf-8") as fh:
        fh.write("\n".join(L) + "\n")
    log(f"wrote {md} and {len(pics)} pictures in {os.path.join(out, 'report')}")
    return md
