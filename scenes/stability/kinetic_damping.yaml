# Stability case (extra): kinetic damping at the default dt_safety 1.2 (the cone of scenes/cone.yaml, coarse).
# Every velocity reset makes the next step a gradient-descent step x += dt^2 f / m, stable only for
# dt < sqrt(2) / omega_max = 0.71 x (2 / omega_max); the default step, 1.2 x the estimate with the measured
# limit at 1.6 x the estimate, is 0.75 x (2 / omega_max).  Measured: after the ramp the velocities are reset
# on every other step and the residual locks at ~3 with a crumpled spot (strain 0.39): a silent stall, no
# NaN.  With solver.dt_safety 0.7 the same scene converges.
name: stab_kinetic_damping
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {damping: kinetic, max_steps: 30000}
output: {every: 500, record: false}
