# A director field from an expression (kind: field): the absolute director angle atan2(y, x) + 1.2, the
# log-spiral alpha = 1.2 about the origin written out.  Expect the surface of `kind: log_spiral, alpha: 1.2`
# on the unit disc: a cone with its tip up at the origin (the field's `center`, made a mesh vertex),
# blunted over about ten thicknesses.  tests/test_patterns.py checks that a field equal to a log spiral
# gives the log-spiral shape; this scene is the example of the key for users.
name: field_spiral
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: field, angle: "atan2(y, x) + 1.2", center: [0.0, 0.0], buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
