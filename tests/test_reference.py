"""morphsim/sim/reference.py: analytic forces vs finite differences, invariances, the hinge angle sign."""
import math

import numpy as np
import pytest
import triangle

from morphsim.sim import reference as R
from morphsim.geometry.domain import Disc
from morphsim.sim.model import build_model


def disc_mesh(spacing=0.3, area=0.03):
    b = Disc(1.0).boundary(spacing)
    k = len(b)
    seg = np.stack([np.arange(k), (np.arange(k) + 1) % k], 1)
    tri = triangle.triangulate({"vertices": b, "segments": seg}, f"pq30a{area}")
    return tri["vertices"], tri["triangles"]


def random_model(stretch, seed=0):
    rng = np.random.default_rng(seed)
    X, T = disc_mesh()
    rest0 = np.linalg.norm(X[np.roll(T, -1, 1)] - X[T], axis=-1)
    rest1 = rest0 * rng.uniform(0.8, 1.2, (len(T), 1))        # per-triangle similar, compatible-ish
    return build_model(X, T, rest1, thickness=0.05, stretch=stretch)


def random_config(model, seed=1, amp=0.03):
    rng = np.random.default_rng(seed)
    X = model.X
    z = 0.15 * np.sin(2.0 * X[:, 0]) + 0.1 * X[:, 1] ** 2
    return np.c_[X, z] + amp * rng.standard_normal((len(X), 3))


def test_mesh_size():
    X, T = disc_mesh()
    assert 80 <= len(T) <= 200


def fd_forces(fun, x, h=1e-6):
    fd = np.zeros_like(x)
    for i in range(x.shape[0]):
        for d in range(3):
            xp = x.copy()
            xp[i, d] += h
            xm = x.copy()
            xm[i, d] -= h
            fd[i, d] = -(fun(xp) - fun(xm)) / (2 * h)
    return fd


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
@pytest.mark.parametrize("s", [0.0, 0.5, 1.0])
def test_forces_match_finite_differences(stretch, s):
    model = random_model(stretch)
    x = random_config(model)
    fs = R.stretch_forces(model, x, s)
    fb = R.bend_forces(model, x, s)
    fd_s = fd_forces(lambda y: R.stretch_energy(model, y, s), x)
    fd_b = fd_forces(lambda y: R.bend_energy(model, y, s), x)
    assert np.abs(fb).max() > 1e-3 * np.abs(fs).max()             # bending is really exercised
    assert np.abs(fs - fd_s).max() < 1e-6 * np.abs(fs).max()
    assert np.abs(fb - fd_b).max() < 1e-6 * np.abs(fb).max()
    f = R.forces(model, x, s)
    np.testing.assert_allclose(f, fs + fb, rtol=0, atol=1e-14 * np.abs(f).max())


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_rigid_motion_invariance(stretch):
    model = random_model(stretch)
    x = random_config(model)
    rng = np.random.default_rng(5)
    Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    y = x @ Q.T + np.array([0.3, -1.2, 2.5])
    for s in (0.0, 0.5, 1.0):
        e1 = np.array([R.stretch_energy(model, x, s), R.bend_energy(model, x, s)])
        e2 = np.array([R.stretch_energy(model, y, s), R.bend_energy(model, y, s)])
        assert e1.min() > 0
        np.testing.assert_allclose(e2, e1, rtol=1e-10)
        # the forces rotate with the body and have no net force / torque
        f1, f2 = R.forces(model, x, s), R.forces(model, y, s)
        scale = np.abs(f1).max()
        np.testing.assert_allclose(f2, f1 @ Q.T, atol=1e-10 * scale)
        assert np.abs(f1.sum(0)).max() < 1e-10 * scale * len(x)
        assert np.abs(np.cross(x, f1).sum(0)).max() < 1e-10 * scale * len(x)


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_flat_rest_state_is_zero(stretch):
    model = random_model(stretch)
    x = np.c_[model.X, np.zeros(len(model.X))]
    scale = model.mu * model.thickness * model.area_ref.sum()     # energy of an O(1) strain
    assert R.energy(model, x, 0.0) < 1e-14 * scale                 # round-off only
    assert R.bend_energy(model, x, 0.0) == 0.0
    assert np.abs(R.forces(model, x, 0.0)).max() < 1e-12
    assert R.stretch_energy(model, x, 1.0) > 1e-6       # programmed lengths differ: not at rest at s=1


def fold(phi):
    """Two triangles: (v0, v1, v2) in the z=0 plane with normal +z, wing v3 rotated up by phi."""
    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.4, 0.8, 0.0],
                  [0.3, -0.7 * math.cos(phi), 0.7 * math.sin(phi)]])
    return x, np.array([[0, 1, 2, 3]], dtype=np.int32)


@pytest.mark.parametrize("phi", [0.1, 0.7, 1.5, 2.6, -0.3, -1.2, -2.9])
def test_hinge_angle_of_known_fold(phi):
    x, h = fold(phi)
    # v3 lifted toward +n1 (phi > 0) gives a negative angle: theta = -phi
    assert R.hinge_angle(x, h)[0] == pytest.approx(-phi, abs=1e-14)
    # the same fold read from the other triangle is the same angle
    x2 = x[[1, 0, 3, 2]]
    assert R.hinge_angle(x2, h)[0] == pytest.approx(-phi, abs=1e-14)
    theta, grad = R.hinge_angle_gradient(x, h)
    assert theta[0] == pytest.approx(-phi, abs=1e-14)
    fd = -fd_forces(lambda y: R.hinge_angle(y, h)[0], x, h=1e-7)
    np.testing.assert_allclose(grad[0], fd, atol=1e-7)


def test_hinge_angle_flat_and_sign_of_lifted_wing():
    x, h = fold(0.0)
    assert R.hinge_angle(x, h)[0] == pytest.approx(0.0, abs=1e-15)
    x[3, 2] = -0.2                                         # wing below the n1 = +z side: ridge, theta > 0
    assert R.hinge_angle(x, h)[0] > 0
    x[3, 2] = +0.2
    assert R.hinge_angle(x, h)[0] < 0


@pytest.mark.parametrize("stretch", ["springs", "neo_hookean"])
def test_element_energies_and_split(stretch):
    model = random_model(stretch)
    x = random_config(model)
    s = 0.5
    es, eb = R.element_energies(model, x, s)
    assert es.shape == (model.n_triangles,) and eb.shape == (len(model.hinges),)
    assert np.all(es >= 0) and np.all(eb >= 0)
    assert es.sum() == pytest.approx(R.stretch_energy(model, x, s), rel=1e-12)
    assert eb.sum() == pytest.approx(R.bend_energy(model, x, s), rel=1e-12)
    ebt = R.bend_energy_per_triangle(model, x, s)
    assert ebt.shape == (model.n_triangles,)
    assert ebt.sum() == pytest.approx(eb.sum(), rel=1e-12)
    ht = R.hinge_triangles(model)
    T = model.T
    for e, (t1, t2) in enumerate(ht):
        v0, v1, v2, v3 = model.hinges[e]
        assert set(T[t1]) == {v0, v1, v2} and set(T[t2]) == {v0, v1, v3}


def test_step_and_mix():
    model = random_model("springs")
    x = random_config(model)
    rng = np.random.default_rng(3)
    v = 0.1 * rng.standard_normal(x.shape)
    dt, gamma, s = 1e-3, 2.0, 0.3
    xn, vn, f, st = R.step(model, x, v, None, s, dt, gamma)
    # drift-kick: x first, then the force at the new positions, then v
    np.testing.assert_allclose(xn, x + dt * v, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(f, R.forces(model, xn, s))
    m = model.mass[:, None]
    np.testing.assert_allclose(vn * (1 + gamma * dt), v + dt * f / m, rtol=1e-13, atol=1e-15)
    expect = [0.5 * np.sum(m * vn ** 2), np.sum(f * vn), np.sum(f ** 2), np.sum(vn ** 2),
              np.linalg.norm(f, axis=1).max()]
    np.testing.assert_allclose(st, expect, rtol=1e-13)
    np.testing.assert_allclose(R.mix(vn, f, 0.1, 0.2), 0.9 * vn + 0.2 * f)
