# Stability case: strong contraction, lambda_par = 0.5 (lambda_perp = 0.5**-0.5 = 1.414) on the circle
# pattern: the exact shape is a tall cone, sin(half-angle) = lambda_par / lambda_perp = 0.354 (20.7 deg).
# Programmed edges shrink to half along the circles and grow 41 % along the radii: large rotations during
# the ramp, the springs are stiffest at s = 1 (rest length halved), which is where the step estimate binds.
name: stab_contraction_0.5
material: {lambda_par: 0.5, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
