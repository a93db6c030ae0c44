# Fig. 7e: log-spirals alpha_A = 1.173 about (-0.4, 0) and alpha_B = -1.249 about (0.4, 0), joined along
# their continuous-metric interface (n_A = +-n_B): the circle through both centres of radius
# c / |sin(alpha_A - alpha_B)| = 0.6069 centred at (0, -0.4564) (morphsim.theory.interface.
# log_spiral_continuous_circle), traced through its top point [0, 0.150468] and continued through both
# centres.  The domain is the unit disc moved up to centre (0, 0.25), so that it cuts the circle's bottom
# at about 44 degrees (the circle is not closed inside the domain: a closed loop through two centres
# would be continued around and around by the assembly's continuation through centres); on the unit disc
# centred at the origin the circle would leave the rim at a shallow 18 degrees.  A fills the inside
# (disc part of the circle), B the outside; both centres lie on the interface.  Not conically consistent:
# expect two tips on the curved crease.  Multistable; both buckle: up.
name: spirals_continuous_circle
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0, center: [0.0, 0.25]}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 1.173, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: -1.249, buckle: up}
interfaces:
  - {between: [A, B], family: continuous, through: [0.0, 0.15046813600840997]}
regions: {A: [0.0, -0.3], B: [0.0, 0.7]}
solver: {precision: f64}
output: {every: 200, record: true}
