# Fig. 10a: two log-spirals that individually actuate to anticones (alpha = +0.3 about (-0.4, 0) filling
# x < 0, alpha = -0.3 about (0.4, 0) filling x > 0; sin(phi) = 1.14 > 1, excess angle), stitched along
# the twinning interface x = 0 ("bisector" family through [0, 0]).  Expect two anti-tips (wavy e-cone
# saddles with negative Gaussian curvature at the centres) joined by the crease.  Anticones have no
# axisymmetric isometry and are strongly multistable (number and phase of the waves); the start (up bumps)
# picks one.
name: anticone_spirals
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 0.3, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: -0.3, buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
