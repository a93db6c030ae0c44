# Stability case (extra): the sliver mesh of sliver.yaml with the neo-Hookean membrane.  A needle triangle's
# neo-Hookean stiffness grows like 1 / (its smallest height)^2, while the step estimate models it as 1.5 x
# the springs of its edges: this checks that the estimate still bounds the stiffness on 3-degree triangles.
name: stab_sliver_neo_hookean
material: {lambda_par: 0.9, thickness: 0.01}
domain:
  polygon: [[0.3496, -0.017], [1.0, 0.0], [0.3496, 0.017], [0.2592, 0.2352], [0.7071, 0.7071], [0.2352, 0.2592],
            [0.017, 0.3496], [0.0, 1.0], [-0.017, 0.3496], [-0.2352, 0.2592], [-0.7071, 0.7071], [-0.2592, 0.2352],
            [-0.3496, 0.017], [-1.0, 0.0], [-0.3496, -0.017], [-0.2592, -0.2352], [-0.7071, -0.7071],
            [-0.2352, -0.2592], [-0.017, -0.3496], [0.0, -1.0], [0.017, -0.3496], [0.2352, -0.2592],
            [0.7071, -0.7071], [0.2592, -0.2352]]
mesh: {edge: 0.05, min_angle: 5}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
model: {stretch: neo_hookean}
solver: {max_steps: 100000}
output: {every: 500, record: false}
