# Fig. 7b: a log-spiral (alpha = 1.309 = 5 pi / 12) about (-0.4, 0) and a circle pattern about (0.4, 0)
# stitched along the other twinning family ("bisector", n1 + n2) through [0, 0] (fig. 7a, the
# "orthogonal" family through [0, 0], is scenes/spirals.yaml).  The bisector curves are spiralling
# ellipses (eq. 3.3): this one winds in around both centres, crosses the segment between them at the
# origin and winds out again to the rim, so the two regions are interleaved spiral bands; every curve of
# this family passes close to both centres (here 0.0085 from each, the largest possible), so each tip
# sits at the end of a thin band.  Expect two twisted conical tips and a spiral crease.  Multistable;
# both buckle: up.
# SHIPPED COARSER, mesh.edge 0.04: the interface's hairpins around the two centres (radius 0.0085) force
# edges of 0.001 whatever the target edge; at 0.02 the stable time step is 5.4e-5 and 200000 steps
# reach only a sixth of the relaxation time (not converged after 13 min here).  At 0.04 (dt 2e-4) it
# converges in about 380000 steps, 8 min on 2 shared cores; hence max_steps 500000.
name: spiral_circle_bisector
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: log_spiral, center: [-0.4, 0.0], alpha: 1.309, buckle: up}
  B: {kind: circle, center: [0.4, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: bisector, through: [0.0, 0.0]}
solver: {precision: f64, max_steps: 500000}
output: {every: 200, record: true}
