# Stability case (extra): the two hardest loads at once -- lambda_par = 0.3 (needle cone, 9.5 deg half-angle)
# switched on abruptly (solver.ramp_steps 0): the flat start carries a 70 % misfit along the circles.
# Expect: converges, or a clean stop; never a NaN.
name: stab_abrupt_contraction_0.3
material: {lambda_par: 0.3, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {ramp_steps: 0, max_steps: 100000}
output: {every: 500, record: false}
