# Fig. 5c: two rotationally symmetric patterns, alpha_A(r) = r^1.5 about (0.4, 0) and alpha_B(r) = -r^2
# about (-0.4, 0) (the paper's pattern 1 at (c, 0), pattern 2 at (-c, 0)), stitched along the twinning
# interface of the "bisector" family (n_A + n_B) through [0, 0]: a gently curved line between the
# centres from the bottom of the disc to the top (eq. 3.1 integrated numerically).  Near its centre each
# pattern is almost radial (alpha -> 0), farther out it turns towards circles, so each region buckles
# into a non-conical surface with a tip at its centre and the crease between them.  Multistable; both
# buckle: up selects tips up.
# THICKNESS 0.005 (not 0.01 like most scenes): the programmed metric is curved (smooth Gaussian curvature
# off the interface), so the sheet trades some stretching for bending and the residual strain grows with
# the thickness.  Measured strain p95 outside the blunted zones (edge 0.02, taichi f64): 7.1e-3 at
# h = 0.02, 4.2e-3 at 0.01, 3.2e-3 at 0.007, 2.5e-3 at 0.005 (about h^0.75).  At h = 0.005 a 2000-step
# ramp wrinkles the sheet at the mesh scale and stalls (strain 2e-2 everywhere after 200000 steps); the
# default ramp_steps: auto (0.1 bending periods, about 6200 steps here) converges.
name: axisym_twinning
material: {lambda_par: 0.9, thickness: 0.005}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: axisymmetric, center: [0.4, 0.0], alpha_of_r: "r**1.5", buckle: up}
  B: {kind: axisymmetric, center: [-0.4, 0.0], alpha_of_r: "-r**2", buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [0.8, 0.0], B: [-0.8, 0.0]}
solver: {backend: taichi, precision: f64}
output: {every: 200, record: true}
