# Fig. 5c: two rotationally symmetric patterns, alpha_A(r) = r^1.5 about (0.4, 0) and alpha_B(r) = -r^2
# about (-0.4, 0) (the paper's pattern 1 at (c, 0), pattern 2 at (-c, 0)), stitched along the twinning
# interface of the "bisector" family (n_A + n_B) through [0, 0]: a gently curved line between the
# centres from the bottom of the disc to the top (eq. 3.1 integrated numerically).  Near its centre each
# pattern is almost radial (alpha -> 0), farther out it turns towards circles, so each region buckles
# into a non-conical surface with a tip at its centre and the crease between them.  Multistable; both
# buckle: up selects tips up.
# THICKNESS 0.005 (not 0.01 like most scenes): the programmed metric is curved (smooth Gaussian curvature
# off the interface), so the sheet trades some stretching for bending and the residual strain grows with
# the thickness.  Measured strain p95 outside the blunted zones (edge 0.02, taichi f64): 7.1e-3 at
# h = 0.02, 4.2e-3 at 0.01, 3.2e-3 at 0.007, 2.5e-3 at 0.005 (about h^0.75).  At h = 0.005 a 2000-step
# ramp wrinkles the sheet at the mesh scale and stalls (strain 2e-2 everywhere after 200000 steps); the
# ramp of 6000 steps converges.  RAMP 6000 SELECTS THE BRANCH: the sheet is multistable (the near-radial
# centres are anticone-like), and the ramp decides which state it lands in.  Measured (h 0.005, edge
# 0.02): ramp 6000 -> both tips peaks, energy 1.400e-6 mu, strain p95 2.5e-3, crease L2 0.14; the auto
# ramp (6215 steps) -> tip A a shallow pit, energy 1.612e-6 (a metastable state), p95 3.7e-3, crease 0.44.
# Not robust: the auto ramp with initial_amplitude 0.2 falls into the mesh-scale wrinkled state (stalled,
# strain 2e-2); dt_safety 0.8 with ramp 6000 lands on the same both-peaks branch (p95 2.5e-3, 106910 steps).
name: axisym_twinning
material: {lambda_par: 0.9, thickness: 0.005}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: axisymmetric, center: [0.4, 0.0], alpha_of_r: "r**1.5", buckle: up}
  B: {kind: axisymmetric, center: [-0.4, 0.0], alpha_of_r: "-r**2", buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [0.8, 0.0], B: [-0.8, 0.0]}
# With the Newton finish the dynamic phase must also carry on past the ramp before the hand-over: Newton
# from the ramp's end (or 3000 steps later) converges to a strict local minimum 3.8 % higher in energy
# (1.4656e-6, Hessian eigenvalues >= 1.2 omega_b^2 beyond the rigid modes), while FIRE keeps moving, through a
# region of negative curvature, to the both-peaks state; finish_after 10000 (or 20000) lands on it
# (energy 1.40992e-6, the dynamic run's state polished; p95 2.57e-3).
# NO COARSE RAMP: ramped on the coarse mesh (edge 0.04, solver.coarse: auto) the sheet lands in another state
# (energy 1.5347e-6, 8.8 % higher, p95 3.69e-3 above the bar), so this scene ramps on its own mesh.
solver: {precision: f64, ramp_steps: 6000, finish_after: 10000, coarse: off}
output: {every: 200, record: true}
