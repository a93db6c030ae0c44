# Stability case: isotropic swelling by 1.2.  A gel-like isotropic stretch is not in the scene schema, so it
# is written as an LCE with lambda_par = lambda_perp = 1.2 and a uniform director (the metric 1.44 I is the
# same for any director angle).  The programmed metric is flat: the exact shape is the disc scaled by 1.2.
# The uniform pattern has no centre, so the start is one upward bump at the domain centre, which must
# flatten out again.  Expect: converges, strain ~ 0.
name: stab_swelling_1.2
material: {lambda_par: 1.2, lambda_perp: 1.2, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: uniform, angle: 0.0}
solver: {max_steps: 100000}
output: {every: 500, record: false}
