# Short example: a log-spiral (alpha = 1.309 = 5 pi / 12) and a circle pattern stitched along the
# twinning interface (orthogonal family) through the origin (fig. 7a-like).  Expect two conical tips,
# the spiral's twisted, joined by a curved crease along the interface.
name: spirals
material: {lambda_par: 0.9, thickness: 0.01}     # lambda_perp defaults to lambda_par**-0.5
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 1.309, buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.0, 0.0]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
