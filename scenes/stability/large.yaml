# Stability case: a large mesh, ~200k triangles (edge 0.0063 on the unit disc; the cone of scenes/cone.yaml).
# Not run to convergence by tools/stability.py (--large): the ramp (2000 steps) and 2000 steps at s = 1,
# checking that the automatic step stays stable at this resolution (the step scales with the edge) and
# that the step limit stops the run cleanly with its message and the state written.
name: stab_large
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.0063}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 4000}
output: {every: 500, record: false}
