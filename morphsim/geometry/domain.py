"""Reference domains of the flat sheet: disc, rectangle, ellipse, polygon.

Each domain gives ``level(points)``: a continuous function, positive inside, zero on the boundary and
negative outside (used as an ODE event by the interface tracer), ``contains(points)`` and
``boundary(spacing)``: an anticlockwise closed polyline ``(K, 2)`` (last point not repeated) with
segments no longer than ``spacing``, for the mesher.  Lengths in the scene's unit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from morphsim.base.checks import as_points, check_positive

__all__ = ["Domain", "Disc", "Rectangle", "Ellipse", "Polygon", "inside_polygon"]


class Domain:
    def level(self, points) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def contains(self, points, tol: float = 0.0) -> np.ndarray:
        return self.level(points) >= -tol

    def boundary(self, spacing: float) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def size(self) -> float:
        """A characteristic diameter of the domain."""
        b = self.boundary(self.bbox_diag() / 64)
        return float(np.max(np.ptp(b, axis=0)))

    def bbox_diag(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError


def _n_segments(length, spacing, minimum=8):
    return max(minimum, int(math.ceil(length / check_positive("spacing", spacing))))


@dataclass(frozen=True)
class Disc(Domain):
    radius: float = 1.0
    center: Tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        check_positive("domain.disc.radius", self.radius)

    def level(self, points):
        p = as_points(points) - np.asarray(self.center)
        return self.radius - np.hypot(p[:, 0], p[:, 1])

    def boundary(self, spacing):
        n = _n_segments(2 * math.pi * self.radius, spacing)
        t = 2 * math.pi * np.arange(n) / n
        return np.asarray(self.center) + self.radius * np.stack([np.cos(t), np.sin(t)], -1)

    def bbox_diag(self):
        return 2 * math.sqrt(2) * self.radius


@dataclass(frozen=True)
class Ellipse(Domain):
    a: float = 1.0
    b: float = 0.5
    center: Tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        check_positive("domain.ellipse.a", self.a)
        check_positive("domain.ellipse.b", self.b)

    def level(self, points):
        p = as_points(points) - np.asarray(self.center)
        # scaled so that |grad| ~ 1 near the boundary
        return min(self.a, self.b) * (1.0 - np.sqrt((p[:, 0] / self.a) ** 2 + (p[:, 1] / self.b) ** 2))

    def boundary(self, spacing):
        # equal arc-length sampling of the ellipse
        t = np.linspace(0, 2 * math.pi, 4097)
        xy = np.stack([self.a * np.cos(t), self.b * np.sin(t)], -1)
        s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
        n = _n_segments(s[-1], spacing)
        tt = np.interp(np.arange(n) * s[-1] / n, s, t)
        return np.asarray(self.center) + np.stack([self.a * np.cos(tt), self.b * np.sin(tt)], -1)

    def bbox_diag(self):
        return 2 * math.hypot(self.a, self.b)


@dataclass(frozen=True)
class Rectangle(Domain):
    width: float = 2.0
    height: float = 1.0
    center: Tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        check_positive("domain.rectangle.width", self.width)
        check_positive("domain.rectangle.height", self.height)

    def level(self, points):
        p = as_points(points) - np.asarray(self.center)
        return np.minimum(self.width / 2 - np.abs(p[:, 0]), self.height / 2 - np.abs(p[:, 1]))

    def corners(self):
        w, h = self.width / 2, self.height / 2
        return np.asarray(self.center) + np.array([[-w, -h], [w, -h], [w, h], [-w, h]])

    def boundary(self, spacing):
        return _resample_closed(self.corners(), spacing)

    def bbox_diag(self):
        return math.hypot(self.width, self.height)


@dataclass(frozen=True)
class Polygon(Domain):
    vertices: Tuple[Tuple[float, float], ...]

    def __post_init__(self):
        v = np.asarray(self.vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
            raise ValueError(f"domain.polygon = {self.vertices!r}: expected at least three finite [x, y] vertices")
        area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
        if abs(area) < 1e-14:
            raise ValueError("domain.polygon: the vertices enclose no area")
        if area < 0:
            v = v[::-1]
        object.__setattr__(self, "vertices", tuple(map(tuple, v)))

    def level(self, points):
        p = as_points(points)
        v = np.asarray(self.vertices)
        w = np.roll(v, -1, axis=0)
        # distance to every edge
        e = w - v
        t = np.clip(np.einsum("nkd,kd->nk", p[:, None, :] - v[None], e) / np.sum(e * e, 1), 0, 1)
        closest = v[None] + t[..., None] * e[None]
        dist = np.min(np.linalg.norm(p[:, None, :] - closest, axis=-1), axis=1)
        return np.where(inside_polygon(p, v), dist, -dist)

    def boundary(self, spacing):
        return _resample_closed(np.asarray(self.vertices), spacing)

    def bbox_diag(self):
        v = np.asarray(self.vertices)
        return float(np.linalg.norm(np.ptp(v, axis=0)))


def inside_polygon(P, poly) -> np.ndarray:
    """Even-odd test of points ``P`` (N, 2) in the closed polygon ``poly`` (K, 2), ``(N,)`` bool.

    Points exactly on an edge may fall either way; the work is chunked so that ``N x K`` stays bounded."""
    v, w = poly, np.roll(poly, -1, axis=0)
    out = np.zeros(len(P), dtype=bool)
    chunk = max(1, 4_000_000 // max(1, len(poly)))
    dy = w[:, 1] - v[:, 1]
    for s in range(0, len(P), chunk):
        x, y = P[s:s + chunk, 0:1], P[s:s + chunk, 1:2]
        cond = (v[None, :, 1] > y) != (w[None, :, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = v[None, :, 0] + (y - v[None, :, 1]) * (w[None, :, 0] - v[None, :, 0]) / dy[None]
        out[s:s + chunk] = (np.sum(cond & (x < xint), axis=1) % 2) == 1
    return out


def _resample_closed(corners, spacing):
    out = []
    k = len(corners)
    for i in range(k):
        a, b = corners[i], corners[(i + 1) % k]
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / check_positive("spacing", spacing))))
        for j in range(n):
            out.append(a + (b - a) * j / n)
    return np.asarray(out)
