# Fig. 5c: two rotationally symmetric patterns, alpha_A(r) = r^1.5 about (0.4, 0) and alpha_B(r) = -r^2
# about (-0.4, 0) (the paper's pattern 1 at (c, 0), pattern 2 at (-c, 0)), stitched along the twinning
# interface of the "bisector" family (n_A + n_B) through [0, 0]: a gently curved line between the
# centres from the bottom of the disc to the top (eq. 3.1 integrated numerically).  Near its centre each
# pattern is almost radial (alpha -> 0), farther out it turns towards circles, so each region buckles
# into a non-conical surface with a tip at its centre and the crease between them.  Multistable; both
# buckle: up selects tips up.
name: axisym_twinning
material: {lambda_par: 0.9, thickness: 0.01}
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
