# Fig. 4d: two concentric-circle patterns (centres (-0.4, 0) and (0.4, 0)) joined along their only
# continuous-metric interface, the horizontal axis (both directors vertical there, n1 = +-n2), traced
# through [0, 0] and continued through both centres to the boundary.  A fills the upper half, B the
# lower half; both centres lie on the interface.  Not conically consistent (no analytic isometry); expect
# a surface with a tip at each centre joined by a ridge along the axis.  Multistable; both buckle: up
# selects the two-tips-up branch.
name: circle_continuous
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [-0.4, 0.0], buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: continuous, through: [0.0, 0.0]}
regions: {A: [0.0, 0.5], B: [0.0, -0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
