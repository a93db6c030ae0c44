# Fig. 10c: concentric log-spirals of opposite angle, alpha = +1.2 inside and alpha = -1.2 outside, both
# about the origin, stitched along the circular twinning interface r = 0.5 (the "orthogonal" family
# through [0.5, 0]: psi1 + psi2 = 2 theta, so the orthogonal line is e_theta).  Both patterns make the
# same cone angle (sin(phi) depends on sin^2 alpha) but twist in opposite senses, so the sheet is a
# simple cone whose tip and flank are twisted against each other across the circular crease.
# buckle: up selects the tip up.
name: twisting_cone
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [0.0, 0.0], alpha: 1.2, buckle: up}
  B: {kind: log_spiral, center: [0.0, 0.0], alpha: -1.2, buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.5, 0.0]}
regions: {A: [0.2, 0.1], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
