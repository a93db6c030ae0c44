# Crease curvature of twinned log spirals against their angle (fig. 9a-c of the paper, as a family):
# spirals alpha = +a about (-0.4, 0) and -a about (0.4, 0), stitched along the vertical axis x = 0
# (scenes/spirals_pm125_twinning.yaml, the caption's a = 1.25), for a from 0.85 (near the flat spiral,
# a_c = 0.825 for lambda_par 0.9) to 1.45 (near the circle, pi/2).  Along the crease the concentrated
# Gaussian curvature is eq. 4.9 (twinning case, eq. 4.8 with the spirals' bend and splay), as corrected in
# morphsim.crease_gc (docs/crease_definition_change.md).
#
# What to expect (morphsim sweep scenes/sweeps/crease_vs_angle.yaml, then morphsim sweep report
# out/sweeps/crease_vs_angle; shipped: docs/sweep_crease_vs_angle.png / _rms.png / .csv): every run converges
# within the strain bar with both tips up (strain p95 1.2e-3 - 1.9e-3).  The crease curvature in the bin at the
# middle of the interface (y = 0, between the tips) turns from positive to negative and grows in size with a:
# predicted +0.20 -> -1.38 rad/length from a = 0.85 to 1.45, measured +0.04 -> -1.62 (the measurement, a
# 0.09-wide strip at edge 0.03, runs 0.1-0.25 more negative).  The rms along the crease: predicted 0.64 -> 0.70,
# measured 0.66 -> 0.74 (3-5 % above).  The relative L2 error (validation.crease_profile) is 0.09-0.17 at this
# modest resolution (the shipped scene at edge 0.02: 0.16 at a = 1.25).  7 runs, 7-15 s each, under a minute on
# 2 workers.
name: crease_vs_angle
description: Crease curvature of twinned log spirals (alpha = +a / -a, bisector interface x = 0) against a; eq. 4.9 via crease_gc.
base: ../spirals_pm125_twinning.yaml
set:
  mesh.edge: 0.03
  output.vtu: true
vary:
  zip:
    - patterns.A.alpha: {linspace: [0.85, 1.45, 7]}
      patterns.B.alpha: {linspace: [-0.85, -1.45, 7]}
collect: [converged, steps, wall_s, strain_p95, crease_measured_mid, crease_predicted_mid, crease_measured_rms,
          crease_predicted_rms, crease_error, branch]
