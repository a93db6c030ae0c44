# Stability case, as a new user would try it: very strong contraction (lambda_par = 0.45), a thin sheet
# (h = 0.002), an off-centre log-spiral in an ellipse, with the neo-Hookean membrane.  Before the state
# stiffness bound (morphsim/sim/terms/neo_hookean.py, state_stiffness_rows) this blew up at step 6580: the
# Gershgorin bound of the rest state ignores that the membrane stiffens as phi = det(abar) / det(g)
# grows under compression.  Expect: no blow-up; converges, or stops with a message that says what to change.
name: stab_extreme_nh_0.45
material: {lambda_par: 0.45, thickness: 0.002}
domain: {ellipse: {a: 1.0, b: 0.7}}
mesh: {edge: 0.04}
patterns:
  A: {kind: log_spiral, center: [0.3, 0.1], alpha: 1.0, buckle: up}
model: {stretch: neo_hookean}
solver: {max_steps: 60000}
output: {every: 500, record: false}
