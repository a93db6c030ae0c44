# Fig. 4b: two concentric-circle patterns (centres (-0.4, 0) and (0.4, 0)) stitched along a hyperbolic
# twinning interface ("orthogonal" family, n1 - n2), the hyperbola branch r_A - r_B = 0.3 through
# [0.15, 0] that bends around B's centre.  Expect two cones of different heights (the exact isometry is
# cone A plus cone B translated vertically, morphsim.two_cone_isometry(family="hyperbolic")) joined by a
# curved crease with negative Gaussian curvature.  Multistable (each tip up or down): both buckle: up
# selects the two-tips-up branch (up2 = up1 in two_cone_isometry).
name: circle_hyperbolic
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [-0.4, 0.0], buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.15, 0.0]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
