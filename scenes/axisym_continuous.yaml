# Fig. 5d: two rotationally symmetric patterns, alpha_A(r) = r^2 about (0.4, 0) and alpha_B(r) = -r about
# (-0.4, 0) (the paper's pattern 1 at (c, 0)), joined along their continuous-metric interface (n_A =
# +-n_B, eq. 3.2 / morphsim.theory.interface.continuous_condition): a loop through both centres that crosses
# the y axis at y = 0.12225 and y = -0.58182 (roots found by scanning x = 0 and brentq).  It is traced
# through its top point [0, 0.12225] and continued through both centres.  The domain is the rectangle
# [-1, 1] x [-0.35, 0.85], whose bottom edge cuts the loop's lower arc almost at right angles: a closed
# loop through two centres inside the domain would be continued around and around by the assembly.
# A fills the inside of the loop, B the outside; both centres lie on the interface.  The director and
# the metric are continuous across it, yet the crease carries Gaussian curvature (eq. 4.7).
# Multistable; both buckle: up.
# THICKNESS 0.005 (not 0.01 like the other scenes): the programmed metric is curved (smooth Gaussian
# curvature off the interface), so the sheet trades some stretching for bending and the residual strain
# grows with the thickness.  Measured strain p95 outside the blunted zones: 3.8e-3 at h = 0.01, 2.3e-3 at
# h = 0.005 (edge 0.02, taichi f64).  RAMP 2000 SELECTS THE BRANCH (multistable; the near-radial centre
# of B is anticone-like): ramp 2000 -> both tips peaks, energy 6.25e-7 mu, strain p95 2.3e-3; the auto ramp
# (4907 steps) -> tip B a shallow pit, energy 7.49e-7 (metastable), p95 3.3e-3; auto with
# initial_amplitude 0.2 lands there too (p95 3.2e-3).
name: axisym_continuous
material: {lambda_par: 0.9, thickness: 0.005}
domain: {rectangle: {width: 2.0, height: 1.2, center: [0.0, 0.25]}}
mesh: {edge: 0.02}
patterns:
  A: {kind: axisymmetric, center: [0.4, 0.0], alpha_of_r: "r**2", buckle: up}
  B: {kind: axisymmetric, center: [-0.4, 0.0], alpha_of_r: "-r", buckle: up}
interfaces:
  - {between: [A, B], family: continuous, through: [0.0, 0.12224771143574091]}
regions: {A: [0.0, -0.2], B: [0.0, 0.6]}
# COARSE START (the default): the ramp on the coarse level (edge 0.055, 1980 triangles, the sheet 1.1 times as
# thick) and the Newton finishes there and on this mesh land on the same both-peaks minimum as the ramp on this
# mesh, energy 6.2151445214e-7 either way (4.5e-15 apart), 13.6 s against 38.2 s (AMD EPYC, 2 cores,
# 2026-12-21; the same under OPENBLAS_CORETYPE Haswell, SkylakeX and Sandybridge).  When this scene was set to
# ramp on its own mesh (session 7), the coarse start of then (a level of edge 0.05) landed in another minimum,
# 6.72e-7, 8 % higher.
solver: {precision: f64, ramp_steps: 2000}
output: {every: 200, record: true}
