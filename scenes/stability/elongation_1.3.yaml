# Stability case: elongation, lambda_par = 1.3 (lambda_perp = 1.3**-0.5 = 0.877).  On the circle pattern this
# would be an anticone (excess angle, no conical isometry), so the director is radial: the circles contract
# by 0.877, the radii grow by 1.3 and the exact shape is a cone with sin(half-angle) = lambda_perp /
# lambda_par = 0.675 (42.4 deg).  Expect: converges.
name: stab_elongation_1.3
material: {lambda_par: 1.3, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: radial, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
