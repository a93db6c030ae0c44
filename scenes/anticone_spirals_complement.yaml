# Fig. 10b: the tip-free complement of fig. 10a (scenes/anticone_spirals.yaml): the same two patterns
# and the same interface x = 0, but each pattern fills the side WITHOUT its centre: A (alpha = +0.3 about
# (-0.4, 0)) fills x > 0 and B (alpha = -0.3 about (0.4, 0)) fills x < 0.  No singular point lies in
# its own region, so the sheet has no tips: the only concentrated curvature is on the crease.  Expect a
# smooth landscape folded along x = 0.  Multistable (fold up or down); the bumps at the (covered)
# centres start it folded up.
name: anticone_spirals_complement
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 0.3, buckle: up}
  B: {kind: log_spiral, center: [0.4, 0.0], alpha: -0.3, buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
regions: {A: [0.8, 0.0], B: [-0.8, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
