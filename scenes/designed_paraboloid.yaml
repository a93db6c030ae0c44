# Inverse design (issue 13): the LCE director alpha(r) whose programmed metric is the paraboloid
# z = -s^2 / 2 (apex curvature 1; lambda_par 0.85), reachable out to reference radius 1.342; disc radius 1.0.
# Expected: a paraboloidal cap (smooth apex, Gaussian curvature falling from 1 at the apex to 0.31 at the
# rim); buckle: up puts the apex on top.  `morphsim design scenes/designed_paraboloid.yaml` reports the
# distance to the paraboloid after rigid alignment and draws the meridian over the target's.
name: designed_paraboloid
material: {lambda_par: 0.85, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: designed, target: {paraboloid: {curvature: 1.0}}, buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
