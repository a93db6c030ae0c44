# Inverse design (issue 13): the LCE director alpha(r) whose programmed metric is a Gaussian bump
# z = 0.25 (exp(-s^2 / (2 * 0.35^2)) - 1) (lambda_par 0.85): positive Gaussian curvature on the cap, negative
# on the skirt beyond s = 0.35, flat far out.  Reachable out to reference radius 2.92 (the whole 8-width
# profile); disc radius 0.9.  Expected: the bump on a nearly flat brim; buckle: up puts the cap on top.
# `morphsim design scenes/designed_gaussian.yaml` reports the distance to the target surface after rigid
# alignment and draws the meridian over the target's.
name: designed_gaussian
material: {lambda_par: 0.85, thickness: 0.01}
domain: {disc: {radius: 0.9}}
mesh: {edge: 0.02}
patterns:
  A: {kind: designed, target: {gaussian: {height: 0.25, width: 0.35}}, buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
