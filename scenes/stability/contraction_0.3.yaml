# Stability case: very strong contraction, lambda_par = 0.3 (lambda_perp = 1.826) on the circle pattern:
# the exact shape is a needle-like cone, sin(half-angle) = 0.164 (9.5 deg), height 1.8 x the radius.
# Expect: converges; the largest deformation of the set (edges shrink to 0.3, grow by 83 %).
name: stab_contraction_0.3
material: {lambda_par: 0.3, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
