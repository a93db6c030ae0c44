# Two LCEs of different stretch side by side (a pattern's own material): the upper half a log spiral of
# lambda_par 0.8 (lambda_perp 0.8^-1/2), the lower half concentric circles of the sheet's lambda_par 0.9,
# about one centre.  A radial line is compatible (eq. 2.3) where e_r . a e_r agrees: 0.8^2 cos^2 alpha +
# 0.8^-1 sin^2 alpha = 0.9^-1, alpha = arcsin(sqrt((0.9^-1 - 0.64) / (1.25 - 0.64))) = 1.07337 rad; it is
# the 'second' line of the general (first/second) family, traced through [0.5, 0] and on through the
# centre: the diameter y = 0, mismatch 1e-15.  Expect one tip, with the two halves' cones (different
# deficits) joined along the diameter; strain p95 <= 0.003 (tests/test_materials.py).
name: lce_two_stretches
material: {lambda_par: 0.9, thickness: 0.005}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, alpha: 1.0733700727923075, center: [0.0, 0.0], material: {lambda_par: 0.8}, buckle: up}
  B: {kind: circle, center: [0.0, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: second, through: [0.5, 0.0]}
regions: {A: [0.0, 0.5], B: [0.0, -0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
