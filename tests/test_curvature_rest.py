"""Programmed curvature (``patterns.<P>.curvature``, morphsim/sim/rest_angles.py): the hinges' rest angles
from a second fundamental form ``bbar``, the hinge term with rest angles (NumPy, Warp, Taichi, the compiled
Hessian), and sheets that take the programmed shape.

* The rest angles of a flat mesh for ``abar = I``, ``bbar = kappa e1 e1`` against the dihedral angles of the
  same mesh wrapped isometrically onto the exact cylinder of radius ``1 / kappa``: the difference is of third
  order in ``kappa edge`` (halving the edge divides it by about 8).
* The hinge energy with rest angles: gradient and Hessian against central differences; the Warp and Taichi
  kernels and the compiled Hessian against the NumPy term.
* A strip with ``abar = I``, ``bbar = kappa e1 e1`` curls into a cylinder of radius ``1 / kappa`` (fit) within
  1 % (issue 19's target; measured 0.03 %) with strain p95 <= 0.003.
* The gel cap's metric (stereographic, the sphere of radius 1) with ``curvature: K`` (``bbar = K abar``, the
  sphere's own second fundamental form: a compatible pair) becomes the sphere within 0.5 % RMS (measured
  1e-5) with no ``buckle:`` given, the side chosen by the sign of K.
"""
import numpy as np
import pytest
import yaml

from morphsim.base.errors import SceneError
from morphsim.pipeline.run import run_scene
from morphsim.scene.parse import parse_scene
from morphsim.sim.model import build_model
from morphsim.sim.rest_angles import rest_angles
from morphsim.sim.terms import assembly, hinge
from test_reference import random_config, random_model
from test_terms import REL, _central_differences


def _strip_mesh(edge, L=1.0, W=0.3):
    """A structured right-triangle mesh of [0, L] x [0, W], anticlockwise, with alternating diagonals."""
    nx, ny = int(round(L / edge)), max(2, int(round(W / edge)))
    xs, ys = np.linspace(0, L, nx + 1), np.linspace(0, W, ny + 1)
    X = np.stack(np.meshgrid(xs, ys, indexing="ij"), -1).reshape(-1, 2)
    idx = lambda i, j: i * (ny + 1) + j                                   # noqa: E731
    T = []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            T += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    return X, np.array(T, dtype=np.int32)


def _cylinder_error(edge, kappa=2.0):
    X, T = _strip_mesh(edge)
    e = X[np.roll(T, -1, axis=1)] - X[T]
    model = build_model(X, T, np.linalg.norm(e, axis=-1), thickness=0.01)
    bbar = np.zeros((len(T), 2, 2))
    bbar[:, 0, 0] = kappa
    tb = rest_angles(model.X, model.T, model.hinges, model.hinge_tris, model.rest1, bbar)
    # the isometric wrap onto the cylinder of radius 1/kappa about the line x = 0, z = 1/kappa (bending to +z)
    x = np.stack([np.sin(kappa * X[:, 0]) / kappa, X[:, 1], (1 - np.cos(kappa * X[:, 0])) / kappa], -1)
    exact = hinge.angle(x, model.hinges)
    return np.max(np.abs(tb - exact)), np.max(np.abs(exact))


def test_rest_angles_are_the_dihedral_angles_of_the_mesh_on_the_exact_cylinder():
    err1, size1 = _cylinder_error(0.05)
    err2, _ = _cylinder_error(0.025)
    # the angles themselves are O(kappa edge) = 0.1; the difference O((kappa edge)^3): measured 8.3e-5 at edge
    # 0.05, 1.04e-5 at 0.025, 1.30e-6 at 0.0125 (ratios 8.0)
    assert size1 > 0.05
    assert err1 < 2e-3 * size1
    assert err1 / err2 > 6.0                      # third order: 8 for a halved edge


def _curved_model(stretch="springs"):
    model = random_model(stretch)
    rng = np.random.default_rng(3)
    model.hinge_theta1 = 0.3 * rng.standard_normal(len(model.hinges))
    return model


@pytest.mark.parametrize("s", [0.0, 0.6, 1.0])
def test_hinge_with_rest_angles_gradient_and_hessian_match_differences(s):
    model = _curved_model()
    x = random_config(model)
    el = hinge.elements(model)
    g = hinge.gradient(model, x, s)
    for i, a, j, fd in _central_differences(lambda y: hinge.energy(model, y, s), x, el):
        assert abs(fd - g[i, a, j]) <= REL * np.abs(g[i]).max()
    H = hinge.hessian(model, x, s)
    for i, a, j, fd in _central_differences(lambda y: hinge.gradient(model, y, s), x, el):
        np.testing.assert_allclose(fd.reshape(-1), H[i][:, 3 * a + j], rtol=0, atol=REL * np.abs(H[i]).max())
    # the rest angles enter (from s > 0): the same model without them has another energy
    flat = random_model("springs")
    differs = abs(np.sum(hinge.energy(flat, x, s)) - np.sum(hinge.energy(model, x, s))) > 1e-3 * np.sum(hinge.energy(flat, x, s))
    assert differs == (s > 0)


def test_compiled_hessian_and_kernels_agree_with_the_numpy_term():
    from kernels.taichi_backend import TaichiBackend
    from kernels.warp_backend import WarpBackend

    model = _curved_model()
    x = random_config(model)
    s = 0.7
    pattern = assembly.HessianPattern(model)
    h_np = pattern.data(x, s, False, False)
    h_cp = pattern.data(x, s, False, True)
    # measured 4.5e-16 relative: the same formulas in float64
    assert np.max(np.abs(h_cp - h_np)) <= 1e-12 * np.max(np.abs(h_np))
    f_ref = -assembly.gradient(model, x, s)
    e_ref = float(np.sum(hinge.energy(model, x, s)))
    for cls in (WarpBackend, TaichiBackend):
        be = cls(model, device="cpu", precision="f64")
        be.set_state(x, np.zeros_like(x))
        f = be.forces(s)
        # measured 1.6e-16 (forces) and 7.3e-16 (energy) relative; float64 round-off
        assert np.linalg.norm(f - f_ref) <= 1e-12 * np.linalg.norm(f_ref), cls.__name__
        assert abs(be.energies(s)[1] - e_ref) <= 1e-12 * e_ref, cls.__name__


def _fit_circle_xz(x):
    A = np.c_[x[:, 0], x[:, 2], np.ones(len(x))]
    c = np.linalg.lstsq(A, -(x[:, 0] ** 2 + x[:, 2] ** 2), rcond=None)[0]
    xc, zc = -c[0] / 2, -c[1] / 2
    return np.sqrt(xc ** 2 + zc ** 2 - c[2]), zc


def _fit_sphere(x):
    c = np.linalg.lstsq(np.c_[2 * x, np.ones(len(x))], np.sum(x * x, axis=1), rcond=None)[0]
    ctr = c[:3]
    R = np.sqrt(c[3] + ctr @ ctr)
    return R, ctr, np.sqrt(np.mean((np.linalg.norm(x - ctr, axis=1) - R) ** 2))


def test_a_strip_with_programmed_curvature_curls_into_the_cylinder(tmp_path):
    kappa = 1.0
    raw = {"name": "curl", "material": {"lambda_par": 1.0, "lambda_perp": 1.0, "thickness": 0.01},
           "domain": {"rectangle": {"width": 2.0, "height": 0.4}}, "mesh": {"edge": 0.04},
           "patterns": {"A": {"kind": "uniform", "angle": 0.0, "curvature": [kappa, 0.0, 0.0]}},
           "output": {"every": 500, "record": False}}
    res = run_scene(parse_scene(raw), out_dir=str(tmp_path))
    s = res.summary
    assert s["converged"] and s["strain"]["outside"]["p95"] <= 3e-3
    R, zc = _fit_circle_xz(res.x)
    assert abs(R * kappa - 1.0) <= 0.01                         # measured 2.7e-4
    # final.vtu's curvature fields: mean -kappa / 2 (towards +z), Gaussian 0
    import meshio

    cells = meshio.read(str(tmp_path / "final.vtu")).cell_data
    H, K = cells["mean_curvature"][0], cells["gaussian_curvature"][0]
    assert np.nanmedian(H) == pytest.approx(-kappa / 2, rel=0.01)
    assert np.nanmedian(np.abs(K)) < 3e-2 * kappa ** 2          # measured 1.24e-2: the relaxed mesh's deficits
    assert zc > 0                                                # positive curvature bends towards +z
    assert np.ptp(res.x[:, 1]) == pytest.approx(0.4, rel=0.01)  # the axis along y: no twist, no stretch


@pytest.mark.parametrize("K", [1.0, -1.0])
def test_the_gel_cap_with_its_own_curvature_is_the_sphere_on_the_side_the_sign_says(K, tmp_path):
    raw = yaml.safe_load(open("scenes/gel_cap.yaml"))
    raw["mesh"] = {"edge": 0.04}
    raw["patterns"] = {"cap": {"center": [0.0, 0.0], "curvature": K}}       # no buckle: given
    raw["output"] = {"every": 500, "record": False}
    scene = parse_scene(raw)
    assert scene.patterns["cap"].buckle == "auto"
    res = run_scene(scene, out_dir=str(tmp_path))
    assert res.summary["converged"] and res.summary["strain"]["outside"]["p95"] <= 3e-3
    R, ctr, rms = _fit_sphere(res.x)
    # the metric c / (1 + r^2 / (4 R0^2)) with c = R0 = 1 is the sphere of radius c R0 = 1
    assert abs(R - 1.0) <= 0.005 and rms <= 0.005 * R                        # measured 4.5e-5 and 9.4e-6
    assert np.sign(ctr[2]) == np.sign(K)                                     # K > 0: a bowl, its centre above


@pytest.mark.parametrize("value,match", [
    ("round", r"patterns.A.curvature = 'round': unknown name 'round'; allowed: x, y, r"),
    (True, r"patterns.A.curvature = True: a number K"),
    ([1.0, 2.0], r"patterns.A.curvature = \[1.0, 2.0\]: a number K"),
    ([[1.0, 0.5], [0.0, 1.0]], r"patterns.A.curvature = .*symmetric"),
    ([1.0, "q", 0.0], r"patterns.A.curvature\[1\] = 'q': unknown name 'q'"),
])
def test_bad_curvature_names_the_key(value, match):
    raw = yaml.safe_load(open("scenes/cone.yaml"))
    raw["patterns"]["A"]["curvature"] = value
    with pytest.raises(SceneError, match=match):
        parse_scene(raw)


def test_triangle_curvatures_on_the_exact_cylinder_and_sphere():
    """Mean curvature from the hinge angles (Steiner) and Gaussian from the angle deficits, per triangle:
    measured at edge 0.05 on the unit strip, cylinder R = 0.5: H -1.00042 (exact -1), |K| <= 3e-13; sphere
    R = 1.5 (azimuthal equidistant wrap): H -0.666667 (exact -2/3), K 0.444486 (exact 4/9)."""
    from morphsim.sim.measures import triangle_curvatures

    X, T = _strip_mesh(0.05)
    e = X[np.roll(T, -1, axis=1)] - X[T]
    m = build_model(X, T, np.linalg.norm(e, axis=-1), thickness=0.01)
    k = 2.0
    x = np.stack([np.sin(k * X[:, 0]) / k, X[:, 1], (1 - np.cos(k * X[:, 0])) / k], -1)
    H, K = triangle_curvatures(x, m.T, m.hinges, m.hinge_tris)
    assert np.nanmedian(H) == pytest.approx(-k / 2, rel=2e-3)
    assert np.nanmax(np.abs(K)) < 1e-10
    Xc = X - X.mean(axis=0)
    R = 1.5
    r, phi = np.hypot(*Xc.T), np.arctan2(Xc[:, 1], Xc[:, 0])
    xs = np.stack([R * np.sin(r / R) * np.cos(phi), R * np.sin(r / R) * np.sin(phi), R * (1 - np.cos(r / R))], -1)
    H, K = triangle_curvatures(xs, m.T, m.hinges, m.hinge_tris)
    assert np.nanmedian(H) == pytest.approx(-1 / R, rel=2e-3)
    assert np.nanmedian(K) == pytest.approx(1 / R ** 2, rel=2e-3)


def test_a_curvature_expression_is_evaluated_on_the_sheet(tmp_path):
    """``curvature: ["0.5 + 0.5 * x", 0, 0]`` on the strip x in [-1, 1]: the bending grows along it; the
    rest angles of the expression equal those of the constant tensor where the expression is that constant
    (at the centroids: the expression is sampled per triangle)."""
    from morphsim.pipeline.assemble import assemble

    base = {"name": "curl", "material": {"lambda_par": 1.0, "lambda_perp": 1.0, "thickness": 0.01},
            "domain": {"rectangle": {"width": 2.0, "height": 0.4}}, "mesh": {"edge": 0.05},
            "patterns": {"A": {"kind": "uniform", "angle": 0.0, "curvature": ["0.5 + 0.5 * x", 0.0, 0.0]}},
            "output": {"every": 500, "record": False}}
    expr = assemble(parse_scene(base))
    const = dict(base, patterns={"A": {"kind": "uniform", "angle": 0.0, "curvature": [0.5, 0.0, 0.0]}})
    flat = assemble(parse_scene(const))
    th_e, th_c = expr.model.hinge_rest_angles(1.0), flat.model.hinge_rest_angles(1.0)
    mid = np.abs(expr.model.X[expr.model.hinges[:, :2]].mean(axis=1)[:, 0]) < 0.02     # near x = 0
    assert np.allclose(th_e[mid], th_c[mid], rtol=0.1, atol=1e-4)
    right = expr.model.X[expr.model.hinges[:, :2]].mean(axis=1)[:, 0] > 0.8
    assert np.abs(th_e[right]).mean() > 1.7 * np.abs(th_c[right]).mean()               # 0.5 + 0.5 x ~ 0.95 there
    with pytest.raises(SceneError, match=r"patterns.A.curvature\[0\] = 'z \+ 1'"):
        parse_scene(dict(base, patterns={"A": {"kind": "uniform", "angle": 0.0, "curvature": ["z + 1", 0.0, 0.0]}}))


def test_curvature_cells_of_a_data_file_curl_the_strip(tmp_path):
    """The same strip read from a mesh file whose cells carry the metric (a11, a12, a22) = (1, 0, 1) and the
    curvature (b11, b12, b22) = (kappa, 0, 0) (morphsim/io/data.py; MorphoShell's per-triangle abar and bbar):
    the cylinder of radius 1 / kappa, on the side the sign gives (buckle: auto, the data kind's default)."""
    import meshio

    kappa = -1.0
    X, T = _strip_mesh(0.04, L=2.0, W=0.4)
    m = len(T)
    path = tmp_path / "curl.vtu"
    meshio.write(str(path), meshio.Mesh(np.c_[X, np.zeros(len(X))], [("triangle", T)], cell_data={
        "metric": [np.tile([1.0, 0.0, 1.0], (m, 1))], "curvature": [np.tile([kappa, 0.0, 0.0], (m, 1))]}))
    raw = {"name": "curl_data", "material": {"kind": "passive", "thickness": 0.01},
           "mesh": {"file": str(path)}, "patterns": {"A": {"kind": "data", "file": str(path)}},
           "output": {"every": 500, "record": False}}
    res = run_scene(parse_scene(raw), out_dir=str(tmp_path / "out"))
    s = res.summary
    assert s["converged"] and s["strain"]["outside"]["p95"] <= 3e-3
    R, zc = _fit_circle_xz(res.x)
    assert abs(R * abs(kappa) - 1.0) <= 0.01                    # the 1 %
    assert zc < 0                                               # negative curvature bends towards -z


def test_partial_curvature_cells_are_named(tmp_path):
    import meshio

    from morphsim.base.errors import DataError
    from morphsim.io.data import read_cell_data

    X, T = _strip_mesh(0.2)
    path = tmp_path / "bad.vtu"
    meshio.write(str(path), meshio.Mesh(np.c_[X, np.zeros(len(X))], [("triangle", T)], cell_data={
        "director_angle": [np.zeros(len(T))], "b11": [np.ones(len(T))]}))
    with pytest.raises(DataError, match=r"cell data b11 without b12, b22; allowed: all three"):
        read_cell_data(str(path), "mesh.file")
