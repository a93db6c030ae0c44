# Fig. 9a-c (the text's case): two flat log-spirals, alpha = +alpha_c about (-0.4, 0) filling x < 0 and
# alpha = -alpha_c about (0.4, 0) filling x > 0, stitched along the vertical axis x = 0 (the
# "bisector" family, n1 + n2 vertical there, traced through [0, 0]).
# alpha_c = morphsim.flat_spiral_alpha(LCE(0.9)) = arctan(sqrt(l_perp / l_par)) = 0.8248673024410783 rad
# (47.26 deg), the TRUE flat angle; the paper's arctan(1 / sqrt(l_par l_perp)) = 0.7986 rad is not flat
# for l_perp != 1.  Each spiral alone stays flat (no tips), so all the Gaussian curvature sits on the
# crease: eq. 4.9, positive for y < 0 and negative for y > 0 (with A on the left of the upward
# traversal).  Expect a sheet folded along x = 0 whose ridge line is a planar curve with a maximum and a
# minimum.  Multistable (fold up or down); the up bumps start it folded up.
name: flat_spirals_twinning
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 0.8248673024410783, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: -0.8248673024410783, buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [-0.8, 0.0], B: [0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
