# Active/passive stitching (section 2.2.3, eq. 2.10): an LCE log-spiral next to passive material (U = I).
# The compatible lines make the angle theta_c = arctan(sqrt((1 - l_par^2) / (l_perp^2 - 1))) =
# 0.9179413 rad with the director; for the spiral alpha = -theta_c the "plus" line (director rotated by
# +theta_c) is exactly radial, so the interface through [0.5, 0], continued through the centre, is the
# straight diameter y = 0.  The active spiral A fills the upper half, the passive P the lower half.
# (With a circle pattern the lines are log-spirals winding into the centre, which the mesher cannot
# resolve there.)  Alone the spiral would be a twisted cone (sin phi = 0.971); here the passive half
# stays unstretched, the centre is a tip with the active half's deficit only, and the straight crease
# carries Gaussian curvature (the radius is not a generator of the twisted cone).  buckle: up.
name: active_passive
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [0.0, 0.0], alpha: -0.9179413472132695, buckle: up}
  P: {kind: passive}
interfaces:
  - {between: [A, P], family: plus, through: [0.5, 0.0]}
regions: {A: [0.0, 0.5], P: [0.0, -0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
