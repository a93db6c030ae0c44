# Design file: the twinned log-spiral pair (alpha at (-0.4, 0), -alpha at (0.4, 0), interface x = 0) whose
# crease carries -0.6 rad of Gaussian curvature on |y| <= 0.6, lambda_par 0.9.  brentq over crease_gc gives
# alpha = 1.1797; expected: the simulated crease's angle deficits on that span within 10 % of -0.6.
design: crease
name: design_crease
material: {lambda_par: 0.9, thickness: 0.005}
target: {total: -0.6, half_length: 0.6}
spacing: 0.4
disc: 1.0
mesh: {edge: 0.02}
