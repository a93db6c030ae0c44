# Constraints and loads (issue 19): a passive plate 2 x 0.6 clamped along its left side (the side's vertices
# and those of the triangles touching them, so that the slope is held) sags under its own weight
# (loads.gravity, the lumped masses density h area / 3).  Euler-Bernoulli for the free length 1.98 gives the tip
# deflection 3 rho g L^4 / (8 mu h^2) = 0.0156 with the plate modulus D = mu h^3 / 3 and 0.0209 with the beam
# modulus mu h^3 / 4 (a strip this narrow bends with free anticlastic curvature); expect between (measured:
# 0.0181; the hinges' Poisson coupling is weaker than nu = 1/2: tools/cantilever.py, README "Constraints and
# loads"), and summary.json's clamp_reaction equal to minus total_load (measured to 3e-7).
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
