# Constraints and loads (issue 19): a passive plate 2 x 0.6 clamped along its left side (the side's row of
# vertices and the next, so that the slope is held) sags under its own weight (loads.gravity, the lumped
# masses density h area / 3).  Euler-Bernoulli with the plate modulus D = mu h^3 / 3 gives the tip
# deflection 3 rho g L^4 / (8 mu h^2) = 0.0156 for the free length 1.98; expect 1.18 times that (measured:
# 0.0184; the relaxed hinge model is softer than its cylinder calibration, README "Constraints and loads"),
# and summary.json's clamp_reaction equal to minus total_load (measured to 5e-7).
name: cantilever_plate
material: {lambda_par: 1.0, lambda_perp: 1.0, thickness: 0.01}
domain: {rectangle: {width: 2.0, height: 0.6}}
mesh: {edge: 0.02}
patterns:
  A: {kind: uniform, angle: 0.0, buckle: none}
constraints:
  - {clamp: left}
loads: {gravity: [0.0, 0.0, -2.7e-7]}
solver: {precision: f64}
output: {every: 200, record: true}
