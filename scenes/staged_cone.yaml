# Staged actuation (actuation: a list of levels): the circle pattern of scenes/cone.yaml relaxed to an
# equilibrium at s = 0.25, 0.5, 0.75 and 1, each written as final_<s>.vtu, as MorphoShell's stages show
# the shape along the stimulus.  At level s every programmed edge length is (1 - s) L_ref + s L_programmed
# (the model's ramp, morphsim/sim/model.py), so the cone steepens with s: the half-angle is close to
# arcsin(lambda_par(s) / lambda_perp(s)) with lambda(s) = 1 - s + s lambda, 74.15 / 67.67 / 62.74 / 58.63
# degrees (not exact: interpolated lengths are not the lengths of U(s) = (1 - s) I + s U off its principal
# directions); measured 74.16 / 67.68 / 62.75 / 58.64.  The last stage is the cone of cone.yaml.
# tests/test_simulation.py checks staged actuation (an equilibrium per level, the same final state).
name: staged_cone
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
actuation: [0.25, 0.5, 0.75, 1.0]
solver: {precision: f64}
output: {every: 200, record: true}
