"""Scales of a model: force and energy units, the stable explicit step (Gershgorin bound over the terms),
the slowest bending frequency, sliver aspect ratios.  Units: the scene's length, mu, density."""
from __future__ import annotations
import math
import numpy as np
from morphsim.sim.model import Model


def _vertex_stiffness(model: Model, L: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Gershgorin row sums of the stiffness per vertex for rest lengths ``L`` and hinge weights ``w``: the
    sum of the terms' ``stiffness_rows`` (``morphsim/terms``)."""
    from morphsim.sim import terms
    return sum(t.stiffness_rows(model, L, w) for t in terms.active(model))


def state_dt(model: Model, x: np.ndarray, s: float) -> float:
    """``2 / omega_max`` of the Gershgorin bound at the current positions: terms whose stiffness depends on
    the state beyond their rest bound (the neo-Hookean membrane under compression) give their
    ``state_stiffness_rows``, the others their rest ``stiffness_rows``; ``inf`` when no term depends on it."""
    from morphsim.sim import terms
    active = terms.active(model)
    if not any(hasattr(t, "state_stiffness_rows") for t in active):
        return math.inf
    L, w = model.rest_lengths(s), model.hinge_weights(s)
    row = sum(t.state_stiffness_rows(model, x, s) if hasattr(t, "state_stiffness_rows")
              else t.stiffness_rows(model, L, w) for t in active)
    return 2.0 / math.sqrt(float(np.max(row / model.mass)))


#: the slides' soft penalty of the dynamic phase: its contact stiffness ``2 k d`` at a penetration of this many
#: thicknesses equals the median vertex stiffness of the sheet (so the explicit step shrinks by at most
#: sqrt(2) while no vertex is deeper); the finish then stiffens it to the stated penetration
SLIDE_SOFT_DEPTH = 0.5


def slide_soft_k(model: Model) -> float:
    """The slides' penalty constant ``k`` in the dynamic phase (:data:`SLIDE_SOFT_DEPTH`)."""
    row = _vertex_stiffness(model, model.rest_lengths(1.0), model.hinge_weights(1.0))
    return float(np.median(row)) / (2.0 * SLIDE_SOFT_DEPTH * model.thickness)


def table_stiffness(model: Model) -> float:
    """The contact stiffness the stable step takes: the table's ``2 k d`` at the penetration where its force is
    the whole load on one vertex (``k d^2 = F``: ``2 sqrt(k F)``); with slides, their ``2 k d`` at
    :data:`SLIDE_SOFT_DEPTH` thicknesses; 0 without contact."""
    c = 0.0
    if model.table_k:
        c = 2.0 * math.sqrt(model.table_k * float(np.abs(model.external_forces()[:, 2]).sum()))
    if model.slide_k:
        c = max(c, 2.0 * max(model.slide_k, model.table_k) * SLIDE_SOFT_DEPTH * model.thickness)
    return c


def stable_dt(model: Model) -> float:
    """Estimated critical time step ``2 / omega_max`` of the undamped explicit scheme (Gershgorin bound),
    the smaller of the values at s = 0 and s = 1."""
    best = math.inf
    for s in (0.0, 1.0):
        row = _vertex_stiffness(model, model.rest_lengths(s), model.hinge_weights(s)) + table_stiffness(model)
        lam = float(np.max(row / model.mass))
        best = min(best, 2.0 / math.sqrt(lam))
    return best


#: with external loads the force scale is at most this multiple of the largest load on a vertex, so that the
#: residual target (1e-8 of it) leaves the load balanced: measured, a plate under its own weight converged
#: on the scale mu h edge alone (2e-4, loads of 8e-13 per vertex) with its clamp reaction 6.5 % short
LOAD_SCALE = 1e3


def scales(model: Model) -> dict:
    """Force and energy scales used by the convergence test: ``force = mu h edge`` (the force a unit strain
    gives an element), or ``LOAD_SCALE`` times the largest external force (or pressure load) on a vertex
    where that is less."""
    edge = float(np.mean(model.rest0))
    area = float(np.sum(model.area_ref))
    f0 = model.mu * model.thickness * edge
    if model.f_ext is not None and np.any(model.f_ext != 0):
        f0 = min(f0, LOAD_SCALE * float(np.max(np.linalg.norm(model.f_ext, axis=1))))
    if model.pressure:
        # the largest pressure load on a vertex, |p| times a third of its triangles' reference area
        va = np.bincount(model.T.reshape(-1), weights=np.repeat(model.area_ref / 3.0, 3), minlength=len(model.X))
        f0 = min(f0, LOAD_SCALE * abs(model.pressure) * float(np.max(va)))
    e0 = model.mu * model.thickness * area
    return {"edge": edge, "area": area, "force": f0, "energy": e0}


def bending_omega(model: Model) -> float:
    """Angular frequency of the slowest bending mode of a free plate of the domain's size (wavelength
    sqrt(area)): ``omega = sqrt(D / (rho h)) k^2`` with ``D / (rho h) = mu h^2 / (3 rho)``."""
    size = float(np.sqrt(np.sum(model.area_ref)))
    c = math.sqrt(model.mu * model.thickness ** 2 / (3 * model.density))   # sqrt(D / (rho h))
    return c * (2 * math.pi / size) ** 2


def bending_period(model: Model) -> float:
    """Period (model time units) of the slowest bending mode, ``2 pi / omega``."""
    return 2 * math.pi / bending_omega(model)


def sliver_aspects(model: Model) -> tuple:
    """``(programmed, flat)``: the largest longest-edge / height ratio of the triangles at s = 1 and s = 0."""
    from morphsim.sim.model import triangle_areas_from_lengths

    def aspect(L):
        return float(np.max(np.max(L, axis=1) ** 2 / (2.0 * np.maximum(triangle_areas_from_lengths(L), 1e-300))))

    return aspect(model.rest_lengths(1.0)), aspect(model.rest_lengths(0.0))
