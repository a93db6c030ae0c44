"""Calibration of the hinge weight (``HINGE_C`` in morphsim/sim/model.py) against the plate energy.

A flat rectangle 1 x 0.5 is wrapped isometrically onto a cylinder of radius R; with ``rest1 = rest0``
the sheet at s = 1 is the reference, so the bending energy should be the plate energy
``mu h^3 kappa^2 / 6`` per unit area (D = mu h^3 / 3, incompressible) and the stretching energy ~0.

Measured with ``HINGE_C = 1/3`` (all hinges, nothing excluded): E_b / plate = 2.3006 (curving x,
cylinder axis along y, R = 0.5 and 1) and 2.2813 (curving y, R = 0.25 and 0.5) on the Delaunay mesh
below (4530 triangles); 1.96-1.99 on an equilateral mesh (theory: exactly 2 for equilateral
triangles, the missing ~1.5 % are the boundary triangles with fewer hinges).  On equilateral
triangles of height ``h_t`` a hinge whose edge normal makes the angle phi with the curving direction
has ``theta = kappa h_t (cos^2 phi - sin^2 phi / 3)``, whose square averages to ``kappa^2 h_t^2 / 3``
over the three edge directions, so ``sum_e theta_e^2 |e|^2 / (A1 + A2) = kappa^2 * area``: the
continuum-matched constant is 1/6 there and 1/3 / 2.29 = 0.1455 on isotropic Delaunay meshes (mesh
irregularity raises the sum by ~15 %).
"""
import math

import numpy as np
import pytest
import triangle

from morphsim.sim import reference as R
from morphsim.sim.model import HINGE_C, build_model

H = 0.01


def rectangle_mesh(a=1.0, b=0.5, ell=0.02):
    """Quality Delaunay mesh (min angle 30, max area of the equilateral triangle of edge ell)."""
    nx, ny = int(round(a / ell)), int(round(b / ell))
    xs, ys = np.linspace(-a / 2, a / 2, nx + 1), np.linspace(-b / 2, b / 2, ny + 1)
    bd = np.concatenate([np.c_[xs[:-1], np.full(nx, -b / 2)], np.c_[np.full(ny, a / 2), ys[:-1]],
                         np.c_[xs[::-1][:-1], np.full(nx, b / 2)], np.c_[np.full(ny, -a / 2), ys[::-1][:-1]]])
    k = len(bd)
    seg = np.stack([np.arange(k), (np.arange(k) + 1) % k], 1)
    tri = triangle.triangulate({"vertices": bd, "segments": seg}, f"pq30a{math.sqrt(3) / 4 * ell ** 2:.10f}")
    return tri["vertices"], tri["triangles"]


def equilateral_mesh(a=1.0, b=0.5, ell=0.02):
    hh = ell * math.sqrt(3) / 2
    nx, ny = int(round(a / ell)), int(round(b / hh))
    j, i = np.meshgrid(np.arange(ny + 1), np.arange(nx + 1), indexing="ij")
    X = np.stack([(i + 0.5 * (j % 2)) * ell, j * hh], -1).reshape(-1, 2)
    X = X - X.mean(0)
    T = triangle.triangulate({"vertices": X}, "")["triangles"]
    e1, e2 = X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]
    T = T[0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) > 1e-3 * ell ** 2]     # drop hull slivers
    return X, T


def wrap(X, radius, axis):
    """Isometric map onto a cylinder curving the reference coordinate ``axis`` (0: x, 1: y)."""
    u, w = X[:, axis], X[:, 1 - axis]
    x = np.zeros((len(X), 3))
    x[:, axis] = radius * np.sin(u / radius)
    x[:, 1 - axis] = w
    x[:, 2] = radius * (1.0 - np.cos(u / radius))
    return x


def cylinder_ratio(X, T, radius, axis, stretch="springs"):
    rest0 = np.linalg.norm(X[np.roll(T, -1, 1)] - X[T], axis=-1)
    model = build_model(X, T, rest0.copy(), thickness=H, stretch=stretch)
    x = wrap(X, radius, axis)
    eb = R.bend_energy(model, x, 1.0)
    es = R.stretch_energy(model, x, 1.0)
    plate = model.mu * H ** 3 / radius ** 2 / 6.0 * model.area_ref.sum()
    return eb / plate, es / eb


@pytest.fixture(scope="module")
def delaunay():
    X, T = rectangle_mesh()
    assert 4000 < len(T) < 5000
    return X, T


@pytest.mark.parametrize("axis,radius", [(0, 0.5), (0, 1.0), (1, 0.25), (1, 0.5)])
def test_cylinder_bending_matches_plate_energy(delaunay, axis, radius):
    X, T = delaunay
    ratio, _ = cylinder_ratio(X, T, radius, axis)
    measured_c = HINGE_C / ratio
    assert abs(ratio - 1.0) < 0.05, (
        f"bend / plate energy = {ratio:.4f} with HINGE_C = {HINGE_C:.4f}; "
        f"the calibrated constant is {measured_c:.4f}")


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
@pytest.mark.parametrize("axis,radius", [(0, 0.5), (1, 0.25)])
def test_cylinder_is_not_stretched(delaunay, axis, radius, stretch):
    X, T = delaunay
    _, stretch_over_bend = cylinder_ratio(X, T, radius, axis, stretch)
    # only the chord-vs-arc strain (kappa ell)^2 / 24 remains
    assert 0 <= stretch_over_bend < 1e-3


@pytest.mark.parametrize("axis,radius", [(0, 0.5), (1, 0.25)])
def test_equilateral_mesh_hinge_sum(axis, radius):
    """On equilateral triangles sum theta^2 |e|^2 / (A1 + A2) = kappa^2 area (less the boundary
    triangles' missing hinges), i.e. E_b / plate = 6 HINGE_C, whatever HINGE_C is."""
    X, T = equilateral_mesh()
    ratio, _ = cylinder_ratio(X, T, radius, axis)
    assert 0.97 < ratio / (6.0 * HINGE_C) < 1.0


@pytest.mark.parametrize("domain", ["disc", "ellipse", "rectangle"])
def test_hinge_calibration_holds_on_meshes_it_was_not_fitted_on(domain):
    """HINGE_C was fitted on the rectangle mesh above; on the scene mesher's meshes of other domains the
    bending energy of the wrapped cylinder is within 5 % of the plate energy at edge 0.02 and closer at
    edge 0.01.  Measured (radii 0.5 along x, 1.0 along y): disc 1.004 / 0.994 at edge 0.02, 1.005 / 1.003
    at 0.01; ellipse 1.004 / 0.972, 1.002 / 0.985; rectangle 0.958 / 0.970, 0.986 / 0.975.  What is
    missing are the boundary triangles' hinges (a fraction ~ perimeter x edge / area): at edge 0.04 the
    rectangle is 9 % low (0.913)."""
    from morphsim.geometry.domain import Disc, Ellipse, Rectangle
    from morphsim.geometry.mesh import conforming_mesh

    dom = {"disc": Disc(0.5), "ellipse": Ellipse(0.6, 0.3), "rectangle": Rectangle(1.0, 0.5)}[domain]
    errors = {}
    for edge in (0.02, 0.01):
        m = conforming_mesh(dom, edge)
        ratios = [cylinder_ratio(m.V, m.T, radius, axis)[0] for radius, axis in ((0.5, 0), (1.0, 1))]
        errors[edge] = max(abs(r - 1.0) for r in ratios)
        assert errors[edge] < 0.05, (domain, edge, ratios)
    assert errors[0.01] < errors[0.02] or errors[0.01] < 0.01, errors
