# Fig. 7f and fig. 9d-e: two identical log-spirals (alpha = 1.173) about (-0.4, 0) and (0.4, 0), joined
# along their continuous-metric interface, the whole horizontal axis (n1 = -n2 between the centres,
# n1 = n2 outside), traced through [0, 0] and continued through both centres.  A (centred at (-0.4, 0))
# fills the upper half, B the lower half: eq. 4.10 holds with its printed sign for this assignment,
# dOmega/dl = (l_par/l_perp - l_perp/l_par) c sin(2 alpha) / (c^2 - l^2): negative between the centres
# (a saddle-like ridge), positive outside, diverging at the two tips which lie on the interface.
# Expect two positive tips on the axis joined by a line-like saddle.  Multistable; both buckle: up.
name: spirals_identical_continuous
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 1.173, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: 1.173, buckle: up}
interfaces:
  - {between: [A, B], family: continuous, through: [0.0, 0.0]}
regions: {A: [0.0, 0.5], B: [0.0, -0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
