# Fig. 4c: two concentric-circle patterns (centres (-0.4, 0) and (0.4, 0)) stitched along an elliptic
# twinning interface ("bisector" family, n1 + n2): the ellipse r_A + r_B = 2 * 0.64 through [0, 0.5]
# with foci at both centres.  Pattern A fills the inside (its tip at (-0.4, 0) remains), pattern B the
# outside (its centre (0.4, 0) lies inside the ellipse, covered by A: no tip there).  Expect a cone (B's
# flank) whose tip has been replaced by A's tip, off-centre.  Exact isometries: two_cone_isometry(
# center1=B, center2=A, family="elliptic") with the cap either inverted (up2 = not up1, a dimple) or
# reflected through the crease plane (up2 = up1, a pointed tip).  Multistable; with both buckle: up the
# initial bump selects the pointed branch (validation reports which one it landed on).
name: circle_elliptic
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [-0.4, 0.0], buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.5]}
regions: {A: [-0.2, 0.0], B: [0.9, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
