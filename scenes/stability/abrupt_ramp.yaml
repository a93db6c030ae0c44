# Stability case: abrupt actuation, solver.ramp_steps 0 -- the programmed state is switched on at step 1,
# so the flat start carries the full 10 % misfit at once (large initial forces and kinetic energy).
# The cone of scenes/cone.yaml, coarse mesh.  Expect: FIRE absorbs the jump; converges to the same cone.
name: stab_abrupt_ramp
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {ramp_steps: 0, max_steps: 100000}
output: {every: 500, record: false}
