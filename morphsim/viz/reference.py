"""Reference-state figures: director fields of the patterns, traced interfaces and nets of interfaces.

Matplotlib is imported inside the functions only (``import morphsim`` never imports it).  They draw on
a given Matplotlib ``Axes``; for files without a display make the figure with
``matplotlib.figure.Figure()`` (Agg canvas) or call ``matplotlib.use("Agg")`` before ``pyplot``.
Lengths in the scene's unit; the axes get an equal aspect ratio.
"""
from __future__ import annotations

from typing import Callable, Dict, Iterable, Optional

import numpy as np

__all__ = ["draw_reference", "draw_interface_net", "director_segments", "PATTERN_COLORS", "FAMILY_COLORS"]

PATTERN_COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:cyan")
FAMILY_COLORS = {"bisector": "tab:blue", "orthogonal": "tab:orange", "plus": "tab:blue", "minus": "tab:orange",
                 "first": "tab:blue", "second": "tab:orange", "continuous": "tab:green"}
INTERFACE_COLOR = "red"


def _grid(domain, density: int):
    """Square grid of points inside ``domain``, ``density`` points across its larger side; and the spacing."""
    from morphsim.base.checks import check_positive

    if isinstance(density, bool) or not isinstance(density, (int, np.integer)) or density < 2:
        raise ValueError(f"density = {density!r}: expected an integer >= 2 (director lines across the domain)")
    b = domain.boundary(float(domain.size) / 128)
    lo, hi = b.min(axis=0), b.max(axis=0)
    h = check_positive("domain size", float(np.max(hi - lo))) / density
    xs = np.arange(lo[0] + h / 2, hi[0], h)
    ys = np.arange(lo[1] + h / 2, hi[1], h)
    p = np.array([(x, y) for y in ys for x in xs])
    return p[domain.level(p) > 0.25 * h], h


def director_segments(pattern, points, length: float) -> np.ndarray:
    """Short director lines centred on ``points``: ``(N, 2, 2)`` segment end points, ``length`` long."""
    n = pattern.director(points)
    return np.stack([points - 0.5 * length * n, points + 0.5 * length * n], axis=1)


def _draw_boundary(ax, domain):
    b = domain.boundary(float(domain.size) / 256)
    b = np.vstack([b, b[:1]])
    ax.plot(b[:, 0], b[:, 1], color="black", lw=1.2)
    lo, hi = b.min(axis=0), b.max(axis=0)
    pad = 0.03 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")


def _curve_points(c):
    return np.asarray(c.points if hasattr(c, "points") else c, dtype=np.float64)


def _draw_curves(ax, curves, **style):
    from matplotlib.collections import LineCollection

    segs = [_curve_points(c) for c in curves]
    segs = [s for s in segs if len(s) >= 2]
    if segs:
        ax.add_collection(LineCollection(segs, **style))


def draw_reference(ax, patterns: Dict[str, object], domain, interfaces: Iterable = (),
                   regions: Optional[Callable] = None, net=None, density: int = 25, colors=None):
    """Draw the reference domain: director lines of each pattern, the interfaces (red) and an optional net.

    patterns : ``{name: pattern}``; a :class:`~morphsim.theory.patterns.Passive` pattern is drawn as grey dots.
    domain : its boundary is drawn in black.
    interfaces : traced :class:`~morphsim.theory.interface.Interface` objects or ``(N, 2)`` polylines (red).
    regions : optional ``f(points) -> array of pattern names``: each pattern's directors are drawn only in
        its region.  Without it all patterns are overlaid.
    net : optional thin background curves: a list of interfaces/polylines (grey), or the
        ``{family: [Interface]}`` dict of :func:`~morphsim.theory.interface.interface_net` (one colour per family).
    density : director lines across the domain's larger side.
    colors : optional ``{name: colour}``.
    """
    from matplotlib.collections import LineCollection

    from morphsim.theory.patterns import Passive

    if not isinstance(patterns, dict) or not patterns:
        raise ValueError(f"patterns = {patterns!r}: expected a non-empty dict name -> pattern")
    pts, h = _grid(domain, density)
    owner = None
    if regions is not None:
        owner = np.asarray(regions(pts)).astype(str)
        if owner.shape != (len(pts),):
            raise ValueError("regions(points): expected one region name per point")
    if net is not None:
        if isinstance(net, dict):
            for fam, curves in net.items():
                _draw_curves(ax, curves, colors=FAMILY_COLORS.get(fam, "0.5"), linewidths=0.6, alpha=0.8)
        else:
            _draw_curves(ax, net, colors="0.55", linewidths=0.6)
    for k, (name, pat) in enumerate(patterns.items()):
        col = (colors or {}).get(name, PATTERN_COLORS[k % len(PATTERN_COLORS)])
        mask = np.ones(len(pts), bool) if owner is None else owner == str(name)
        for c in getattr(pat, "centers", []):
            mask &= np.hypot(*(pts - np.asarray(c)).T) > 0.3 * h
        p = pts[mask]
        if not len(p):
            continue
        if isinstance(pat, Passive):
            ax.plot(p[:, 0], p[:, 1], ".", color="0.6", ms=2)
            continue
        if not np.all(np.isfinite(pat.angle(p))):       # no director (a gel, or metric data): dots
            ax.plot(p[:, 0], p[:, 1], ".", color=col, ms=2, label=str(name))
            continue
        ax.add_collection(LineCollection(director_segments(pat, p, 0.75 * h), colors=col, linewidths=1.0,
                                         alpha=0.9 if owner is not None else 0.6, label=str(name)))
        for c in getattr(pat, "centers", []):
            if domain.level(np.asarray(c)[None])[0] >= 0:
                ax.plot(*c, "o", color=col, ms=4, mec="black", mew=0.5)
    _draw_curves(ax, interfaces, colors=INTERFACE_COLOR, linewidths=2.0)
    _draw_boundary(ax, domain)
    return ax


def draw_interface_net(ax, pattern1, pattern2, material, domain, n: int = 7, families=None, max_length=None,
                       rtol: float = 1e-7):
    """Draw both families of interfaces through an ``n x n`` grid of seeds (like the paper's elliptic /
    hyperbolic net for two circle patterns), one colour per family; returns ``{family: [Interface]}``."""
    from morphsim.theory.interface import interface_net

    net = interface_net(pattern1, pattern2, material, domain, n=n, families=families, max_length=max_length,
                        rtol=rtol)
    for fam, curves in net.items():
        _draw_curves(ax, curves, colors=FAMILY_COLORS.get(fam, "0.5"), linewidths=0.9, label=fam)
    for pat in (pattern1, pattern2):
        for c in getattr(pat, "centers", []):
            if domain.level(np.asarray(c)[None])[0] >= 0:
                ax.plot(*c, "o", color="black", ms=4)
    _draw_boundary(ax, domain)
    return net
