# Inverse design (issue 13): the rotationally symmetric LCE director alpha(r) whose programmed metric is a
# sphere of radius 1.5 (morphsim.theory.targets.revolution; lambda_par 0.85, lambda_perp = 0.85^-1/2).  The sphere is
# reachable out to reference radius 1.453 (there f/r = lambda_par: circles); this disc has radius 1.0.
# alpha runs from the flat-spiral angle 0.8462 at the centre (f/r = sqrt(l_par l_perp)) to 1.0691 at the rim.
# Expected: a spherical cap of radius 1.5 (a smooth pole, no tip); both branches are the same cap up to a
# mirror, buckle: up puts the pole on top.  `morphsim design scenes/designed_sphere.yaml` reports the
# distance to the sphere after rigid alignment and draws the meridian over the target's.
name: designed_sphere
material: {lambda_par: 0.85, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: designed, target: {sphere: {radius: 1.5}}, buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
