# Fig. 1b: a single concentric-circle pattern on a disc actuates to a cone.
# Exact reference: morphsim.cone(Circle(), LCE(0.9)) -- half-angle arcsin(lambda_par / lambda_perp)
# (= 58.6 degrees for lambda_par = 0.9, lambda_perp = 0.9**-0.5).  Expect a cone with its tip up,
# blunted over about ten thicknesses around the tip.
name: cone
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
