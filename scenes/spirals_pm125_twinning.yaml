# Fig. 9a-c (the caption's case): log-spirals alpha = +1.25 about (-0.4, 0) filling x < 0 and
# alpha = -1.25 about (0.4, 0) filling x > 0, stitched along the vertical axis x = 0 ("bisector" family
# through [0, 0]).  Each spiral is a cone (half-angle 62.3 deg, twisted in opposite senses), so there are
# two tips plus the crease, whose Gaussian curvature is eq. 4.9 with alpha = 1.25 (crease_gc).
# Multistable; both buckle: up selects both tips up.
# THICKNESS 0.005 (not 0.01): the strain on the ridges out of the two tips grows with the thickness;
# measured strain p95 outside the blunted zones 3.2e-3 at h = 0.01, 1.8e-3 at h = 0.005 (edge 0.02).
name: spirals_pm125_twinning
material: {lambda_par: 0.9, thickness: 0.005}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 1.25, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: -1.25, buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
