"""Pictures of crease curvature (measured against predicted along each interface) and of the fig. 9 crease."""
from __future__ import annotations
import math
import numpy as np


# ----------------------------------------------------------------------------------------------
# figures
# ----------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_crease(ax, c, title=""):
    l = np.asarray(c["l"], float)
    used = np.asarray(c["used"], bool)
    meas, pred = np.asarray(c["measured"], float), np.asarray(c["predicted"], float)
    lab = ("kappa_g(left) - kappa_g(right), passive side plane (eq. 4.3)" if c["kind"] == "active_passive"
           else "crease_gc (eq. 4.5 / 4.7)")
    ax.plot(c["dense_l"], c["dense_f"], "-", color="tab:blue", lw=1.2, label=lab)
    if np.nanmax(np.abs(np.asarray(c["bulk"], float)[used]), initial=0) > 0.05 * max(c["pred_rms"] or 0, 1e-9):
        ax.plot(l, pred, "o", mfc="none", color="tab:blue", ms=3, label="prediction + bulk GC in strip")
    ax.plot(l[used], meas[used], "s", color="tab:red", ms=3.5, label="simulation (angle deficits)")
    ax.plot(l[~used], meas[~used], "s", color="0.65", ms=2.5, label="simulation, excluded (tips, rim)")
    ax.axhline(0, color="0.7", lw=0.6)
    fin = np.concatenate([meas[used], pred[used]])
    fin = fin[np.isfinite(fin)]
    if len(fin):
        lo, hi = min(fin.min(), 0.0), max(fin.max(), 0.0)
        pad = 0.2 * (hi - lo) + 0.05
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0, l[-1] + 0.5 * c["bin"])
    ax.set_xlabel("reference arc length l along the interface", fontsize=8)
    ax.set_ylabel("dOmega/dl (per reference length)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.set_title(f"{title} interface {c['interface']} ({c['left']} left of {c['right']}): {crease_text(c)}", fontsize=8)
    ax.legend(fontsize=6, loc="best")


def crease_plot(res: dict, path: str, title: str = "", figsize=None):
    """Measured against predicted dOmega/dl along each interface (per reference length), like fig. 9b/9e;
    None when the record has no crease."""
    plt = _plt()
    cr = res.get("crease") or []
    if not cr:
        return None
    fig, axes = plt.subplots(1, len(cr), figsize=figsize or (5.0 * len(cr), 3.3), squeeze=False)
    for ax, c in zip(axes[0], cr):
        _draw_crease(ax, c, title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def fig9_plot(res: dict, asm, x, path: str):
    """Side by side, as fig. 9b-c / 9e: the crease curvature (measured vs crease_gc) and the simulated
    surface (oblique view, coloured by height, shaded; the interface in red)."""
    import matplotlib
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = _plt()
    fig = plt.figure(figsize=(9.0, 3.5))
    _draw_crease(fig.add_axes([0.07, 0.14, 0.42, 0.76]), res["crease"][0], res["scene"])
    ax3 = fig.add_axes([0.5, 0.0, 0.5, 1.0], projection="3d", computed_zorder=False)
    T = asm.model.T
    mid = 0.5 * (x.min(axis=0) + x.max(axis=0))
    xc = x - mid
    z = xc[T][:, :, 2].mean(axis=1)
    col = matplotlib.colormaps["coolwarm"]((z - z.min()) / max(np.ptp(z), 1e-12))
    n = np.cross(xc[T[:, 1]] - xc[T[:, 0]], xc[T[:, 2]] - xc[T[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    light = np.array([-0.4, -0.5, 0.77]) / np.linalg.norm([-0.4, -0.5, 0.77])
    col[:, :3] *= (0.35 + 0.65 * np.abs(n @ light))[:, None]
    ax3.add_collection3d(Poly3DCollection(xc[T], facecolors=col, edgecolors=col, linewidths=0.3))
    for line in asm.interface_curves_3d(x):
        q = line - mid
        ax3.plot(q[:, 0], q[:, 1], q[:, 2], color="red", lw=1.0, zorder=5)
    lo, hi = xc.min(axis=0), xc.max(axis=0)
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], hi[2])
    ax3.set_box_aspect(np.maximum(hi - lo, 1e-3), zoom=1.2)
    ax3.view_init(elev=28, azim=-60)
    ax3.set_axis_off()
    ax3.set_title("simulated surface (colour: height; red: interface)", fontsize=8, y=0.93)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def crease_text(c) -> str:
    """The crease error of one interface as the table shows it."""
    if c.get("l2_rel") is not None:
        return f"{c['l2_rel']:.2f}"
    return f"abs {fmt(c.get('rms_abs'), '{:.3f}')} (pred ~0)"


def fmt(v, f="{:.3g}"):
    """``v`` formatted, or an en dash for None / NaN."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f.format(v)
