# Fig. 1c: two concentric-circle patterns (centres (-0.4, 0) and (0.4, 0)) stitched along the straight
# interface x = 0, the perpendicular bisector of the centres.  For two equal circle patterns this line is
# the degenerate hyperbola of the twinning ("orthogonal", n1 - n2) family; it is traced through [0, 0.3]
# (off the axis).  Expect two equal cones (half-angle 58.6 deg) side by side, tips up, joined by a straight
# valley-like crease along x = 0 carrying negative Gaussian curvature.  Exact reference:
# morphsim.two_cone_isometry(family="hyperbolic", through=[0, 0.3]).  Multistable (each tip up or down):
# both buckle: up selects the two-tips-up branch.
name: twin_cones
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [-0.4, 0.0], buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.0, 0.3]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
